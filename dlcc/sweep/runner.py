"""A sweep's points solved on local processes or a Dask cluster, recorded as they finish.

The driver keeps one point per worker in flight, in grid order. Each point starts from the task's
own guess, or, warm, from the solution of its nearest finished neighbour on the grid (one step
along one or more axes) when there is one (:mod:`dlcc.warmstart`). On the PUMA's capacity curve a
warm start cuts the median point's iterations by a factor 3 but the sweep's time by a tenth (a few
points take longer), and it makes the table depend on the order the points finish in, so it is
not the default. Every finished point is saved under
``points/NNNN/`` (``result.json``, ``trajectory.csv``: ``dlcc show`` and ``dlcc plot`` read it), then
appended to ``sweep.csv``; a point that fails or is infeasible is recorded with its status, exit
code and message, and the sweep goes on. Run again, the sweep skips the points in the table.
"""

from __future__ import annotations

import itertools
import json
import os
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import DlccError, InputError
from .spec import Vary, grid, with_fields
from .table import SweepTable

TABLE_FILE, SPEC_FILE, POINTS_DIR = "sweep.csv", "sweep.json", "points"
AGAIN = ("error", "failed")  # a point recorded so is solved again when the sweep is run again


@dataclass
class Sweep:
    """A sweep resolved before any solve: the task mapping, the grid and where it is written."""

    model: str
    task: str
    raw: dict
    varies: list[Vary]
    out: Path
    knots: int | None = None
    points: list[dict] = field(default_factory=list)
    fingerprint: dict = field(default_factory=dict)  # the model's and the task's SHA-256, as solved

    @property
    def names(self) -> list[str]:
        return [v.name for v in self.varies]

    def coordinates(self) -> list[tuple[int, ...]]:
        """Each point's indices along the varied axes."""
        return list(itertools.product(*(range(len(v.values)) for v in self.varies)))

    def point_dir(self, k: int) -> Path:
        """The result folder of point ``k``."""
        return self.out / POINTS_DIR / f"{k:04d}"

    def spec(self) -> dict:
        return {"model": str(self.model), "task": str(self.task), "knots": self.knots,
                "vary": {v.name: list(v.values) for v in self.varies}}


def plan(model, task, varies: list[Vary], out, knots: int | None = None) -> Sweep:
    """Check every point's task before solving any (a bad field fails at once, exit 2), and that
    ``out`` holds no other sweep."""
    from ..robot import load_robot, model_file
    from ..task import load_task_mapping, parse_task

    if not varies:
        raise InputError("a sweep needs at least one --vary NAME=START:STOP:COUNT or a --sweep file.")
    raw = load_task_mapping(task)
    sweep = Sweep(str(model), str(task), raw, list(varies), Path(out), knots, grid(varies))
    tasks = []
    for k, point in enumerate(sweep.points):
        try:
            tasks.append(parse_task(with_fields(raw, point), f"{task} at point {k} ({_label(point)})"))
        except InputError as exc:
            raise InputError(f"{exc} (the sweep sets {_label(point)})") from None
    load_robot(model, tasks[0])  # the model itself, and the task's joints and frames on it
    sweep.fingerprint = {"model_sha256": _digest(model_file(model)), "task_sha256": _digest(Path(task))}
    spec_path = sweep.out / SPEC_FILE
    if spec_path.exists():
        try:
            known = json.loads(spec_path.read_text())
        except (OSError, ValueError):
            known = None
        if not isinstance(known, dict) or known.get("spec") != sweep.spec():
            raise InputError(f'"{sweep.out}" holds another sweep (its {SPEC_FILE} differs); choose another --out '
                             "folder, or repeat that sweep's model, task, --vary and --knots to resume it.")
        changed = [f"the {what} file" for what in ("model", "task")
                   if known.get(f"{what}_sha256", sweep.fingerprint[f"{what}_sha256"])
                   != sweep.fingerprint[f"{what}_sha256"]]
        if changed:
            raise InputError(f'"{sweep.out}" holds this sweep solved with other contents of {" and ".join(changed)}: '
                             "its points would not answer the files as they are now. Choose another --out folder, "
                             "or restore the files to resume it.")
    return sweep


def _digest(path: Path) -> str:
    """The SHA-256 of a file's bytes (a sweep's record of what it solved)."""
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _label(point: dict) -> str:
    return ", ".join(f"{k} = {v:g}" for k, v in point.items())


