"""Sweeps and the minimum time: the grid and the table, a capacity curve over T on the PUMA, the
minimum time against it, a Dask cluster against local processes, and a sweep killed halfway."""

import csv
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dlcc.errors import InputError
from dlcc.sweep import runner
from dlcc.sweep.mintime import min_time
from dlcc.sweep.spec import Vary, apply, grid, load_sweep, parse_vary
from dlcc.sweep.table import SweepTable

ROOT = Path(__file__).resolve().parents[1]
MODEL = str(ROOT / "models" / "puma_track.urdf.xacro")
TASK = str(ROOT / "tasks" / "puma_dynamics.yaml")
KNOTS = 20
TIMES = "1.6:3.1:16"   # too short for the track at the start, the static capacity at the end


# -- the grid, the fields, the table -------------------------------------------------------------

def test_vary_ranges_and_lists():
    assert parse_vary("time=1:2:3") == Vary("time", (1.0, 1.5, 2.0))
    assert parse_vary("goal.position.x=1.0,1.2") == Vary("goal.position.x", (1.0, 1.2))
    for bad in ("time", "time=1:2", "time=1:2:0", "time=a:2:3", "time=1:2:2.5", "time=nan,1"):
        with pytest.raises(InputError):
            parse_vary(bad)


def test_grid_varies_the_first_name_slowest():
    points = grid([Vary("a", (1.0, 2.0)), Vary("b", (10.0, 20.0, 30.0))])
    assert points[:4] == [{"a": 1.0, "b": 10.0}, {"a": 1.0, "b": 20.0}, {"a": 1.0, "b": 30.0}, {"a": 2.0, "b": 10.0}]
    with pytest.raises(InputError, match="twice"):
        grid([Vary("a", (1.0,)), Vary("a", (2.0,))])
    with pytest.raises(InputError, match="time: the values repeat 2"):  # time=2:2:3 solves one point thrice
        grid([parse_vary("time=2:2:3")])
    with pytest.raises(InputError, match="the values repeat 1.5"):
        grid([parse_vary("goal.position.x=1.5,1.0,1.5")])
    assert grid([parse_vary("time=3:2:3")]) == [{"time": 3.0}, {"time": 2.5}, {"time": 2.0}]  # downward is a sweep


def test_dotted_names_reach_mappings_and_lists():
    raw = {"time": 2.2, "knots": 50, "goal": {"position": [1.3, 0.2, 0.3]}, "actuators": {"track": {"K1": 40.0}}}
    out = apply(apply(apply(raw, "goal.position.y", -0.5), "actuators.track.K1", 30.0), "knots", 20)
    assert out["goal"]["position"] == [1.3, -0.5, 0.3] and out["actuators"]["track"]["K1"] == 30.0
    assert out["knots"] == 20 and isinstance(out["knots"], int)
    assert raw["goal"]["position"][1] == 0.2  # the task mapping itself is left alone
    with pytest.raises(InputError, match="keys there: K1"):
        apply(raw, "actuators.track.K3", 1.0)
    with pytest.raises(InputError, match="not a number"):
        apply(raw, "goal", 1.0)


