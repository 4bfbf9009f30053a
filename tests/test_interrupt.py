"""Interrupting a solve: the first SIGINT or SIGTERM ends the iteration with a complete result whose
status is "interrupted", a second stops at once; a folder never holds a partial result."""

import importlib
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from types import SimpleNamespace

import pytest

from dlcc import interrupt
from dlcc.refine import refine
from dlcc.result import RESULT_FILE, TRAJECTORY_FILE, Result, read_table

from conftest import ROOT, TASKS

EXIT_INTERRUPTED = 130
DEFECT, EPS1 = 1e-6, 1e-4  # the task's tolerances: a progress line at or below them is feasible


def launch(out):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
           "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, "-m", "dlcc.cli", "solve", "models/puma_track.urdf.xacro",
                             "tasks/puma_dynamics.yaml", "--out", str(out), "--no-plots", "--no-html"],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def iteration(line):
    """(payload, feasible) of a progress line, or None for any other line."""
    f = line.split()
    if len(f) < 10 or not f[0].isdigit():
        return None
    return float(f[1]), f[7] == "accept" and float(f[2]) <= EPS1 and float(f[3]) <= DEFECT


def read_until(proc, lines, done):
    """Read stdout lines into ``lines`` until ``done(lines)`` or the end of the output."""
    for line in proc.stdout:
        lines.append(line)
        if done(lines):
            return True
    return False


def finish(proc, lines, timeout=30):
    out, err = proc.communicate(timeout=timeout)
    lines += out.splitlines(keepends=True)
    return proc.returncode, err


def assert_complete_or_nothing(out):
    """The folder is absent or empty, or holds a complete interrupted result; no temporary files."""
    if not out.exists():
        return None
    names = sorted(p.name for p in out.iterdir())
    assert not [n for n in names if n.startswith(".")], names
    if RESULT_FILE not in names:
        assert names == [], names  # nothing new without result.json
        return None
    data = json.loads((out / RESULT_FILE).read_text())
    assert data["status"] == "interrupted" and "interrupted" in data["message"]
    assert data["verified"] is False and "not verified" in data["message"] or data["payload_kg"] == 0.0
    if data["payload_kg"] > 0:
        table = read_table(out / TRAJECTORY_FILE)
        assert all(len(v) == data["problem"]["knots"] + 1 for v in table.values())
    else:
        assert TRAJECTORY_FILE not in names
    return data


def test_sigterm_during_the_iteration_writes_the_best_feasible_result(tmp_path):
    """SIGTERM once iterates meet the dynamics: exit 130, a complete result with status
    "interrupted" carrying at least the last feasible payload printed, and no figures."""
    out = tmp_path / "out"
    proc = launch(out)
    lines = []
    feasible = lambda ls: [r[0] for r in map(iteration, ls) if r and r[1]]
    try:
        assert read_until(proc, lines, lambda ls: len(feasible(ls)) >= 2), "".join(lines)
        proc.send_signal(signal.SIGTERM)
        code, err = finish(proc, lines)
    finally:
        proc.kill()
    printed = feasible(lines)
    assert code == EXIT_INTERRUPTED, err
    data = assert_complete_or_nothing(out)
    assert data is not None and data["payload_kg"] > 0
    assert data["payload_kg"] >= max(printed) - 1e-5  # printed to 5 decimals
    assert not data["converged"] and data["verified"] is False and len(data["refinement"]) == 1
    table = read_table(out / TRAJECTORY_FILE)
    assert len(table["time"]) == data["problem"]["knots"] + 1 == 51
    assert sorted(p.name for p in out.iterdir()) == ["initial_trajectory.csv", RESULT_FILE, TRAJECTORY_FILE]
    assert any(f"interrupted: wrote {out}/" in line for line in lines)


@pytest.mark.parametrize("when", ["at launch", "before the iteration", "twice during the iteration"])
def test_an_early_or_second_signal_leaves_nothing_partial(tmp_path, when):
    """SIGTERM right after launch, before the first iteration, or twice in quick succession: the
    folder holds nothing, or a complete interrupted result; never a partial or temporary file."""
    out = tmp_path / "out"
    proc = launch(out)
    lines = []
    try:
        if when == "before the iteration":
            assert read_until(proc, lines, lambda ls: True)  # the first progress line: the solve has begun
        elif when.startswith("twice"):
            assert read_until(proc, lines, lambda ls: sum(bool(iteration(l)) for l in ls) >= 3)
        proc.send_signal(signal.SIGTERM)
        if when.startswith("twice"):
            time.sleep(0.02)
            proc.send_signal(signal.SIGTERM)
        code, err = finish(proc, lines)
    finally:
        proc.kill()
    assert code in (EXIT_INTERRUPTED, -signal.SIGTERM), err
    assert "Traceback" not in err
    data = assert_complete_or_nothing(out)
    if when == "before the iteration" and data is not None:
        assert data["payload_kg"] == 0.0 or data["iterations"]