# -- one point, on a worker ------------------------------------------------------------------------

def solve_point(model: str, raw: dict, source: str, point: dict, knots, seed):
    """Solve one point of a sweep; returns its table row and its result (None when it could not be
    solved). Bad input at this point and solver failures are rows, not exceptions."""
    from ..solve import solve
    from ..task import parse_task

    mapping = with_fields(raw, point)
    start = time.perf_counter()
    row = {**point, "warm_start": seed is not None}
    try:
        result = solve(model, parse_task(mapping, source), log=None, knots=knots, seed=seed)
    except DlccError as exc:
        return {**row, "status": "error", "exit_code": 2, "message": str(exc),
                "wall_time_s": time.perf_counter() - start}, None
    except Exception as exc:  # a point's failure is recorded; the sweep goes on
        return {**row, "status": "failed", "exit_code": 3, "message": f"{type(exc).__name__}: {exc}",
                "wall_time_s": time.perf_counter() - start}, None
    capacity = min(result.static_capacity_kg.values()) if result.static_capacity_kg else None
    return {**row, "status": result.status, "exit_code": result.exit_code, "payload_kg": result.payload_kg,
            "static_capacity_kg": capacity, "iterations": len(result.iterations),
            "wall_time_s": result.wall_time_s, "verified": result.verified,
            "message": result.message}, result


def _quiet_worker() -> None:
    """Workers leave Ctrl-C to the driver, which stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


# -- where points run --------------------------------------------------------------------------------

class _Serial:
    """Points solved one after the other in this process."""

    workers = 1

    def submit(self, fn, *args) -> Future:
        f = Future()
        f.set_result(fn(*args))
        return f

    def wait(self, futures):
        return [f for f in futures if f.done()]

    def stop(self) -> None:
        pass


class _Processes:
    """Points solved on local worker processes (each loads the model once and keeps it)."""

    def __init__(self, workers: int):
        import multiprocessing

        self.workers = workers
        self.pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"),
                                        initializer=_quiet_worker)

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def wait(self, futures):
        return wait(futures, return_when=FIRST_COMPLETED).done

    def stop(self) -> None:
        processes = list(getattr(self.pool, "_processes", {}).values())
        self.pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:  # a point in progress is dropped: the table never holds it
            p.terminate()


class _Dask:
    """Points solved on a Dask distributed cluster (its workers keep the model between points)."""

    def __init__(self, address: str):
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--scheduler needs Dask's distributed package; install the dask extra "
                             "(pip install 'dlcc[dask]').") from None
        try:
            self.client = Client(address, timeout="20s")
        except (OSError, TimeoutError, ValueError) as exc:  # ValueError: not an address
            raise InputError(f'cannot reach the Dask scheduler at "{address}" ({exc}); pass the address '
                             "a running scheduler prints, e.g. tcp://127.0.0.1:8786.") from None
        self.workers = max(1, sum(w.get("nthreads", 1) for w in
                                  self.client.scheduler_info().get("workers", {}).values()))

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def wait(self, futures):
        from distributed import wait as dask_wait

        return dask_wait(list(futures), return_when="FIRST_COMPLETED").done

    def stop(self) -> None:
        self.client.close()


def _pool(workers: int | None, scheduler: str | None):
    if scheduler:
        return _Dask(scheduler)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise InputError(f"--workers must be at least 1, found {workers}.")
    return _Serial() if workers == 1 else _Processes(workers)


# -- the driver ---------------------------------------------------------------------------------------

@dataclass
class SweepRun:
    """What a run of a sweep did: points solved now, already in the table, failed; wall time."""

    total: int
    solved: int
    skipped: int
    failed: int
    wall_time_s: float
    interrupted: bool = False


def run(sweep: Sweep, workers: int | None = None, scheduler: str | None = None, warm: bool = False,
        progress=None) -> SweepRun:
    """Solve the sweep's points that are not in its table yet.

    Args:
        workers: Local processes (default: one per core; 1 solves in this process).
        scheduler: Address of a Dask scheduler; the points run on its cluster instead.
        warm: Start each point from its nearest finished neighbour's solution.
        progress: A :class:`Progress` (default: a bar on a terminal, else one line per point).
    """
    from ..result import load_result

    pool = _pool(workers, scheduler)  # before anything is written: bad --workers or --scheduler leave nothing
    try:
        sweep.out.mkdir(parents=True, exist_ok=True)
        (sweep.out / POINTS_DIR).mkdir(exist_ok=True)
        _write_spec(sweep)
        table = SweepTable(sweep.out / TABLE_FILE, sweep.names)
        done = {k: row for k, row in table.done().items() if row.get("status") not in AGAIN}
    except BaseException:
        pool.stop()
        raise
    coords = sweep.coordinates()
    pending = [k for k in range(len(sweep.points)) if k not in done]
    skipped = len(done)
    progress = progress or Progress(len(sweep.points), len(done), sum(_failed(r) for r in done.values()))
    finished: dict[int, object] = {}  # point -> Result with a trajectory, for warm starts

    def seed_for(k):
        """The nearest finished neighbour's result with a payload (one grid step at most), or None."""
        if not warm:
            return None

        def distance(j):
            steps = [abs(a - b) for a, b in zip(coords[j], coords[k])]
            return max(steps), sum(steps), abs(j - k)

        for j in sorted((j for j in done if distance(j)[0] <= 1), key=distance):
            if j not in finished and float(done[j].get("payload_kg") or 0.0) > 0:  # a row from an earlier run
                try:
                    finished[j] = load_result(sweep.point_dir(j))
                except (DlccError, OSError, ValueError):
                    finished[j] = None
            result = finished.get(j)
            if result is not None and result.trajectory and result.payload_kg > 0:
                return result
        return None

    start = time.perf_counter()
    solved = failed = 0
    interrupted = False
    flight: dict = {}
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

    def stop(signum, frame):
        raise KeyboardInterrupt

    for s in previous:
        signal.signal(s, stop)
    try:
        while pending or flight:
            while pending and len(flight) < pool.workers:
                k = pending.pop(0)
                flight[pool.submit(solve_point, sweep.model, sweep.raw, sweep.task, sweep.points[k], sweep.knots,
                                   seed_for(k))] = k
            for future in pool.wait(list(flight)):
                k = flight.pop(future)
                row, result = future.result()
                row["point"] = k
                if result is not None:
                    result.save(sweep.point_dir(k))
                    if result.trajectory and result.payload_kg > 0:
                        finished[k] = result
                table.append(row)
                done[k] = row
                solved += 1
                failed += _failed(row)
                progress.update(k, sweep.points[k], row)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        pool.stop()
        progress.close()
    if not interrupted:
        table.sort()
    return SweepRun(len(sweep.points), solved, skipped, failed, time.perf_counter() - start, interrupted)


