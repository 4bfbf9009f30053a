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

from conftest import ROOT, write_task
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


def test_joints_named_as_passive_are_not_held_by_a_motor(tmp_path):
    """A held joint named like a suspension, caster or wheel rolls or springs (TIAGo's suspension would
    need 116 N of its 100 N 'effort' just to stand): not bounded, unless the task gives its K1."""
    for name in ("suspension_left_joint", "caster_pivot", "rear_wheel"):
        parts = [p.replace('name="shoulder"', f'name="{name}"') for p in ARM]
        path = write_urdf(tmp_path, *parts, name=f"{name}.urdf")
        raw = arm_task(0.3)
        raw["joints"]["locked"] = {name: 0.3}
        assert load_robot(path, parse_task(raw)).held_lines == {}
        raw["actuators"] = {name: {"K1": 40.0, "K2": 0.0}}
        assert load_robot(path, parse_task(raw)).held_lines[name].K1 == 40.0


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


def test_the_lp_bounds_a_locked_joint_along_the_motion(tmp_path, capsys):
    """Upright shoulder given K1 = 10 N*m: a rest-to-rest 1 m in 1 s accelerates at 4 m/s^2 at least at
    its peak, so the shoulder's m_L a 0.5 <= 10 caps the payload at 5 kg, well below what the rail alone
    carries (braked, 'bounded: false'). The LP bounds the held joint at the knots, and the result
    verifies within its line."""
    path = write_urdf(tmp_path, *ARM)
    payloads = {}
    for line in ({"K1": 10.0, "K2": 0.0}, {"bounded": False}):
        out = tmp_path / f"out{len(payloads)}"
        t = write_task(tmp_path, arm_task(-np.pi / 2, shoulder_line=line))
        code = main(["solve", str(path), str(t), "--out", str(out), "--quiet", "--no-plots", "--no-html"])
        capsys.readouterr()
        result = json.loads((out / "result.json").read_text())
        assert code == 0 and result["verified"], result["failed_checks"]
        assert result["problem"]["actuators"]["shoulder"] == ({"K1": 10.0, "K2": 0.0} if "K1" in line else line)
        assert main(["verify", str(out)]) == 0  # the result's own problem holds the held joint's line
        payloads[len(payloads)] = result["payload_kg"], result["verification"].get("held_torque_violation")
    (held, check), (braked, none) = payloads[0], payloads[1]
    assert 3.0 < held <= 10.0 / (LEVER * 4.0) and braked > 1.5 * held
    assert check["joint"] == "shoulder" and check["percent_of_K1"] <= 0.5 and none is None