def test_the_context_turns_the_first_signal_into_a_request():
    """Inside: the first SIGTERM sets the request, a second raises KeyboardInterrupt, except within
    held(), which postpones it to the block's end; outside: the previous handlers and no request."""
    before = {s: signal.getsignal(s) for s in interrupt.SIGNALS}
    with interrupt.stop_on_signal():
        assert not interrupt.requested()
        os.kill(os.getpid(), signal.SIGTERM)
        assert interrupt.requested()
        done = []
        with pytest.raises(KeyboardInterrupt):
            with interrupt.held():
                os.kill(os.getpid(), signal.SIGINT)
                done.append(True)  # the block runs to its end
        assert done
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGTERM)
    assert {s: signal.getsignal(s) for s in interrupt.SIGNALS} == before
    assert not interrupt.requested()


def test_the_context_is_a_no_op_outside_the_main_thread():
    seen = []

    def body():
        with interrupt.stop_on_signal():
            seen.append(signal.getsignal(signal.SIGTERM))

    before = signal.getsignal(signal.SIGTERM)
    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert seen == [before]


def test_no_refinement_after_a_stop_request(monkeypatch):
    """A converged result that does not verify is not solved again once a stop is requested, nor kept:
    no verified result exists, so none is (no payload, no trajectory, nothing to write)."""
    calls = []

    def run(problem, seed, between=False):
        calls.append(problem.m)
        return Result(5.0, 0.0, None, {}, True, "not_verified", "converged", [], 0.0, {}, verified=False,
                      failed_checks=["torque"], verification={}, trajectory={"time": [0.0, 1.0]}), seed

    monkeypatch.setattr(interrupt, "requested", lambda: True)
    result = refine(SimpleNamespace(m=10, task=SimpleNamespace(transcription="trapezoidal")), None, run, 80)
    assert calls == [10] and result.status == "interrupted" and result.exit_code == EXIT_INTERRUPTED
    assert result.nothing_kept and result.payload_kg == 0.0 and not result.trajectory
    assert result.message == ("interrupted before solving again after m = 10: no verified result exists (m = 10: "
                              "5.0000 kg, did not verify), so none is kept and nothing is written")


def verified_result(payload):
    from dlcc.verify import record_verification

    r = Result(payload, 0.0, None, {}, True, "converged", "done", [], 0.0, {}, trajectory={"time": [0.0]})
    record_verification(r, {"torque_violation": {"percent_of_K1": 0.0, "joint": "pivot", "time_s": 0.0},
                            "joint_limit_violation": {"max": 0.0, "joint": "pivot", "time_s": 0.0},
                            "interval_position_drift": 0.0, "interval_velocity_drift": 0.0})
    return r


@pytest.mark.parametrize("reached", [4.9, 5.2])
def test_a_refinement_stopped_while_solving_keeps_no_unverified_result(reached):
    """The pendulum converges at m = 10 to 5 kg but does not verify; the run on m = 20 is stopped at 4.9
    or 5.2 kg, not verified. Neither is kept (4.9 used to return the m = 10 result as not_verified, exit
    1; 5.2 the stopped iterate, unverified): no payload, exit 130, the runs named."""
    from test_refine import pendulum, swing_on

    def run(p, seed, between=False):
        if p.m == 20:
            return Result(reached, 0.0, None, {}, False, "interrupted", "interrupted", [], 0.0, {},
                          trajectory={"time": [0.0]}), seed
        return Result(5.0, 0.0, None, {}, True, "not_verified", "converged", [], 0.0, {}, verified=False,
                      failed_checks=["torque: over"], verification={}, trajectory={"time": [0.0]}), swing_on(p)

    problem = pendulum(10)
    lines = []
    result = refine(problem, swing_on(problem), run, 400, lines.append)
    assert [h["knots"] for h in result.refinement] == [10, 20]
    assert result.status == "interrupted" and result.exit_code == EXIT_INTERRUPTED and result.nothing_kept
    assert result.payload_kg == 0.0 and not result.trajectory and result.verified is None
    assert result.message == (f"interrupted while solving on m = 20: no verified result exists (m = 10: 5.0000 kg, did "
                              f"not verify; m = 20: stopped at {reached:.4f} kg, not verified), so none is kept and "
                              "nothing is written")
    assert lines[-1] == result.message


