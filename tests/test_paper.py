"""The paper's example end to end through the CLI: the feasible reading and the literal one."""

import json

import numpy as np
import pytest

from dlcc.cli import main
from dlcc.result import load_result

from conftest import PUMA, TASKS


@pytest.fixture(scope="module")
def feasible(tmp_path_factory):
    out = tmp_path_factory.mktemp("feasible")
    code = main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(out),
                 "--quiet", "--no-plots", "--no-html"])
    return code, out


def test_feasible_reading_converges_to_the_goal_statics(feasible):
    """z0 = 0: converges, above the initial payload, at most (here: at) the goal's static capacity."""
    code, out = feasible
    result = json.loads((out / "result.json").read_text())
    assert code == 0 and result["converged"]
    assert result["payload_kg"] > result["initial_payload_kg"]
    assert result["static_capacity_kg"]["start"] == pytest.approx(18.0533, abs=1e-3)
    assert result["static_capacity_kg"]["goal"] == pytest.approx(2.8635, abs=1e-3)
    assert result["payload_kg"] <= result["static_capacity_kg"]["goal"] + 1e-9
    assert result["payload_kg"] == pytest.approx(result["static_capacity_kg"]["goal"], rel=1e-6)
    assert result["initial_violation"]["joint"] == "track"
    assert result["initial_violation"]["excess"] == pytest.approx(7.2, abs=0.1)


def test_at_the_static_capacity_a_newton_step_meets_the_dynamics(feasible):
    """Once the payload reaches the goal's static capacity, the run ends with Newton steps onto the
    dynamics at that payload (the least steps that meet the linearized defects) instead of full
    steps: the paper's task in at most 5 iterations, the last one such a step (no ratio is judged),
    at the same payload, its defects within tolerance, and the result verifies."""
    code, out = feasible
    result = json.loads((out / "result.json").read_text())
    its = result["iterations"]
    assert len(its) <= 5 and result["verified"]
    last, before = its[-1], its[-2]
    assert last["accepted"] and last["ratio"] is None  # NaN, written as null
    assert last["payload_kg"] == pytest.approx(result["static_capacity_kg"]["goal"], rel=1e-9)
    assert before["payload_kg"] == pytest.approx(last["payload_kg"], rel=1e-12)
    assert before["max_defect"] > 1e-6 >= last["max_defect"]
    assert "static capacity" in result["message"]


def test_result_holds_the_resolved_problem(feasible):
    """result.json's problem is enough to re-solve: endpoints by joint, T, knots, K1/K2, limits."""
    _, out = feasible
    problem = json.loads((out / "result.json").read_text())["problem"]
    assert problem["planned"] == ["track", "waist", "shoulder"]
    assert problem["prescribed"]["elbow"]["start"] == pytest.approx(np.pi / 4 - np.pi)
    assert np.degrees(problem["q_start"]["shoulder"]) == pytest.approx(29.1, abs=0.1)
    assert np.degrees(problem["q_goal"]["shoulder"]) == pytest.approx(-5.3, abs=0.1)
    assert problem["actuators"]["shoulder"] == {"K1": 30.0, "K2": 4.68}
    assert problem["time_s"] == 2.4 and problem["knots"] == 50
    assert problem["limits"]["track"] == [0.0, 2.0]


def test_returned_trajectory_respects_bounds_and_reaches_goal(feasible):
    """The CSV's torques lie within their torque-speed lines; the motion ends at rest at the goal."""
    _, out = feasible
    r = load_result(out)
    t = r.trajectory
    for joint in ("track", "waist", "shoulder"):
        tau, lo, hi = (t[f"{k}_{joint}"][:-1] for k in ("tau", "tau_min", "tau_max"))
        assert np.all(tau <= hi + 1e-6) and np.all(tau >= lo - 1e-6)
        assert abs(t[f"qd_{joint}"][-1]) < 1e-4
    assert np.allclose([t["payload_x"][-1], t["payload_y"][-1], t["payload_z"][-1]], [1.3, 0.4, 0.3], atol=1e-4)
    assert np.allclose([t["payload_x"][0], t["payload_y"][0], t["payload_z"][0]], [0.5, 0.2, 0.3], atol=1e-9)
    assert len(r.iterations) >= 2 and r.iterations[-1]["max_defect"] <= 1e-6


def test_literal_reading_is_diagnosed(tmp_path, capsys):
    """z0 = 0.4: exit 1 naming the shoulder, the goal, and the 10.58 N*m it lacks."""
    code = main(["solve", str(PUMA), str(TASKS / "puma_paper.yaml"), "--out", str(tmp_path / "o")])
    text = capsys.readouterr().out
    assert code == 1
    assert "shoulder" in text and "40.58 N*m" in text and "10.58 N*m" in text and "31.53" in text
    result = json.loads((tmp_path / "o" / "result.json").read_text())
    assert result["status"] == "infeasible" and not result["converged"]
    assert result["diagnosis"]["joint"] == "shoulder" and result["diagnosis"]["where"] == "goal"
    assert result["diagnosis"]["short_by"] == pytest.approx(10.58, abs=0.01)


def test_cartesian_line_guess_follows_the_line(tmp_path, feasible_task):
    """The paper's initial trajectory: the payload frame on the straight line, at rest at both ends."""
    from dlcc import solve
    from conftest import write_task

    feasible_task["initial_guess"] = "cartesian_line"
    feasible_task["max_iterations"] = 1
    r = solve(PUMA, write_task(tmp_path, feasible_task), log=None, check=False)
    t = r.initial_trajectory
    p = np.column_stack([t["payload_x"], t["payload_y"], t["payload_z"]])
    a, b = np.array([0.5, 0.2, 0.3]), np.array([1.3, 0.4, 0.3])
    along = (p - a) @ (b - a) / np.dot(b - a, b - a)
    assert np.allclose(p, a + np.outer(along, b - a), atol=1e-9)
    assert along[0] == pytest.approx(0, abs=1e-9) and along[-1] == pytest.approx(1, abs=1e-9)
    assert np.all(np.diff(along) >= -1e-12)
    for joint in ("track", "waist", "shoulder"):
        assert abs(t[f"qd_{joint}"][0]) < 1e-9 and abs(t[f"qd_{joint}"][-1]) < 1e-9


def test_after_newton_steps_fail_at_the_capacity_they_wait_until_the_iterate_is_ten_times_nearer(monkeypatch):
    """With the Newton steps made to fail, the paper's task stays at the capacity off the dynamics;
    each later attempt comes only once the iterate misses the dynamics and the goal ten times less."""
    from itertools import pairwise

    from dlcc import solve
    from dlcc.optimize import method as methods

    misses = []

    def failing(self, traj, lin, radius, record, at_capacity=True):
        misses.append(max(np.abs(lin[0]).max(), float(np.abs(self.end_error(traj)).max())))
        return None, False

    monkeypatch.setattr(methods.Method, "settled", failing)
    solve(str(PUMA), TASKS / "puma_shoulder_origin.yaml", log=None, check=False)
    assert len(misses) >= 1
    assert all(b <= methods.SETTLE_AGAIN * a for a, b in pairwise(misses))
