"""The result of a solve: figures, trajectories, and their files (result.json, CSV)."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import interrupt
from .errors import InputError

RESULT_FILE, TRAJECTORY_FILE, INITIAL_FILE = "result.json", "trajectory.csv", "initial_trajectory.csv"
MINTIME_FILE, PAGE_FILE = "mintime.json", "scene.html"
# A result's figures (dlcc.viz.plots): by name, and one per actuated joint by pattern
PAYLOAD_FIGURE, JOINTS_FIGURE, PATHS_FIGURE, ZMP_FIGURE = ("payload_iterations.png", "joints.png", "paths.png",
                                                           "zmp_margin.png")
TORQUE_FIGURE = "torque_{}.png"
FIGURE_FILES = (PAYLOAD_FIGURE, JOINTS_FIGURE, PATHS_FIGURE, ZMP_FIGURE, TORQUE_FIGURE.format("*"))
EXIT_INTERRUPTED = 130  # as a shell reports a command stopped by SIGINT


@dataclass
class Result:
    """What ``dlcc.solve`` returns and ``dlcc solve`` writes.

    Attributes:
        payload_kg: The largest payload found (0 when infeasible).
        status: "converged", "not_verified" (converged, but a verification check fails),
            "infeasible", "not_converged" or "interrupted" (a stop was requested: the best payload
            found that meets the dynamics, not verified; 0 and no trajectory if none).
        verified: Whether every check of :mod:`dlcc.verify` passes (None when not verified).
        failed_checks: The checks that fail, one sentence each.
        message: One paragraph: what was found, or the diagnosis.
        trajectory: Optimal trajectory table, column name -> values at the knots.
        initial_trajectory: The initial guess in the same columns.
        refinement: One entry per solve when a result that does not verify is solved again on
            more knots (:mod:`dlcc.refine`): knots, status, verified, failed checks, iterations,
            payload, wall time. ``problem['knots']`` is the knots of the last.
        nothing_kept: An interrupted refinement that had found no verified result: nothing to save.
    """

    payload_kg: float
    initial_payload_kg: float
    initial_violation: dict | None
    static_capacity_kg: dict
    converged: bool
    status: str
    message: str
    iterations: list
    wall_time_s: float
    problem: dict
    lp: dict = field(default_factory=dict)
    diagnosis: dict | None = None
    trajectory: dict = field(default_factory=dict)
    initial_trajectory: dict = field(default_factory=dict)
    verification: dict | None = None
    verified: bool | None = None
    failed_checks: list = field(default_factory=list)
    refinement: list = field(default_factory=list)
    nothing_kept: bool = False  # stopped with no result to keep (a refinement with none verified): not saved

    @property
    def exit_code(self) -> int:
        """0 only for a converged result that is not known to fail verification; 130 interrupted."""
        if self.status == "interrupted":
            return EXIT_INTERRUPTED
        return 0 if self.converged and self.verified is not False else 1

    def torque_changes(self) -> dict:
        """Per planned joint (a differential drive's wheels in place of its base slots), its torque's
        changes summed over the knots, in units of its K1 (a bang-bang switch costs about 2; a torque
        that chatters from knot to knot, many)."""
        if not self.trajectory:
            return {}
        actuators = self.problem["actuators"]
        wheels = [str(w) for w in self.problem.get("base", {}).get("wheels") or ()]
        joints = [n for n in self.problem["planned"] if n in actuators] + wheels
        return {joint: float(np.abs(np.diff(self.trajectory[f"tau_{joint}"])).sum() / actuators[joint]["K1"])
                for joint in joints}

    def summary(self) -> dict:
        """Everything but the trajectory tables (the content of result.json)."""
        keys = ("payload_kg", "initial_payload_kg", "initial_violation", "static_capacity_kg",
                "converged", "status", "message", "diagnosis", "iterations", "wall_time_s", "lp",
                "problem", "verification", "verified", "failed_checks", "refinement")
        out = {k: getattr(self, k) for k in keys}
        out["verified"] = bool(self.verified)  # true only for a result every check passed; false where none ran
        return out

    def save(self, out_dir) -> Path:
        """Write result.json and the trajectory CSVs into ``out_dir``: a folder holding result.json is
        complete. Each file goes to a temporary one first; then an old result.json is removed, the
        CSVs are renamed into place (a stale one removed) and result.json comes last."""
        out = Path(out_dir)
        if out.exists() and not out.is_dir():
            raise InputError(f'output path "{out}" exists and is not a folder; pass a folder for --out.')
        out.mkdir(parents=True, exist_ok=True)
        files = {TRAJECTORY_FILE: self.trajectory, INITIAL_FILE: self.initial_trajectory}
        texts = {name: table_csv(table) for name, table in files.items() if table}
        texts[RESULT_FILE] = json.dumps(_plain(self.summary()), indent=2) + "\n"
        temps = {}
        # A second Ctrl-C waits until every file is in place: raised between a temporary file's
        # creation and its name's record, it would leave that file behind.
        with interrupt.held():
            try:
                for name, text in texts.items():
                    temps[name] = _write_temporary(out / name, text)
                (out / RESULT_FILE).unlink(missing_ok=True)
                remove_derived(out)
                for name in files:
                    if name in temps:
                        os.replace(temps.pop(name), out / name)
                    else:
                        (out / name).unlink(missing_ok=True)
                os.replace(temps.pop(RESULT_FILE), out / RESULT_FILE)
            finally:
                for tmp in temps.values():
                    Path(tmp).unlink(missing_ok=True)
        return out


def remove_derived(out: Path) -> None:
    """Remove what an earlier result left in ``out`` beside its result.json: its figures, its page and a
    minimum-time search's summary, which would not describe the result written now."""
    for pattern in FIGURE_FILES + (PAGE_FILE, MINTIME_FILE):
        for path in out.glob(pattern):
            if path.is_file():
                path.unlink()


def remove_result(out: Path) -> None:
    """Remove a result from ``out``: its result.json first (a folder holding one is complete), its
    trajectory CSVs, and what was derived from it (:func:`remove_derived`)."""
    with interrupt.held():
        for name in (RESULT_FILE, TRAJECTORY_FILE, INITIAL_FILE):
            (out / name).unlink(missing_ok=True)
        remove_derived(out)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace`` (a second Ctrl-C
    waits until it is done)."""
    with interrupt.held():
        tmp = _write_temporary(path, text)
        try:
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def _write_temporary(path: Path, text: str) -> str:
    """``text`` in a new hidden file beside ``path``; its name (removed again on failure)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
        os.chmod(tmp, 0o644)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return tmp


def table_csv(table: dict) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    names = list(table)
    w.writerow(names)
    w.writerows(np.column_stack([np.asarray(table[n], float) for n in names]).tolist())
    return buf.getvalue()


def read_table(path) -> dict:
    """A trajectory CSV as column name -> array."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    return {name: data[:, k] for k, name in enumerate(rows[0])}


def _table(path: Path, rows: int | None) -> dict:
    """A result folder's CSV (empty where there is none), checked: numbers, a time column, and ``rows``
    rows of the motion where given (one per knot)."""
    if not path.is_file():
        return {}
    try:
        table = read_table(path)
    except (ValueError, IndexError) as exc:
        raise InputError(f'"{path}" is not a table dlcc wrote ({exc}); re-run "dlcc solve" to write it '
                         "again.") from None
    if table and "time" not in table:
        raise InputError(f'"{path}" has no time column; re-run "dlcc solve" to write it again.')
    if table and rows is not None and len(table["time"]) != rows:
        raise InputError(f'"{path}" has {len(table["time"])} rows of the motion where the result\'s problem has '
                         f"{rows - 1} knots ({rows} rows): it is truncated or from another solve; re-run "
                         '"dlcc solve" to write it again.')
    return table


def load_result(out_dir) -> Result:
    """Read a folder written by :meth:`Result.save` (or its result.json)."""
    out = Path(out_dir)
    if out.is_file() and out.name == RESULT_FILE:
        out = out.parent
    elif out.is_file():
        raise InputError(f'"{out}" is a file; pass the folder that "dlcc solve --out" wrote.')
    path = out / RESULT_FILE
    if not path.is_file():
        raise InputError(f'"{out}" holds no {RESULT_FILE}; pass a folder written by "dlcc solve --out".')
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise InputError(f'"{path}" is not valid JSON ({exc}); re-run "dlcc solve" to write it again.') from None
    problem = data.get("problem") if isinstance(data, dict) else None
    missing = [k for k in ("status", "payload_kg", "problem") if not isinstance(data, dict) or k not in data]
    missing += [f"problem.{k}" for k in ("model", "knots", "planned", "actuators")
                if isinstance(problem, dict) and k not in problem]
    if missing or not isinstance(problem, dict):
        raise InputError(f'"{path}" is not a result dlcc wrote: it has no {", ".join(missing) or "problem"}; '
                         're-run "dlcc solve" to write it again.')
    rows = problem["knots"] + 1 if isinstance(problem["knots"], int) else None
    traj = _table(out / TRAJECTORY_FILE, rows)
    init = _table(out / INITIAL_FILE, None)
    fields = {k: data.get(k) for k in Result.__dataclass_fields__ if k not in ("trajectory", "initial_trajectory")}
    fields["lp"] = fields["lp"] or {}
    fields["failed_checks"] = fields["failed_checks"] or []
    fields["refinement"] = fields["refinement"] or []
    return Result(**fields, trajectory=traj, initial_trajectory=init)


def _plain(x):
    """JSON-ready copy: numpy scalars and arrays to Python, NaN/inf to None."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.floating, float)):
        return float(x) if np.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x
