"""RK4 steps per interval follow the arm's fastest mode and the flow's accuracy: a light pendulum
gets at least as many as its closed-form rate asks for, a slow one a single step, and either flow
then meets the true one within the verification's tolerances."""

import numpy as np
import pytest

from conftest import MODELS, ROOT, write_task
from dlcc.optimize.transcription import GUESS_MARGIN, RK4_RESOLUTION, Shooting, rk4_substeps
from dlcc.problem import initial_guess, resolve
from dlcc.robot import load_robot
from dlcc.solve import solve
from dlcc.task import parse_task
from dlcc.verify import DRIFT_RATE_TOLERANCE, DRIFT_TOLERANCE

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
    assert steps >= int(np.ceil(rate * problem.h / RK4_RESOLUTION)) > 4
    # Its flow against the same flow with eight times the steps: within the tolerances / GUESS_MARGIN
    # at the chosen steps, and not at four.
    assert missed(problem, guess.trajectory, steps) <= 1.0 / GUESS_MARGIN < missed(problem, guess.trajectory, 4)


def missed(problem, traj, steps):
    """The flow of ``steps`` RK4 steps per interval against one of eight times as many, summed over
    the intervals like the verification's drift, in its tolerances."""
    n = len(problem.robot.vp)
    d = np.abs(Shooting(problem, steps)._flow(traj, False)[0] - Shooting(problem, 8 * steps)._flow(traj, False)[0])
    return max(d[:, :n].max(axis=1).sum() / DRIFT_TOLERANCE, d[:, n:].max(axis=1).sum() / DRIFT_RATE_TOLERANCE)


def test_a_slow_arm_gets_one_step_per_interval():
    """The stock pendulum (its mode about 6 1/s) on 40 knots of 25 ms: one RK4 step per interval
    already meets the true flow a hundred times inside the tolerances."""
    task = parse_task({**TASK, "knots": 40})
    problem = resolve(load_robot(MODELS / "pendulum.urdf", task), task)
    guess = initial_guess(problem)
    steps, rate = rk4_substeps(problem, guess.trajectory)
    assert rate * problem.h < RK4_RESOLUTION and steps == 1
    assert missed(problem, guess.trajectory, 1) <= 1.0 / GUESS_MARGIN


def test_a_light_pendulum_verifies(tmp_path):
    result = solve(light_pendulum(tmp_path), write_task(tmp_path, TASK), log=None, max_knots=10)
    assert result.verified and result.verification["interval_position_error"] < 1e-6


def test_intervals_too_long_for_the_fastest_mode_are_refused_on_a_fixed_base_too(tmp_path):
    """The light pendulum (its upright mode about 30 1/s, closed form above) on 4 knots in 1 s: h*rate
    about 7.5, beyond what the linearized shooting follows on a fixed base (5), so the solve refuses it
    up front and names the knots that do (1.2 T rate / 5); on those it solves. Grid sequencing's
    first, coarser grid keeps to them too."""
    from dlcc.errors import InputError
    from dlcc.refine import start_knots
    from dlcc.solve import MODE_INTERVAL

    model = light_pendulum(tmp_path)
    task = parse_task({**TASK, "knots": 4})
    problem = resolve(load_robot(model, task), task)
    _, rate = rk4_substeps(problem, initial_guess(problem).trajectory)
    assert problem.h * rate > MODE_INTERVAL["fixed"]
    need = int(np.ceil(1.2 * 1.0 * rate / MODE_INTERVAL["fixed"]))
    with pytest.raises(InputError, match=rf"knots: 4 intervals of 0.25 s .* Use knots: {need} or more"):
        solve(model, write_task(tmp_path, {**TASK, "knots": 4}), log=None)
    assert solve(model, write_task(tmp_path, {**TASK, "knots": need}), log=None).converged
    assert start_knots(200) == 50 and start_knots(200, 60) == 100 and start_knots(200, 120) is None


def test_a_run_whose_flow_is_too_coarse_along_its_iterates_goes_on_with_finer_steps(tmp_path, monkeypatch):
    """The light pendulum with one RK4 step per interval (the guess's choice made too coarse): along its
    iterates the flow misses the true one by far more than the verification allows, so the run goes on
    with the steps chosen along them, and its answer verifies without a second solve."""
    import io
    import sys

    solve_module = sys.modules["dlcc.solve"]
    model = light_pendulum(tmp_path)
    monkeypatch.setattr(solve_module, "rk4_substeps", lambda problem, traj, rate=None: (1, rate))
    log = io.StringIO()
    result = solve(model, write_task(tmp_path, TASK), log=log)
    assert "the flow of 1 RK4 steps per interval misses the true one along this iterate" in log.getvalue()
    assert len(result.refinement) == 1 and result.refinement[0]["substeps"] > 1
    assert result.converged and result.verified, result.message


