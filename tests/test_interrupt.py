"""Interrupting a solve: the first SIGINT or SIGTERM ends the iteration with a complete result whose
status is "interrupted", a second stops at once; a folder never holds a partial result."""

import json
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
    assert data["verified"] is None and "not verified" in data["message"] or data["payload_kg"] == 0.0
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
    assert not data["converged"] and data["verified"] is None and len(data["refinement"]) == 1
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
    """A converged result that does not verify is not solved again once a stop is requested."""
    calls = []

    def run(problem, seed, between=False):
        calls.append(problem.m)
        return Result(5.0, 0.0, None, {}, True, "not_verified", "converged", [], 0.0, {}, verified=False,
                      failed_checks=["torque"], verification={}), seed

    monkeypatch.setattr(interrupt, "requested", lambda: True)
    result = refine(SimpleNamespace(m=10, task=SimpleNamespace(transcription="trapezoidal")), None, run, 80)
    assert calls == [10] and result.status == "interrupted" and result.exit_code == EXIT_INTERRUPTED
    assert "Interrupted before refining" in result.message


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