def test_sweep_file(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("vary:\n  time: {start: 2.0, stop: 3.0, count: 3}\n  goal.position.x: [1.0, 1.1]\n")
    assert load_sweep(path) == [Vary("time", (2.0, 2.5, 3.0)), Vary("goal.position.x", (1.0, 1.1))]
    path.write_text("vary: {time: {start: 2.0}}\n")
    with pytest.raises(InputError, match="start, stop, count"):
        load_sweep(path)


def test_a_torn_last_row_is_dropped_and_solved_again(tmp_path):
    table = SweepTable(tmp_path / "sweep.csv", ["time"])
    table.append({"point": 0, "time": 2.0, "status": "converged", "payload_kg": 1.5})
    table.append({"point": 1, "time": 2.5, "status": "infeasible", "message": "a\nb"})
    with open(table.path, "a") as f:
        f.write("2,3.0,conv")  # killed while writing
    done = table.done()
    assert sorted(done) == [0, 1] and done[1]["message"] == "a b"
    assert table.path.read_text().endswith("\n")
    table.append({"point": 2, "time": 3.0, "status": "converged"})
    assert sorted(table.done()) == [0, 1, 2]


def test_a_bad_point_fails_before_any_solve(tmp_path):
    with pytest.raises(InputError, match="knots"):
        runner.plan(MODEL, TASK, [parse_vary("knots=0,20")], tmp_path / "s")
    assert not (tmp_path / "s").exists()


def test_the_folder_of_another_sweep_is_refused(tmp_path):
    sweep = runner.plan(MODEL, TASK, [parse_vary("time=2.6,3.0")], tmp_path / "s", knots=KNOTS)
    runner._write_spec(sweep)
    with pytest.raises(InputError, match="another sweep"):
        runner.plan(MODEL, TASK, [parse_vary("time=2.6,3.1")], tmp_path / "s", knots=KNOTS)


# -- the capacity curve, the minimum time, a Dask cluster ------------------------------------------

def _rows(out: Path) -> list[dict]:
    with open(out / runner.TABLE_FILE) as f:
        return sorted(csv.DictReader(f), key=lambda r: int(r["point"]))


@pytest.fixture(scope="module")
def capacity_curve(tmp_path_factory):
    """16 motion times on the dynamics-limited PUMA task, on two local processes."""
    out = tmp_path_factory.mktemp("curve")
    sweep = runner.plan(MODEL, TASK, [parse_vary(f"time={TIMES}")], out, knots=KNOTS)
    outcome = runner.run(sweep, workers=2, warm=False)
    assert outcome.solved == 16 and not outcome.interrupted
    return out, _rows(out)


def test_the_payload_grows_with_time_up_to_the_static_capacity(capacity_curve):
    out, rows = capacity_curve
    assert len(rows) == 16 and len({r["point"] for r in rows}) == 16
    T = [float(r["time"]) for r in rows]
    payload = [float(r["payload_kg"]) for r in rows]
    capacity = float(rows[0]["static_capacity_kg"])
    assert T == sorted(T)
    for a, b in zip(payload, payload[1:]):
        assert b >= a - 1e-3 * capacity, (payload, T)
    assert max(payload) <= capacity + 1e-6
    assert payload[-1] == pytest.approx(capacity, rel=1e-6)       # slow enough: the statics decide
    short = [r for r in rows if float(r["time"]) < 1.7]
    assert short and all(r["status"] == "infeasible" and r["exit_code"] == "1" for r in short)
    assert all("track" in r["message"] for r in short)            # the diagnosis names the joint
    solved = [r for r in rows if r["status"] == "converged"]
    assert len(solved) >= 12 and all(r["verified"] == "True" for r in solved)
    result = json.loads((out / "points" / f"{int(solved[0]['point']):04d}" / "result.json").read_text())
    assert result["payload_kg"] == pytest.approx(float(solved[0]["payload_kg"]), rel=1e-12)


def test_mintime_gives_the_sweeps_time_back(capacity_curve):
    _, rows = capacity_curve
    row = next(r for r in rows if float(r["time"]) == pytest.approx(2.2))
    kg = float(row["payload_kg"]) * (1 - 1e-6)
    answer = min_time(MODEL, TASK, kg, tolerance=0.005, knots=KNOTS, log=None)
    assert answer.exit_code == 0
    assert abs(answer.time_s - 2.2) / 2.2 < 0.01
    assert answer.result.payload_kg >= kg and answer.result.verified
    lo, hi = answer.bracket
    assert lo < hi == answer.time_s and (hi - lo) / hi <= 0.005


def test_mintime_beyond_the_static_capacity_is_an_answer():
    answer = min_time(MODEL, TASK, 25.0, knots=KNOTS, log=None)
    assert answer.exit_code == 1 and answer.time_s is None and "static capacity" in answer.message


def test_a_dask_cluster_gives_the_local_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    vary = [parse_vary("time=2.0,2.4,2.8,3.2")]
    local = runner.plan(MODEL, TASK, vary, tmp_path / "local", knots=KNOTS)
    runner.run(local, workers=2, warm=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        remote = runner.plan(MODEL, TASK, vary, tmp_path / "dask", knots=KNOTS)
        outcome = runner.run(remote, scheduler=cluster.scheduler_address, warm=False)
    assert outcome.solved == 4
    keys = ("point", "time", "status", "exit_code", "payload_kg", "iterations", "verified")
    a, b = _rows(tmp_path / "local"), _rows(tmp_path / "dask")
    assert [[r[k] for k in keys] for r in a] == [[r[k] for k in keys] for r in b]


# -- a sweep killed halfway ------------------------------------------------------------------------

def _sweep_command(out: Path) -> list[str]:
    return [sys.executable, "-m", "dlcc.cli", "sweep", MODEL, TASK, "--vary", "time=2.3:3.2:8",
            "--knots", str(KNOTS), "--workers", "2", "--no-plots", "--out", str(out)]


def test_a_killed_sweep_resumes_with_the_missing_points_only(tmp_path):
    out = tmp_path / "s"
    proc = subprocess.Popen(_sweep_command(out), cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    table = out / runner.TABLE_FILE
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if table.exists() and table.read_text().count("\n") >= 4:  # the header and three points
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Run the same command again" in err
    first = _rows(out)
    assert 3 <= len(first) < 8 and len({r["point"] for r in first}) == len(first)
    rerun = subprocess.run(_sweep_command(out), cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{8 - len(first)} points solved (" in rerun.stdout and f"{len(first)} already in the table" in rerun.stdout
    rows = _rows(out)
    assert [int(r["point"]) for r in rows] == list(range(8))
    assert [r for r in rows if int(r["point"]) < len(first)] != []
    for r in first:  # the rows written before the kill are kept as they were
        assert next(x for x in rows if x["point"] == r["point"]) == r
    assert all(not p.name.startswith(".") for p in out.rglob("*"))


@pytest.mark.parametrize("argv, says", [
    (["sweep", MODEL, TASK, "--vary", "goal.positon.x=1:2:3"], 'no "goal.positon"'),
    (["sweep", MODEL, TASK, "--vary", "time=1:2"], "START:STOP:COUNT"),
    (["sweep", MODEL, TASK], "at least one --vary"),
    (["mintime", MODEL, TASK, "--payload", "-3"], "positive number of kg"),
])
def test_bad_sweep_input_is_exit_2_and_writes_nothing(tmp_path, argv, says):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, "-m", "dlcc.cli", *argv, "--out", str(out)], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and says in run.stderr and "Traceback" not in run.stderr
    assert run.stderr.count("\n") == 1
    assert not out.exists()


def test_mintime_on_ends_that_cannot_hold_the_bare_robot_says_which_joint():
    """The paper's literal ends (the shoulder needs 40.58 N*m at rest with no payload, against its K1 of 30):
    no motion time carries any load, and the answer names the joint and its shortfall as a solve does."""
    from conftest import PUMA, TASKS

    answer = min_time(str(PUMA), str(TASKS / "puma_paper.yaml"), 1.0, log=None)
    assert answer.exit_code == 1 and answer.time_s is None
    assert "shoulder joint needs 40.58 N*m to hold the robot at rest with no payload" in answer.message
    assert "-1.0000" not in answer.message


def test_a_sweep_refuses_a_missing_model_and_bad_workers_before_writing(tmp_path):
    """Bad input found before any point: a missing model file, --workers 0 or a scheduler that is no address
    exit 2 and leave no folder; an error row is solved again when the sweep is run again."""
    from dlcc.cli import main

    for argv in (["sweep", "/nonexistent.urdf", str(TASK), "--vary", "time=2,3"],
                 ["sweep", str(MODEL), str(TASK), "--vary", "time=2.2", "--workers", "0"],
                 ["sweep", str(MODEL), str(TASK), "--vary", "time=2.2", "--scheduler", "foo"]):
        out = tmp_path / f"out{len(list(tmp_path.iterdir()))}"
        assert main([*argv, "--out", str(out), "--no-plots"]) == 2
        assert not out.exists()


def test_a_sweep_solves_its_error_rows_again_and_refuses_a_changed_task(tmp_path):
    """A point recorded as an error is solved again on the next run (its last row is its answer); a task file
    edited since the sweep was solved makes the folder another sweep's, exit 2."""
    from dlcc.cli import main

    task = tmp_path / "task.yaml"
    task.write_text(Path(TASK).read_text())
    out = tmp_path / "sweep"
    argv = ["sweep", str(MODEL), str(task), "--vary", "time=2.6", "--knots", str(KNOTS), "--workers", "1",
            "--out", str(out), "--no-plots"]
    assert main(argv) == 0
    rows = _table(out / runner.TABLE_FILE)
    assert [r["status"] for r in rows] == ["converged"]
    error = {**rows[0], "status": "error", "exit_code": "2", "payload_kg": ""}
    with open(out / runner.TABLE_FILE, "w", newline="") as f:  # as if the point had failed
        writer = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        writer.writerow(error)
    assert main(argv) == 0
    rows = _table(out / runner.TABLE_FILE)
    assert [r["status"] for r in rows] == ["error", "converged"]  # solved again, its new row last
    task.write_text(task.read_text().replace("time:", "# edited\ntime:", 1))
    assert main(argv) == 2


def _table(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_the_table_is_put_in_the_points_order_keeping_each_points_rows_in_theirs(tmp_path):
    """Rows appended as points finish (3, 0, 2, an error of 1 then its answer) are sorted by point once the
    sweep ends, a point's rows in the order they were written, and its last row is its answer."""
    from dlcc.sweep.table import SweepTable

    table = SweepTable(tmp_path / "sweep.csv", ["time"])
    for k, status in ((3, "converged"), (1, "error"), (0, "converged"), (2, "infeasible"), (1, "converged")):
        table.append({"point": k, "time": 2.0 + k, "status": status, "message": f"point {k}, with a comma"})
    table.sort()
    rows = _table(tmp_path / "sweep.csv")
    assert [(r["point"], r["status"]) for r in rows] == [("0", "converged"), ("1", "error"), ("1", "converged"),
                                                         ("2", "infeasible"), ("3", "converged")]
    assert {k: r["status"] for k, r in table.done().items()} == {0: "converged", 1: "converged", 2: "infeasible",
                                                                 3: "converged"}