def test_the_lines_between_the_knots_are_read_at_most_at_every_few_substeps(tmp_path, monkeypatch):
    """The points inside an interval where the lines between the knots become rows: every substep end
    up to BETWEEN_POINTS substeps, every few beyond (40 substeps: every third, 13 points), and the
    velocities and sensitivities there are the flow's own at those substep ends."""
    from dlcc.optimize import transcription

    model = light_pendulum(tmp_path)
    task = parse_task(TASK)
    problem = resolve(load_robot(model, task), task)
    traj = initial_guess(problem).trajectory
    every = Shooting(problem, 4).inside_velocities(traj, sensitivities=False)
    assert np.allclose(every.theta, [0.25, 0.5, 0.75])
    some = Shooting(problem, 40).inside_velocities(traj, sensitivities=True)
    assert transcription.BETWEEN_POINTS == 16 and np.allclose(some.theta, np.arange(3, 40, 3) / 40)
    assert some.velocity.shape[1] == some.sensitivity.shape[1] == 13
    monkeypatch.setattr(transcription, "BETWEEN_POINTS", 64)
    full = Shooting(problem, 40).inside_velocities(traj, sensitivities=True)
    assert len(full.theta) == 39
    assert np.array_equal(full.velocity[:, 2::3], some.velocity)
    assert np.array_equal(full.sensitivity[:, 2::3], some.sensitivity)


def test_a_point_far_past_its_line_asks_a_step_for_half_its_reach():
    """A point between the knots whose torque plus K2 times its speed is far past K1 gets a row that asks
    a step to bring it back by at most half of what the step can reach beyond MARGIN (the merit prices
    the rest): asked for all of it, the program is infeasible in any trust region a step keeps to. A
    point near its line is asked for exactly what it lacks."""
    from dlcc.optimize.between import MARGIN, InsideVelocities, between_knot_rows
    from dlcc.optimize.transcription import Layout

    layout = Layout(1, 1, 2, 0, 0, 0, 0)
    K1, K2 = np.array([10.0]), np.array([0.0])
    tau = np.array([[12.0], [9.95]])                       # the chord runs from far past K1 to just inside it
    inside = InsideVelocities(np.array([0.0, 1.0]), np.zeros((1, 2, 1)), np.zeros((1, 2, 1, 5)))
    reach = np.array([MARGIN + 0.3])
    (*_, rhs, _), = between_knot_rows(layout, tau, inside, K1, K2, np.array([0]), reach)
    assert rhs == pytest.approx([-0.5 * 0.3 * 10.0, 10.0 - 9.95])


def test_the_lines_between_the_knots_taken_where_a_solution_breaks_them_give_the_program_with_all():
    """A subproblem takes its rows between the knots lazily: those near their bound first, then those its
    solution breaks. On the PUMA's dynamics-limited task the first rows alone leave some broken, and
    the loop ends on the solution of the program with every row, which breaks none."""
    from dlcc.optimize import make_method
    from dlcc.task import load_task

    task = load_task(ROOT / "tasks" / "puma_dynamics.yaml")
    problem = resolve(load_robot(ROOT / "models" / "puma_track.urdf.xacro", task), task)
    traj = initial_guess(problem).trajectory
    problem.substeps = 4
    method = make_method(problem)
    method.lines_between_knots, method.strict = True, False
    program, _ = method.subproblem(traj, method.transcription.linearize(traj), method.bounds(traj), 0.25)
    lazy = program.lazy
    assert 0 < lazy.first.sum() < len(lazy.first)
    first = method.solve(program.taking(lazy.first))
    assert lazy.broken(first.x).any()
    taken, every = method.solve(program), method.solve(program.taking(np.ones_like(lazy.first)))
    assert taken.ok and every.ok and not lazy.broken(taken.x).any()
    mass = method.layout.mass
    assert taken.x[mass] == pytest.approx(every.x[mass], abs=1e-6)
    assert np.abs(taken.x - every.x).max() < 1e-4 * np.abs(every.x).max()
    assert len(taken.duals) == program.A.shape[0]


def test_a_motion_whose_fastest_mode_outruns_the_knots_names_the_knots_that_follow_it(tmp_path):
    """What a result that does not verify is told about its motion's fastest mode (``solve._outrun``): the
    light pendulum's upright one (closed form above, about 30 1/s) on 4 knots in 1 s is h*rate = 7.5 beyond
    the fixed base's 5, and the knots named are 1.2 T rate / 5; on 10 knots it is followed, and nothing is
    said."""
    from dlcc.solve import MODE_INTERVAL, _outrun

    model = light_pendulum(tmp_path)
    for knots in (4, 10):
        task = parse_task({**TASK, "knots": knots})
        problem = resolve(load_robot(model, task), task)
        guess = initial_guess(problem)
        _, rate = rk4_substeps(problem, guess.trajectory)
        load = MASS + guess.payload
        assert rate == pytest.approx(np.sqrt(9.81 * load * LEVER / (IYY + load * LEVER**2)), rel=0.02)
        said = _outrun(problem, guess.trajectory)
        if knots == 4:
            need = int(np.ceil(1.2 * 1.0 * rate / MODE_INTERVAL["fixed"]))
            assert f"{rate:.3g} 1/s" in said and f"knots: {need} or more" in said and need > 4
        else:
            assert said == ""