def _failed(row: dict) -> bool:
    return str(row.get("status")) not in ("converged",)


def _write_spec(sweep: Sweep) -> None:
    from ..result import write_atomic

    path = sweep.out / SPEC_FILE
    sweep.out.mkdir(parents=True, exist_ok=True)
    if not path.exists():
        write_atomic(path, json.dumps({"spec": sweep.spec(), **sweep.fingerprint, "points": sweep.points},
                                      indent=2) + "\n")


class Progress:
    """Points done and failed, and the time left: a bar on a terminal, else one line per point."""

    def __init__(self, total: int, done: int = 0, failed: int = 0, stream=None):
        self.total, self.done, self.failed = total, done, failed
        self.stream = stream or sys.stderr
        self.start, self.first = time.perf_counter(), done
        self.bar = None
        if getattr(self.stream, "isatty", lambda: False)():
            import shutil

            from tqdm import tqdm

            width = shutil.get_terminal_size((100, 20)).columns or 100  # a terminal without a size: 100
            self.bar = tqdm(total=total, initial=done, unit="point", file=self.stream, ncols=min(width, 120))
            self.bar.set_postfix(failed=failed)

    def update(self, k: int, point: dict, row: dict) -> None:
        self.done += 1
        self.failed += _failed(row)
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed)
            return
        rate = (time.perf_counter() - self.start) / max(self.done - self.first, 1)
        left = rate * (self.total - self.done)
        payload = row.get("payload_kg")
        what = f"{row['status']}, {payload:.4f} kg" if isinstance(payload, float) else str(row["status"])
        print(f"point {k} ({_label(point)}): {what} in {row.get('wall_time_s', 0.0):.1f} s; "
              f"{self.done}/{self.total} done, {self.failed} infeasible or failed, about {left:.0f} s left",
              file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
