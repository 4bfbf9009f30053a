"""Grid refinement: a converged result that does not verify is solved again on more knots."""

import json
import re

import numpy as np
import pytest

from dlcc.cli import main
from dlcc.problem import resolve
from dlcc.refine import at_knots, interpolate, max_knots_for
from dlcc.robot import load_robot
from dlcc.task import parse_task
from dlcc.trajectory import Trajectory

from conftest import MODELS, ROOT

UR5 = ROOT / "models" / "ur5_track.urdf.xacro"
UR5_07 = ROOT / "tasks" / "study" / "ur5_07.yaml"


def pendulum(knots, T=1.0, swing=1.2):
    task = parse_task({"payload_frame": "tip", "time": T, "knots": knots, "joints": {"planned": ["pivot"]},
                       "start": {"joints": {"pivot": 0.0}}, "goal": {"joints": {"pivot": swing}}})
    return resolve(load_robot(MODELS / "pendulum.urdf", task), task)


def quintic(t, T=1.0, swing=1.2):
    """The pendulum's quintic rest-to-rest swing: angle, rate and acceleration at ``t``."""
    s = t / T
    return (swing * (10 * s**3 - 15 * s**4 + 6 * s**5), swing * (30 * s**2 - 60 * s**3 + 30 * s**4) / T,
            swing * (60 * s - 180 * s**2 + 120 * s**3) / T**2)


def swing_on(problem, mass=0.5):
    """The quintic swing at ``problem``'s knots, with the inverse-dynamics torques that produce it."""
    q, v, a = (x[:, None] for x in quintic(problem.t))
    tau = problem.dynamics.inverse_dynamics(q, v, a, mass)
    return Trajectory(q, v, tau, mass)


@pytest.mark.parametrize("coarse", [10, 20])
def test_interpolation_reproduces_a_quintic_swing(coarse):
    """From m knots of a quintic swing (1.2 rad in 1 s) onto 4m: the positions and velocities match
    the quintic within the cubic Hermite bound h^4/384 max|x''''| (1.1e-4 rad and 2.25e-4 rad/s at
    m = 10; 16 times less at m = 20), the knots exactly, the payload kept, the torques linear."""
    problem = pendulum(coarse)
    finer = at_knots(problem, 4 * coarse)
    seed = interpolate(swing_on(problem), problem, finer)
    q, v, _ = quintic(finer.t)
    h = 1.0 / coarse
    assert np.abs(seed.Q[:, 0] - q).max() <= 1.001 * h**4 / 384 * 360 * 1.2
    assert np.abs(seed.V[:, 0] - v).max() <= 1.001 * h**4 / 384 * 720 * 1.2  # attained: x^(5) is constant
    assert np.abs(seed.Q[::4, 0] - q[::4]).max() < 1e-12 and seed.mass == 0.5
    assert seed.tau.shape == (4 * coarse + 1, 1)
    exact = swing_on(problem).tau[:, 0]
    assert np.allclose(seed.tau[::4, 0], exact) and np.allclose(seed.tau[2::4, 0], (exact[:-1] + exact[1:]) / 2)
    assert finer.m == 4 * coarse and finer.task.knots == 4 * coarse and problem.m == coarse


def test_refined_seed_nearly_meets_the_finer_dynamics():
    """The interpolated swing is already close to a trajectory of the finer grid: its RK4 defects on
    it are small (the iteration starts next to a solution, not from scratch)."""
    from dlcc.optimize.transcription import make_transcription

    problem = pendulum(10)
    finer = at_knots(problem, 20)
    seed = interpolate(swing_on(problem), problem, finer)
    assert np.abs(make_transcription(finer).defects(seed)).max() < 0.02


def test_knot_cap():
    """The cap: --max-knots, else the task's max_knots, else 400; never below the task's knots;
    the condensed LP is refined only when asked."""
    problem = pendulum(50)
    assert max_knots_for(problem.task) == 400
    assert max_knots_for(problem.task, override=120) == 120
    assert max_knots_for(problem.task, override=20) == 50
    assert max_knots_for(problem.task, "condensed") == 50
    problem.task.max_knots = 90
    assert max_knots_for(problem.task) == 90


def solve_cli(tmp_path, *extra):
    out = tmp_path / "out"
    code = main(["solve", str(UR5), str(UR5_07), "--knots", "20", "--out", str(out), "--quiet", "--no-plots",
                 "--no-html", *extra])
    return code, json.loads((out / "result.json").read_text())


