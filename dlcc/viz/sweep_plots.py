"""PNG figures of a sweep folder: the payload against one varied field, or its map over two.

The figures are drawn from ``sweep.json`` (the grid) and ``sweep.csv`` (the finished points) alone;
points not in the table yet are drawn as not solved. A point has a payload when it converged
(verified or not); the others are unreachable (bad input at the point, e.g. a goal out of reach),
infeasible or not converged. Matplotlib is imported only to draw, so :func:`sweep_data` works
without it.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..sweep.runner import SPEC_FILE, TABLE_FILE

CURVE_SIZE, MAP_SIZE = (7.5, 4.5), (8.0, 6.4)  # [in], at plots.DPI
PAYLOAD_STATUSES = ("converged", "not_verified")
UNREACHABLE, MISSING = "error", "missing"
NO_PAYLOAD = {  # kind of cell without a payload: statuses, legend label, face colour, hatch
    "unreachable": (("error",), "unreachable", "0.72", None),
    "failed": (("infeasible", "not_converged", "failed", "interrupted"), "infeasible or not converged",
               "0.90", "///"),
    "missing": ((MISSING,), "not solved", "white", ".."),
}


@dataclass
class SweepData:
    """A sweep's table on its grid: axis k of each array runs along ``axes[k]``."""

    task: str
    names: list[str]
    axes: list[np.ndarray]  # each varied field's values, ascending
    payload: np.ndarray  # [kg]; NaN where the point has no payload
    capacity: np.ndarray  # static capacity [kg]; NaN where not known
    status: np.ndarray  # the point's status, "missing" where not in the table


def sweep_data(out) -> SweepData:
    """The payload, static capacity and status of every point of the sweep in ``out``, on its grid.

    Raises:
        InputError: ``out`` holds no readable ``sweep.json``.
    """
    out = Path(out)
    try:
        saved = json.loads((out / SPEC_FILE).read_text(encoding="utf-8"))
        spec, points = saved["spec"], saved["points"]
        names = list(spec["vary"])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputError(f'"{out}" holds no readable {SPEC_FILE} ({exc}); pass a folder written by '
                         "dlcc sweep.") from None
    values = [np.array([p[n] for p in points], dtype=float) for n in names]
    axes = [np.unique(v) for v in values]
    where = np.array([np.searchsorted(a, v) for a, v in zip(axes, values)], dtype=int).reshape(len(names), -1)
    shape = tuple(len(a) for a in axes)
    payload, capacity = np.full(shape, np.nan), np.full(shape, np.nan)
    status = np.full(shape, MISSING, dtype=object)
    rows = _table_rows(out / TABLE_FILE, len(points))
    if rows:
        k = np.fromiter(rows, dtype=int)
        cells = tuple(where[:, k])
        st = np.array([rows[j]["status"] for j in k], dtype=object)
        kg = np.array([_number(rows[j].get("payload_kg")) for j in k])
        status[cells] = st
        payload[cells] = np.where(np.isin(st, PAYLOAD_STATUSES), kg, np.nan)
        capacity[cells] = [_number(rows[j].get("static_capacity_kg")) for j in k]
    return SweepData(str(spec.get("task", "")), names, axes, payload, capacity, status)


