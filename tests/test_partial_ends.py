"""Ends that hold some planned joints and put the payload frame on a pose: the held joints end
exactly at their values, the others reach the pose (chosen by the optimizer where redundant)."""

import json

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import ROOT, write_task
from test_wheeled_ends import cart_arm, cart_arm_task, tool_position

from dlcc.cli import main
from dlcc.result import read_table
from dlcc.robot import render_urdf

BASE = {"base_x": 0.8, "base_y": 0.1, "base_yaw": 0.2}


def cli_solve(model, task_path, out):
    """Exit code, result.json and trajectory.csv of a command-line solve."""
    code = main(["solve", str(model), str(task_path), "--out", str(out), "--quiet", "--no-plots", "--no-html"])
    result = json.loads((out / "result.json").read_text()) if (out / "result.json").exists() else None
    table = read_table(out / "trajectory.csv") if (out / "trajectory.csv").exists() else None
    return code, result, table


@pytest.mark.parametrize("position, free", [({"x": 1.2, "z": 0.5}, False), ({"x": 1.2}, True)])
def test_cart_ends_with_its_base_held(tmp_path, position, free):
    """The cart's base held at the goal, the arm reaching the position: determined by the IK (x, z) or
    left to the optimizer (x alone); the base ends on its values, the tool on the position."""
    model = cart_arm(tmp_path)
    goal = {"position": position, "joints": BASE, "guess": {"shoulder": 0.5, "elbow": -1.0}}
    code, result, table = cli_solve(model, write_task(tmp_path, cart_arm_task(goal)), tmp_path / "out")
    assert code == 0 and result["status"] == "converged" and result["verified"], result["message"]
    assert result["problem"].get("free_ends", []) == (["goal"] if free else [])
    assert result["problem"]["held_at_ends"] == {"goal": sorted(BASE)}
    for n, v in BASE.items():
        assert abs(table[f"q_{n}"][-1] - v) < 1e-6, n
    end = tool_position(model.read_text(), *(table[f"q_{n}"][-1] for n in ("base_x", "base_y", "base_yaw",
                                                                         "shoulder", "elbow")))
    for a, v in position.items():
        k = "xyz".index(a)
        assert abs(end[k] - v) < 1e-3 and abs(table[f"payload_{a}"][-1] - v) < 1e-3, a
    assert result["payload_kg"] > 0.0


def test_track_held_at_the_goal(tmp_path):
    """The UR5 on its track (tasks/ur5_track.yaml, 30 knots) with the track held at 1.7 m at the goal:
    the six arm joints reach the goal position with three joints of redundancy."""
    task = yaml.safe_load((ROOT / "tasks" / "ur5_track.yaml").read_text())
    task["knots"] = 30
    task["goal"]["joints"] = {"track": 1.7}
    del task["goal"]["guess"]["track"]
    model = ROOT / "models" / "ur5_track.urdf.xacro"
    code, result, table = cli_solve(model, write_task(tmp_path, task), tmp_path / "out")
    assert code == 0 and result["status"] == "converged" and result["verified"], result["message"]
    assert result["problem"]["free_ends"] == ["start", "goal"]
    assert result["problem"]["held_at_ends"] == {"goal": ["track"]}
    assert abs(table["q_track"][-1] - 1.7) < 1e-6
    assert table["q_track"][0] != pytest.approx(1.7, abs=0.1)  # the start's track is free
    robot = pin.buildModelFromXML(render_urdf(model))
    data = robot.createData()
    q = pin.neutral(robot)
    for n in result["problem"]["planned"]:
        q[robot.joints[robot.getJointId(n)].idx_q] = table[f"q_{n}"][-1]
    pin.framesForwardKinematics(robot, data, q)
    end = data.oMf[robot.getFrameId("ee_link")].translation
    assert np.linalg.norm(end - task["goal"]["position"]) < 1e-3
    assert np.linalg.norm([table[f"payload_{a}"][-1] for a in "xyz"] - np.array(task["goal"]["position"])) < 1e-3


def test_held_joint_not_planned(tmp_path, capsys):
    """A held joint that is not planned (a diff drive's wheel) is refused, exit 2, naming it."""
    goal = {"position": {"x": 1.2, "z": 0.5}, "joints": {**BASE, "wheel_left_joint": 0.0}}
    code, result, _ = cli_solve(cart_arm(tmp_path), write_task(tmp_path, cart_arm_task(goal)), tmp_path / "out")
    assert code == 2 and result is None
    err = capsys.readouterr().err
    assert "goal.joints" in err and "wheel_left_joint" in err and "not a planned joint" in err


def test_unreachable_with_its_joints_held(tmp_path, capsys):
    """A position out of reach from the held base is the unreachable-end error, saying what was held."""
    goal = {"position": {"x": 2.5}, "joints": BASE}
    code, _, _ = cli_solve(cart_arm(tmp_path), write_task(tmp_path, cart_arm_task(goal)), tmp_path / "out")
    err = capsys.readouterr().err
    assert code == 2 and "not reachable" in err and "base_x held at 0.8" in err, err