def test_a_result_that_fails_verification_verifies_after_refinement(tmp_path, capsys):
    """ur5_07 at 20 knots converges but its planned shoulder pan needs 2.4% of K1 more than its line
    between the knots, so it is solved again there with the lines between the knots as rows; then its
    prescribed wrist 1 needs 2.6% (its line is not a row), 0.65% at 40 knots, and at 80 knots it
    verifies: exit 0, solved at 80 knots, the history kept."""
    code, r = solve_cli(tmp_path)
    assert code == 0 and r["status"] == "converged" and r["verified"] is True
    assert r["problem"]["knots"] == 80 > 20
    assert [(h["knots"], h["lines_between_knots"]) for h in r["refinement"]] == [(20, False), (20, True),
                                                                               (40, True), (80, True)]
    assert [h["verified"] for h in r["refinement"]] == [False, False, False, True]
    assert r["refinement"][0]["failed_checks"][0].startswith("torque: the ")
    assert sum(h["iterations"] for h in r["refinement"]) == len(r["iterations"])
    assert {i["knots"] for i in r["iterations"]} == {20, 40, 80}
    assert "shoulder_pan_joint" in r["refinement"][0]["failed_checks"][0]
    assert "wrist_1_joint" in r["refinement"][1]["failed_checks"][0]
    lines = (tmp_path / "out" / "trajectory.csv").read_text().splitlines()
    assert len(lines) == 1 + 81
    assert main(["verify", str(tmp_path / "out")]) == 0


def test_refinement_prints_one_line_per_refinement(tmp_path, capsys):
    """Each refinement says why and to how many knots, from the current solution."""
    out = tmp_path / "out"
    main(["solve", str(UR5), str(UR5_07), "--knots", "20", "--max-knots", "40", "--out", str(out),
          "--no-plots", "--no-html"])
    text = capsys.readouterr().out
    assert text.count("refining to") == 1
    assert re.search(r"verification failed at m = 20 \(torque: the \w+ joint needs \d+(\.\d+)?% of K1", text)
    assert "refining to m = 40 from the current solution" in text
    assert "not verified at m = 40 (max_knots 40): torque:" in text


def test_a_result_that_cannot_verify_at_the_cap_exits_one(tmp_path):
    """With the cap at the task's own knots no grid is refined (the lines between the knots may still
    become rows there): exit 1, not_verified, the check named."""
    code, r = solve_cli(tmp_path, "--max-knots", "20")
    assert code == 1 and r["status"] == "not_verified" and r["verified"] is False and r["converged"]
    assert r["problem"]["knots"] == 20 and {h["knots"] for h in r["refinement"]} == {20}
    assert any(c.startswith("torque: the ") and "% of K1 more than its torque-speed line" in c for c in r["failed_checks"])
    assert "max_knots = 20" in r["message"]


def test_max_knots_is_validated(tmp_path, capsys):
    """max_knots in a task, like knots, is a whole number from 2 to 10000 (exit 2, nothing written)."""
    import yaml

    from conftest import write_task

    task = yaml.safe_load(UR5_07.read_text())
    for bad, needle in ((1, "at least 2"), (10**8, "more than 10000"), ("many", "whole number"), (True, "whole")):
        task["max_knots"] = bad
        out = tmp_path / "out"
        code = main(["solve", str(UR5), str(write_task(tmp_path, task)), "--out", str(out), "--quiet"])
        err = capsys.readouterr().err
        assert code == 2 and "max_knots" in err and needle in err and not out.exists()
    code = main(["solve", str(UR5), str(UR5_07), "--max-knots", "1", "--out", str(tmp_path / "o"), "--quiet"])
    assert code == 2 and "--max-knots" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_refinement_stops_when_it_does_not_help():
    """A failed check that a doubling of the knots leaves where it was (here: a joint limit passed by
    the same 3e-4 rad at every knot count) ends the refinement, instead of running up to the cap."""
    from dlcc.refine import refine
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(10)
    seen, lines = [], []

    def run(p, seed, between=False):
        seen.append(p.m)
        r = Result(1.0, 0.0, None, {}, True, "converged", "done", [], 0.0, {})
        record_verification(r, {"torque_violation": {"percent_of_K1": 0.0, "joint": "pivot", "time_s": 0.0},
                                "joint_limit_violation": {"max": 3e-4, "joint": "pivot", "time_s": 0.5},
                                "interval_position_drift": 0.0, "interval_velocity_drift": 0.0})
        r.status = "not_verified"
        return r, swing_on(p)

    result = refine(problem, swing_on(problem), run, 400, lines.append)
    assert seen == [10, 20] and result.status == "not_verified"
    assert "did not bring the failed checks closer to passing" in lines[-2]
    assert "refinement stopped there" in result.message


