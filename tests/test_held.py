"""Held joints carry load: a locked joint's motor holds it still, up to its stall torque, and the static
capacity and the verification count it. The model: a 5 kg cart on a rail (planned, 100 N) carrying a
shoulder about y (locked) whose 2 kg link has its mass on the axis and the payload 0.5 m out along it."""

import json

import numpy as np
import pytest

from dlcc.cli import main
from dlcc.problem import resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task

from conftest import write_task
from test_urdf import ARM, write_urdf

G, LEVER = 9.81, 0.5


def arm_task(shoulder, time=1.0, knots=10, shoulder_line=None, travel=1.0):
    raw = {"payload_frame": "tip", "time": time, "knots": knots,
           "joints": {"planned": ["slide"], "locked": {"shoulder": shoulder}},
           "start": {"joints": {"slide": 0.2}}, "goal": {"joints": {"slide": 0.2 + travel}}}
    if shoulder_line is not None:
        raw["actuators"] = {"shoulder": shoulder_line}
    return raw


def test_a_locked_joint_decides_the_static_capacity(tmp_path):
    """The locked shoulder, its link horizontal at 0.3 rad below, holds m_L g 0.5 cos(0.3) with its
    100 N*m: the capacity is 100 / (g 0.5 cos 0.3); with 'bounded: false' (a brake) the rail, which
    carries no weight, leaves it unbounded."""
    path = write_urdf(tmp_path, *ARM)
    robot = load_robot(path, parse_task(arm_task(0.3)))
    assert robot.held_lines["shoulder"].K1 == 100.0 and robot.planned == ["slide"]
    problem = resolve(robot, parse_task(arm_task(0.3)))
    assert problem.capacity["start"].joint == "shoulder"
    assert problem.capacity["start"].kg == pytest.approx(100.0 / (G * LEVER * np.cos(0.3)), rel=1e-9)
    braked = parse_task(arm_task(0.3, shoulder_line={"bounded": False}))
    assert not load_robot(path, braked).held_lines
    assert np.isinf(resolve(load_robot(path, braked), braked).capacity["start"].kg)


def test_a_locked_joints_torque_along_a_motion_is_its_share_of_the_load(tmp_path):
    """The shoulder locked upright (-pi/2: the link along +z) feels no weight; the cart accelerating at a
    along the rail makes it hold m_L a 0.5 about y (the link's own mass sits on the axis)."""
    path = write_urdf(tmp_path, *ARM)
    task = parse_task(arm_task(-np.pi / 2))
    dyn = resolve(load_robot(path, task), task).dynamics
    a = np.array([[-2.0], [0.0], [3.0]])
    Q, V = np.full((3, 1), 0.7), np.array([[0.4], [1.0], [-0.2]])
    for m in (0.0, 4.0):
        assert np.abs(dyn.held.torques(Q, V, a, m)[:, 0]) == pytest.approx(np.abs(m * LEVER * a[:, 0]), abs=1e-9)


def test_a_motion_a_locked_joint_cannot_hold_is_not_verified(tmp_path, capsys):
    """Upright shoulder given K1 = 10 N*m: the rail's bang-bang 1 m in 1 s accelerates at up to about
    4 m/s^2, so the payload it carries (about 100 / 4 - 7 kg) asks the shoulder for far more than
    m_L a 0.5 <= 10. The LP does not bound a held joint along the motion: the verification says which
    joint, exit 1, and no refinement is tried (more knots do not change it)."""
    path = write_urdf(tmp_path, *ARM)
    out = tmp_path / "out"
    t = write_task(tmp_path, arm_task(-np.pi / 2, shoulder_line={"K1": 10.0, "K2": 0.0}))
    code = main(["solve", str(path), str(t), "--out", str(out), "--quiet", "--no-plots", "--no-html"])
    capsys.readouterr()
    result = json.loads((out / "result.json").read_text())
    assert code == 1 and result["status"] == "not_verified"
    assert {run["knots"] for run in result["refinement"]} == {10}  # no finer grid
    assert any(c.startswith("held: the held shoulder joint needs") for c in result["failed_checks"])
    held = result["verification"]["held_torque_violation"]
    assert held["joint"] == "shoulder" and held["percent_of_K1"] > 50.0