def _table_rows(path: Path, count: int) -> dict[int, dict]:
    """The table's rows by point (a point's last row wins, as on resuming)."""
    if not path.exists():
        return {}
    rows: dict[int, dict] = {}
    with open(path, newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            try:
                k = int(row["point"])
            except (KeyError, TypeError, ValueError):
                continue  # a row torn by a kill
            if 0 <= k < count and row.get("status"):
                rows[k] = row
    return rows


def _number(text) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return np.nan


def write_sweep_plots(out) -> list[Path]:
    """Write the figure of the sweep in ``out`` next to its table.

    One varied field: ``payload_vs_<name>.png``; two: ``payload_map.png``. A sweep over more
    fields has no figure (a map cannot show three axes; plot a slice as a sweep of its own) and
    writes nothing.

    Returns:
        The paths written.
    """
    from .plots import DPI, PNG_OPTIONS

    out = Path(out)
    data = sweep_data(out)
    if len(data.names) == 1:
        fig, path = curve_figure(data), out / f"payload_vs_{data.names[0]}.png"
    elif len(data.names) == 2:
        fig, path = map_figure(data), out / "payload_map.png"
    else:
        return []
    fig.savefig(path, dpi=DPI, pil_kwargs=PNG_OPTIONS)
    return [path]


def field_label(name: str) -> str:
    """Axis label of a varied field, with its unit where the name gives it."""
    if name == "time":
        return "motion time T [s]"
    if name.split(".")[-2:-1] == ["position"]:
        return f"{name} [m]"
    return name


def _title(data: SweepData, what: str) -> str:
    missing = int((data.status == MISSING).sum())
    note = f" ({missing} of {data.status.size} points not solved)" if missing else ""
    return f"{what}{note}\ntask {Path(data.task).name}"


def curve_figure(data: SweepData):
    """Payload against the one varied field; points without a payload as marks at 0 kg."""
    from .plots import new_figure

    x, kg, cap, st = data.axes[0], data.payload, data.capacity, data.status
    fig = new_figure(CURVE_SIZE)
    ax = fig.subplots()
    ax.plot(x, kg, "-", color="tab:blue", lw=1.8)  # NaN breaks the line at points without a payload
    converged, unverified = st == "converged", st == "not_verified"
    ax.plot(x[converged], kg[converged], "o", color="tab:blue", ms=5, label="payload (converged)")
    if unverified.any():
        ax.plot(x[unverified], kg[unverified], "o", mfc="white", mec="tab:blue", ms=6,
                label="payload (converged, not verified)")
    failed = np.isin(st, NO_PAYLOAD["failed"][0])
    if failed.any():
        ax.plot(x[failed], np.zeros(failed.sum()), "x", color="tab:red", ms=9, mew=2, clip_on=False,
                label="infeasible or not converged")
    unreachable = st == UNREACHABLE
    if unreachable.any():
        ax.plot(x[unreachable], np.zeros(unreachable.sum()), "v", color="0.45", ms=8, clip_on=False,
                label="unreachable (bad input at the point)")
    known = np.isfinite(cap)
    if known.any():
        c = cap[known]
        if np.ptp(c) <= 1e-6 * max(1.0, np.abs(c).max()):
            ax.axhline(c.mean(), color="0.35", lw=1.2, ls="--", label=f"static capacity {c.mean():.2f} kg")
        else:
            ax.plot(x[known], c, "--", color="0.35", lw=1.2, label="static capacity")
    if not np.isfinite(kg).any() and not known.any():
        ax.set_ylim(-0.05, 1.0)
    ax.set(xlabel=field_label(data.names[0]), ylabel="payload [kg]",
           title=_title(data, f"Payload against {data.names[0]}"))
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def cell_edges(values: np.ndarray) -> np.ndarray:
    """Edges of the cells centred on ascending ``values`` (halfway between neighbours)."""
    if len(values) == 1:
        half = 0.5 * max(abs(values[0]), 1.0) * 0.1
        return np.array([values[0] - half, values[0] + half])
    mid = 0.5 * (values[1:] + values[:-1])
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def map_figure(data: SweepData):
    """Heat map of the payload over two varied fields (the first along x); cells without a payload
    grey or hatched by why, with their payload written in small grids."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Patch, Rectangle

    from .plots import new_figure

    xs, ys = data.axes
    kg, st = data.payload.T, data.status.T  # rows along y
    xe, ye = cell_edges(xs), cell_edges(ys)
    fig = new_figure(MAP_SIZE)
    ax = fig.subplots()
    top = np.nanmax(kg) if np.isfinite(kg).any() else 1.0
    mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(kg), cmap="viridis", vmin=0.0, vmax=max(top, 1e-9),
                         shading="flat")
    bar = fig.colorbar(mesh, ax=ax)
    bar.set_label("payload [kg]")
    legend = []
    for statuses, label, face, hatch in NO_PAYLOAD.values():
        j, i = np.nonzero(np.isin(st, statuses) & ~np.isfinite(kg))
        if not len(i):
            continue
        cells = [Rectangle((xe[a], ye[b]), xe[a + 1] - xe[a], ye[b + 1] - ye[b]) for a, b in zip(i, j)]
        ax.add_collection(PatchCollection(cells, facecolor=face, edgecolor="0.45", linewidth=0.0, hatch=hatch))
        legend.append(Patch(facecolor=face, edgecolor="0.45", hatch=hatch, label=label))
    j, i = np.nonzero(st == "not_verified")
    if len(i):
        ax.plot(xs[i], ys[j], "o", mfc="none", mec="white", ms=12, mew=1.5)
        legend.append(ax.plot([], [], "o", mfc="none", mec="0.2", ms=8, label="converged, not verified")[0])
    if len(xs) <= 12 and len(ys) <= 12:
        j, i = np.nonzero(np.isfinite(kg))
        light = kg[j, i] < 0.6 * top  # viridis is dark below about 60 %
        for a, b, v, white in zip(xs[i], ys[j], kg[j, i], light):
            ax.text(a, b, f"{v:.1f}", ha="center", va="center", fontsize=7, color="white" if white else "black")
    for axis, values in ((ax.xaxis, xs), (ax.yaxis, ys)):
        if len(values) <= 12:
            axis.set_ticks(values, [f"{v:.3g}" for v in values])
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    ax.set(xlabel=field_label(data.names[0]), ylabel=field_label(data.names[1]),
           title=_title(data, "Payload over the grid"))
    if legend:
        ax.legend(handles=legend, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=len(legend),
                  fontsize="small", frameon=False)
    fig.tight_layout()
    return fig