def test_a_refinement_that_fails_keeps_the_coarser_result():
    """Never less than found: when the solve on twice the knots does not converge (here: it carries
    nothing), the converged result it started from is returned, not verified, with both runs named."""
    from dlcc.refine import refine
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(10)
    seen, lines = [], []

    def run(p, seed, between=False):
        seen.append(p.m)
        if p.m > 10:
            return Result(0.0, 0.0, None, {}, False, "not_converged", "the LP was infeasible", [], 0.0,
                          {}), seed
        r = Result(2.5, 0.0, None, {}, True, "converged", "done", [], 0.0, {})
        record_verification(r, {"torque_violation": {"percent_of_K1": 3.0, "joint": "pivot", "time_s": 0.1},
                                "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                                "interval_position_drift": 0.0, "interval_velocity_drift": 0.0})
        r.status = "not_verified"
        return r, swing_on(p)

    result = refine(problem, swing_on(problem), run, 400, lines.append)
    assert seen == [10, 20]
    assert result.payload_kg == 2.5 and result.status == "not_verified" and result.exit_code == 1
    assert "The result at m = 10 is kept: refining to m = 20 did not converge" in result.message
    assert [h["knots"] for h in result.refinement] == [10, 20]


def test_a_stopped_run_whose_best_iterate_misses_its_knots_is_solved_again_with_a_finer_flow(monkeypatch):
    """A run stopped by its cap whose best iterate meets the discretized dynamics but not the robot's
    (the flow too coarse along it: its knots are missed) is solved again from it with more RK4 steps;
    the re-solve's verified, lower payload is returned, not the overstated one, and an unverified
    best iterate is said not to verify."""
    from dlcc import refine as refining
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(10)
    seen, lines = [], []
    monkeypatch.setattr(refining, "_finer_flow", lambda result, p, traj: 4 if p.substeps < 4 else None)

    def run(p, seed, between=False):
        seen.append(p.substeps)
        r = Result(7.1 if p.substeps < 4 else 6.7, 0.0, None, {}, False, "not_converged", "capped", [], 0.0, {})
        record_verification(r, {"torque_violation": {"percent_of_K1": 0.1, "joint": "pivot", "time_s": 0.1},
                                "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                                "interval_position_drift": 0.3 if p.substeps < 4 else 0.0,
                                "interval_velocity_drift": 0.0})
        return r, swing_on(p)

    problem.substeps = 1
    result = refining.refine(problem, swing_on(problem), run, 400, lines.append)
    assert seen == [1, 4]
    assert result.payload_kg == 6.7 and result.verified and result.status == "not_converged"
    assert [h["substeps"] for h in result.refinement] == [1, 4]
    assert "the best iterate at m = 10 does not verify" in lines[0]


def test_start_knots_halve_down_to_about_fifty():
    from dlcc.refine import start_knots

    assert [start_knots(m) for m in (50, 99, 100, 150, 200, 400, 401)] == [None, None, 50, 75, 50, 50, 50]


def test_grid_sequencing_solves_on_fewer_knots_first(monkeypatch):
    """A task on 40 knots started on 10: the first run gets the guess sampled on 10 knots, the second
    the first one's answer on 40 (the pendulum's quintic swing, so its knots match the swing), and
    a second run that fails keeps the first one's verified motion (never less than found)."""
    from dlcc.refine import refine
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(40)
    seen, lines = [], []

    def verified(payload):
        r = Result(payload, 0.0, None, {}, True, "converged", "done", [], 0.0, {})
        record_verification(r, {"torque_violation": {"percent_of_K1": 0.0, "joint": "pivot", "time_s": 0.0},
                                "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                                "interval_position_drift": 0.0, "interval_velocity_drift": 0.0})
        return r

    def run(p, seed, between=False):
        seen.append((p.m, len(seed.Q)))
        q, _, _ = quintic(p.t)
        assert np.abs(seed.Q[:, 0] - q).max() < 2e-3  # the quintic, sampled or interpolated
        return verified(2.0 if p.m == 10 else 2.1), swing_on(p)

    result = refine(problem, swing_on(problem), run, 400, lines.append, start=10)
    assert seen == [(10, 11), (40, 41)] and result.payload_kg == 2.1 and result.verified
    assert [(h["knots"], h["sequencing"]) for h in result.refinement] == [(10, True), (40, False)]
    assert "grid sequencing: solved first on m = 10" in result.message
    assert lines[0].startswith("grid sequencing: solving first on m = 10 knots")

    def failing(p, seed, between=False):
        if p.m == 40:
            return Result(0.0, 0.0, None, {}, False, "not_converged", "the LP was infeasible", [], 0.0,
                          {}), seed
        return run(p, seed, between)

    kept = refine(problem, swing_on(problem), failing, 400, start=10)
    assert kept.payload_kg == 2.0 and kept.verified and "did not converge" in kept.message


def test_a_stop_request_during_the_first_run_of_a_sequence_ends_there(monkeypatch):
    """A stop requested while the grid-sequenced solve runs on its first, coarser knots: no run on
    the task's own knots follows, and the result says it was interrupted before them."""
    from dlcc import interrupt
    from dlcc.refine import refine
    from dlcc.result import Result

    seen = []

    def run(p, seed, between=False):
        seen.append(p.m)
        return Result(1.5, 0.0, None, {}, False, "interrupted", "interrupted", [], 0.0, {}), swing_on(p)

    monkeypatch.setattr(interrupt, "requested", lambda: True)
    problem = pendulum(40)
    result = refine(problem, swing_on(problem), run, 400, start=10)
    assert seen == [10] and result.status == "interrupted" and result.payload_kg == 1.5
    assert "Interrupted before solving on the task's m = 40 knots" in result.message


def test_an_infeasible_first_run_of_a_sequence_leaves_the_answer_to_the_tasks_knots():
    """A task that no motion meets even without payload on the first, coarser knots is solved again on
    its own knots, from the initial guess: the coarse grid's diagnosis does not answer for them."""
    from dlcc.refine import refine
    from dlcc.result import Result

    seen, seeds = [], []
    problem = pendulum(40)
    initial = swing_on(problem)

    def run(p, seed, between=False):
        seen.append(p.m)
        seeds.append(seed)
        if p.m == 10:
            return Result(0.0, 0.0, None, {}, False, "infeasible", "the rail needs 5 N more", [], 0.0, {}), seed
        return Result(1.5, 0.0, None, {}, True, "converged", "solved", [], 0.0, {}, verified=True), seed

    result = refine(problem, initial, run, 400, start=10)
    assert seen == [10, 40] and seeds[1] is initial
    assert result.status == "converged" and result.payload_kg == 1.5
    assert [h["status"] for h in result.refinement] == ["infeasible", "converged"]


@pytest.mark.parametrize("drift, expected", [(0.0, [(10, False), (10, True)]),
                                             (0.15, [(10, False), (20, False)])])
def test_a_flow_that_misses_its_knots_is_refined_not_given_rows(drift, expected):
    """A result that breaks a planned joint's line between the knots is solved again on its knots
    with the lines as rows; if its flow also misses the knots (the transcription is too coarse),
    rows would not make it finer, so the grid is refined instead."""
    from dlcc.refine import refine
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(10)
    seen = []

    def run(p, seed, between=False):
        seen.append((p.m, between))
        r = Result(1.0, 0.0, None, {}, True, "converged", "done", [], 0.0, {})
        failing = len(seen) == 1
        line = {"percent_of_K1": 3.0 if failing else 0.0, "joint": "pivot", "time_s": 0.1}
        record_verification(r, {"torque_violation": line,
                                "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                                "interval_position_drift": drift if failing else 0.0,
                                "interval_velocity_drift": 0.0})
        if failing:
            r.status = "not_verified"
        return r, swing_on(p)

    result = refine(problem, swing_on(problem), run, 400, between=True)
    assert seen == expected
    # the message says how the result came about: solved again on its knots, or refined
    how = "solved 2 times at m = 10" if expected[-1][0] == 10 else "solved at m = 20 after refining from m = 10"
    assert f"({how}: m = 10 not verified, m = " in result.message


def test_a_flow_too_coarse_along_the_answer_gets_more_steps_not_more_knots():
    """A result that misses its knots although its flow was resolved along the guess is solved again
    on the same knots with the RK4 steps chosen along itself; where those are no more than it had, the
    grid is refined (the case above)."""
    from dlcc.optimize.transcription import rk4_substeps
    from dlcc.refine import ANSWER_MARGIN, refine
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(10)
    problem.substeps = 1
    answer = swing_on(problem)
    needed, _ = rk4_substeps(problem, answer, margin=ANSWER_MARGIN)
    seen = []

    def run(p, seed, between=False):
        seen.append((p.m, p.substeps, between))
        r = Result(1.0, 0.0, None, {}, True, "converged", "done", [], 0.0, {})
        failing = len(seen) == 1
        record_verification(r, {"torque_violation": {"percent_of_K1": 0.0, "joint": "pivot", "time_s": 0.1},
                                "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                                "interval_position_drift": 0.15 if failing else 0.0,
                                "interval_velocity_drift": 0.0})
        if failing:
            r.status = "not_verified"
        return r, answer

    result = refine(problem, answer, run, 400, between=True)
    assert needed > 1 and seen == [(10, 1, False), (10, needed, False)]
    assert [h["substeps"] for h in result.refinement] == [1, needed] and result.verified


def test_an_infeasible_finer_solve_is_the_answer_over_a_result_that_does_not_verify():
    """Solved again with a finer flow, a task whose first result misses its knots (no motion the
    torques produce) is found infeasible: that diagnosis is the answer, not the first result's payload."""
    from dlcc.refine import refine
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(10)
    problem.substeps = 1
    answer = swing_on(problem)
    seen = []

    def run(p, seed, between=False):
        seen.append(p.substeps)
        if len(seen) == 2:
            return Result(0.0, 0.0, None, {}, False, "infeasible", "the pivot needs 5 N*m more", [], 0.0, {}), seed
        r = Result(1.0, 0.0, None, {}, True, "converged", "done", [], 0.0, {})
        record_verification(r, {"torque_violation": {"percent_of_K1": 0.0, "joint": "pivot", "time_s": 0.1},
                                "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                                "interval_position_drift": 0.15, "interval_velocity_drift": 0.0})
        r.status = "not_verified"
        return r, answer

    result = refine(problem, answer, run, 400, between=True)
    assert len(seen) == 2 and seen[1] > 1
    assert result.status == "infeasible" and result.exit_code == 1 and result.payload_kg == 0.0
    assert [h["status"] for h in result.refinement] == ["not_verified", "infeasible"]


@pytest.mark.parametrize("between_kg, told", [(1.1166, True), (4.2, False)])
def test_a_verified_result_far_below_the_motion_on_the_knots_alone_is_told_its_grid_is_coarse(between_kg, told):
    """A motion on the knots that breaks a line between them (4.7467 kg, as an xArm7 on a rail did on 30
    knots in 1.3 s) solved again with the lines between the knots as rows: verified at 1.1166 kg, 76% less,
    the result says its grid is coarse for the motion and names twice the knots (on 60 that xArm carries 2.8188
    kg, verified); at 4.2 kg, within COARSE_GRID_SHARE of it, nothing is said."""
    from dlcc.refine import COARSE_GRID_SHARE, refine
    from dlcc.result import Result
    from dlcc.verify import record_verification

    problem = pendulum(10)
    lines = []

    def run(p, seed, between=False):
        r = Result(between_kg if between else 4.7467, 0.0, None, {}, True, "converged", "done", [], 0.0, {})
        record_verification(r, {"torque_violation": {"percent_of_K1": 0.1 if between else 1540.0, "joint": "pivot",
                                                     "time_s": 0.1},
                                "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                                "interval_position_drift": 0.0, "interval_velocity_drift": 0.0})
        if not r.verified:
            r.status = "not_verified"
        return r, swing_on(p)

    result = refine(problem, swing_on(problem), run, 400, lines.append, between=True)
    assert [(h["knots"], h["lines_between_knots"]) for h in result.refinement] == [(10, False), (10, True)]
    assert result.verified and result.payload_kg == between_kg
    said = "m = 10 is coarse for this motion, and more knots (knots: 20) may carry more"
    assert (said in result.message) is told and any(said in line for line in lines) is told
    assert (between_kg < COARSE_GRID_SHARE * 4.7467) is told
    if told:
        assert "it carries 76% less than the motion on the knots alone (4.7467 kg)" in result.message