def test_the_held_torques_linearization_matches_finite_differences():
    """On example-robot-data's UR5 with its wrist locked sideways, the held wrist joints' torques along a
    motion of the three planned joints and their Jacobians on (q_p, qd_p, tau_p, m_L), through the
    planned accelerations: central differences agree."""
    task = parse_task({"payload_frame": "tool0", "time": 2.0, "knots": 10,
                       "joints": {"planned": ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"],
                                  "locked": {"wrist_1_joint": -0.8, "wrist_2_joint": 1.57, "wrist_3_joint": 0.3}},
                       "start": {"joints": {"shoulder_pan_joint": 0.0, "shoulder_lift_joint": -1.8, "elbow_joint": 1.8}},
                       "goal": {"joints": {"shoulder_pan_joint": 1.2, "shoulder_lift_joint": -1.9, "elbow_joint": 1.9}}})
    dyn = resolve(load_robot("example-robot-data/robots/ur_description/urdf/ur5_robot.urdf", task), task).dynamics
    assert dyn.held.names == ["wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    rng = np.random.default_rng(3)
    Q, V, tau, A_r, m = rng.normal(size=(4, 3)), rng.normal(size=(4, 3)), 30 * rng.normal(size=(4, 3)), \
        np.zeros((4, 0)), 2.0

    def held(Q, V, tau, m):
        A = dyn._full_accelerations(dyn.accelerations(Q, V, tau, A_r, m), A_r)
        return dyn.held.torques(Q, V, A, m)

    tau_h, Tq, Tv, Tu, Tm = dyn.held.torque_linearize(dyn, Q, V, A_r, m, dyn.linearize(Q, V, tau, A_r, m))
    assert tau_h == pytest.approx(held(Q, V, tau, m), abs=1e-10)
    eps = 1e-6
    for T, which in ((Tq, 0), (Tv, 1), (Tu, 2)):
        for i in range(3):
            e = np.zeros((4, 3))
            e[:, i] = eps
            args = [Q, V, tau]
            plus, minus = list(args), list(args)
            plus[which], minus[which] = args[which] + e, args[which] - e
            numeric = (held(*plus, m) - held(*minus, m)) / (2 * eps)
            assert np.abs(T[:, :, i] - numeric).max() <= 1e-5 * max(1.0, np.abs(numeric).max())
    assert np.abs(Tq).max() > 1.0 and np.abs(Tu).max() > 1e-3
    assert Tm == pytest.approx((held(Q, V, tau, m + eps) - held(Q, V, tau, m - eps)) / (2 * eps), abs=1e-6)


def test_a_held_joints_failure_between_the_knots_is_refined(monkeypatch):
    """The LP bounds a held joint at the torque knots only: a converged result that fails on a held joint
    between them is solved again on twice the knots, as one that fails a planned joint's line is."""
    from types import SimpleNamespace

    import dlcc.refine as refining
    from dlcc.result import Result

    calls = []

    def run(problem, seed, between=False):
        calls.append(problem.m)
        return Result(5.0, 0.0, None, {}, True, "not_verified", "converged", [], 0.0, {}, verified=False,
                      failed_checks=["held: the held shoulder joint needs 3% of K1 more"], verification={}), seed

    monkeypatch.setattr(refining, "at_knots", lambda problem, m: SimpleNamespace(m=m, task=problem.task))
    monkeypatch.setattr(refining, "interpolate", lambda traj, coarse, fine: None)
    refining.refine(SimpleNamespace(m=10, task=SimpleNamespace(transcription="trapezoidal")), None, run, 40)
    assert calls[:2] == [10, 20]


def test_a_free_end_is_held_by_its_held_joints_too(tmp_path, capsys):
    """The UR5 on its track with its wrist locked and wrist_1's motor given 6 N*m, both ends positions
    (four planned joints: the optimizer picks the configurations). The ends' holding rows count the
    held wrist, so the payload is at most what those configurations hold at rest, all joints counted,
    and the verification's own check of the ends agrees; 5% more payload fails it there."""
    from dlcc import load_result
    from dlcc.verify import failed_checks, verify

    raw = {"payload_frame": "ee_link", "time": 2.0, "knots": 30,
           "joints": {"planned": ["track", "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"],
                      "locked": {"wrist_1_joint": -1.2, "wrist_2_joint": 1.5, "wrist_3_joint": 0.0}},
           "actuators": {"wrist_1_joint": {"K1": 6.0, "K2": 0.0}},
           "start": {"position": [0.6, 0.4, 0.4]}, "goal": {"position": [1.6, 0.3, 0.5]}}
    out = tmp_path / "out"
    code = main(["solve", str(ROOT / "models" / "ur5_track.urdf.xacro"), str(write_task(tmp_path, raw)),
                 "--out", str(out), "--quiet", "--no-plots", "--no-html"])
    capsys.readouterr()
    result = load_result(out)
    assert code == 0 and result.verified
    assert result.payload_kg <= min(result.static_capacity_kg.values()) * (1 + 1e-6)
    ends = result.verification["end_hold_violation"]
    assert ends["percent_of_K1"] <= 0.5
    result.payload_kg *= 1.05
    assert any(c.startswith("ends: holding the") for c in failed_checks(verify(result)))
