"""RK4 steps per interval follow the arm's fastest mode: a light pendulum gets as many as its
closed-form rate asks for, and its flow then meets the true one."""

import numpy as np
import pytest

from conftest import MODELS, write_task
from dlcc.optimize.transcription import RK4_RESOLUTION, Shooting, rk4_substeps
from dlcc.problem import initial_guess, resolve
from dlcc.robot import load_robot
from dlcc.solve import solve
from dlcc.task import parse_task

MASS, LEVER, IYY = 2.0, 0.01, 1e-5  # centre of mass and tip 1 cm above the pivot: a fast unstable mode
TASK = {"payload_frame": "tip", "time": 1.0, "knots": 10, "joints": {"planned": ["pivot"]},
        "start": {"joints": {"pivot": 0.0}}, "goal": {"joints": {"pivot": 0.3}}}


def light_pendulum(tmp_path):
    text = (MODELS / "pendulum.urdf").read_text()
    text = text.replace('<origin xyz="0 0 0.25"/>\n      <mass value="2.0"/>',
                        f'<origin xyz="0 0 {LEVER}"/>\n      <mass value="{MASS}"/>')
    text = text.replace('ixx="0.04" ixy="0" ixz="0" iyy="0.04"', f'ixx="0.04" ixy="0" ixz="0" iyy="{IYY}"')
    text = text.replace('<child link="tip"/>\n    <origin xyz="0 0 0.5"/>', f'<child link="tip"/>\n    <origin xyz="0 0 {LEVER}"/>')
    path = tmp_path / "light.urdf"
    path.write_text(text)
    return path


def test_substeps_resolve_the_fastest_mode(tmp_path):
    """Upright, the pendulum and its payload (both 1 cm above the pivot) fall away at
    sqrt(g (m + m_L) c / (I + (m + m_L) c^2)), about 30 1/s, their fastest mode on the swing; each
    RK4 step must cover at most RK4_RESOLUTION / rate of it."""
    model = light_pendulum(tmp_path)
    task = parse_task(TASK)
    problem = resolve(load_robot(model, task), task)
    guess = initial_guess(problem)
    assert "tip" in problem.robot.payload_frame and guess.payload > 10.0
    steps, rate = rk4_substeps(problem, guess.trajectory)
    load = MASS + guess.payload
    expected = np.sqrt(9.81 * load * LEVER / (IYY + load * LEVER**2))
    assert rate == pytest.approx(expected, rel=0.02)
    assert steps == int(np.ceil(rate * problem.h / RK4_RESOLUTION)) > 4
    # Its flow over one interval, against the same flow with four times the steps.
    problem.substeps = steps
    fine = Shooting(problem, 4 * steps)._flow(guess.trajectory, False)[0]
    resolved = Shooting(problem)._flow(guess.trajectory, False)[0]
    coarse = Shooting(problem, 4)._flow(guess.trajectory, False)[0]
    assert np.abs(resolved - fine).max() < 0.05 * np.abs(coarse - fine).max()


def test_a_light_pendulum_verifies(tmp_path):
    result = solve(light_pendulum(tmp_path), write_task(tmp_path, TASK), log=None, max_knots=10)
    assert result.verified and result.verification["interval_position_error"] < 1e-6