def test_a_sequenced_solve_stopped_on_its_own_knots_keeps_the_verified_first_run():
    """Grid sequencing: the run on 10 knots verifies at 2.0 kg; the run on the task's 40 is stopped at 2.05
    kg, not verified. The verified 2.0 kg is kept, status interrupted, exit 130 (the stopped iterate was
    returned before)."""
    from test_refine import pendulum, swing_on

    def run(p, seed, between=False):
        if p.m == 40:
            return Result(2.05, 0.0, None, {}, False, "interrupted", "interrupted", [], 0.0, {}), seed
        return verified_result(2.0), swing_on(p)

    problem = pendulum(40)
    result = refine(problem, swing_on(problem), run, 400, start=10)
    assert result.payload_kg == 2.0 and result.verified is True and result.trajectory
    assert result.status == "interrupted" and result.exit_code == EXIT_INTERRUPTED and not result.nothing_kept
    assert result.message.endswith("Interrupted while solving on m = 40: the verified result on m = 10, 2.0000 kg, "
                                   "is kept (m = 10: 2.0000 kg, verified; m = 40: stopped at 2.0500 kg, not verified)")
    assert [h["knots"] for h in result.refinement] == [10, 40]


def test_sigint_during_a_refinement_writes_nothing_unverified(tmp_path):
    """SIGINT once ur5_07 at 20 knots, which converges without verifying, is refined to 40: exit 130, the
    run says no verified result exists, and nothing is written."""
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
           "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "dlcc.cli", "solve", "models/ur5_track.urdf.xacro",
                             "tasks/study/ur5_07.yaml", "--knots", "20", "--out", str(out), "--no-plots",
                             "--no-html"], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = []
    try:
        assert read_until(proc, lines, lambda ls: "refining to m = 40" in ls[-1]), "".join(lines)
        proc.send_signal(signal.SIGINT)
        code, err = finish(proc, lines, timeout=60)
    finally:
        proc.kill()
    assert code == EXIT_INTERRUPTED and "Traceback" not in err, err
    said = [line for line in lines if "no verified result exists (m = 20: " in line]
    assert said and "so none is kept and nothing is written" in said[0], "".join(lines)
    assert lines[-1] == "dlcc: interrupted: no verified result; nothing written\n"
    assert not out.exists()


def fake_mintime_solves(monkeypatch, carries_from: float, stop_after: int, stopped: bool = False):
    """dlcc.solve.solve replaced by a verified answer of 3 kg from T = ``carries_from`` on and 1 kg below,
    and a stop requested once ``stop_after`` solves have finished (``stopped``: during the last of them,
    which keeps its verified answer with status interrupted); returns the times solved."""
    times = []

    def solve(model, task, log=None, knots=None, seed=None):
        times.append(task.time)
        r = verified_result(3.0 if task.time >= carries_from else 1.0)
        r.static_capacity_kg, r.problem = {"start": 18.0, "goal": 18.0}, {"time_s": task.time}
        if stopped and len(times) == stop_after:
            r.status = "interrupted"
        return r

    monkeypatch.setattr(importlib.import_module("dlcc.solve"), "solve", solve)  # the module, not dlcc's function
    monkeypatch.setattr(interrupt, "requested", lambda: len(times) >= stop_after)
    return times


def test_a_stopped_mintime_keeps_the_shortest_verified_time(tmp_path, monkeypatch, capsys):
    """From the task's T = 2.2 s with the load carried from 1.8 s on: 2.2 carries, 1.76 does not, then the
    bisection's 1.9677 and 1.8610 carry; stopped there, the folder holds 1.8610 s's result and mintime.json
    with the bracket (1.76, 1.8610) not closed, exit 130, no figures."""
    from dlcc.cli import main

    times = fake_mintime_solves(monkeypatch, carries_from=1.8, stop_after=4)
    out = tmp_path / "mt"
    code = main(["mintime", str(ROOT / "models" / "puma_track.urdf.xacro"), str(TASKS / "puma_dynamics.yaml"),
                 "--payload", "2", "--out", str(out)])
    hi = math.sqrt(1.76 * math.sqrt(1.76 * 2.2))
    assert code == EXIT_INTERRUPTED and times == pytest.approx([2.2, 1.76, math.sqrt(1.76 * 2.2), hi])
    answer = json.loads((out / "mintime.json").read_text())
    assert answer["interrupted"] and answer["time_s"] == pytest.approx(hi)
    assert answer["bracket_s"] == pytest.approx([1.76, hi])
    assert json.loads((out / RESULT_FILE).read_text())["problem"]["time_s"] == pytest.approx(hi)
    assert sorted(p.name for p in out.iterdir()) == ["mintime.json", RESULT_FILE, TRAJECTORY_FILE]  # no figures
    text = capsys.readouterr().out
    assert (f"interrupted after 4 solves: kept the shortest motion time found so far that carries 2 kg, {hi:.4f} s "
            f"(verified, 3.0000 kg); the shortest lies between 1.7600 and {hi:.4f} s") in text
    assert f"dlcc: interrupted: wrote {out}/ (the shortest time found so far, {hi:.4f} s, verified)" in text


def test_a_stopped_mintime_counts_a_verified_motion_its_stopped_solve_kept(tmp_path, monkeypatch, capsys):
    """The stop comes during the solve at T = 1.76 s, whose refinement keeps a verified motion of 3 kg (status
    interrupted): 1.76 s carries the load, and it is the time kept, not 2.2 s."""
    from dlcc.cli import main

    times = fake_mintime_solves(monkeypatch, carries_from=0.0, stop_after=2, stopped=True)
    out = tmp_path / "mt"
    code = main(["mintime", str(ROOT / "models" / "puma_track.urdf.xacro"), str(TASKS / "puma_dynamics.yaml"),
                 "--payload", "2", "--out", str(out), "--quiet"])
    assert code == EXIT_INTERRUPTED and times == pytest.approx([2.2, 1.76])
    answer = json.loads((out / "mintime.json").read_text())
    assert answer["time_s"] == pytest.approx(1.76) and answer["solves"][1]["carries"] is True
    assert json.loads((out / RESULT_FILE).read_text())["problem"]["time_s"] == pytest.approx(1.76)


def test_a_stopped_mintime_without_a_carrying_time_writes_nothing(tmp_path, monkeypatch, capsys):
    """Neither 2.2 nor 2.75 s carries the load when the stop comes: exit 130, nothing written, and said."""
    from dlcc.cli import main

    times = fake_mintime_solves(monkeypatch, carries_from=5.0, stop_after=2)
    out = tmp_path / "mt"
    code = main(["mintime", str(ROOT / "models" / "puma_track.urdf.xacro"), str(TASKS / "puma_dynamics.yaml"),
                 "--payload", "2", "--out", str(out), "--quiet"])
    assert code == EXIT_INTERRUPTED and times == pytest.approx([2.2, 2.75]) and not out.exists()
    text = capsys.readouterr().out
    assert ("interrupted after 2 solves: no motion time solved carries 2 kg (T = 2.2, 2.75 s do not), so none is "
            "kept and nothing is written") in text
    assert "dlcc: interrupted: no motion time found that carries the load; nothing written" in text


def test_method_stops_on_a_request_with_its_best_feasible_iterate(monkeypatch):
    """A request after 16 iterations (of 19): status "interrupted", the best feasible payload, not verified."""
    from dlcc import solve
    from conftest import PUMA

    count = iter(range(10**6))
    monkeypatch.setattr(interrupt, "requested", lambda: next(count) >= 16)
    r = solve(str(PUMA), TASKS / "puma_dynamics.yaml", log=None)
    assert r.status == "interrupted" and len(r.iterations) == 16 and r.exit_code == EXIT_INTERRUPTED
    assert r.payload_kg > 5.0 and r.trajectory and r.verification is None and not r.converged
    feasible = [it["payload_kg"] for it in r.iterations
                if it["accepted"] and it["max_defect"] <= DEFECT and it["end_error"] <= EPS1]
    assert r.payload_kg == pytest.approx(max(feasible), rel=1e-12)
    assert "not verified" in r.message
