"""PNG figures of a result folder: the payload per iteration, joints, paths and torques.

The figures follow Korayem, Ghariblu and Basu: fig 3 (payload per ILP iteration), fig 4 (joint
positions and velocities), fig 5 (load and base paths) and figs 6-8 (torques within their
torque-speed lines). Figures are drawn on bare :class:`matplotlib.figure.Figure` objects with
the Agg canvas, so no window ever opens and the pyplot state is left alone. Each figure is laid
out and saved at its final resolution on its own canvas, so the layout's text measurements are
reused when it is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import DlccError
from ..result import (
    JOINTS_FIGURE,
    PATHS_FIGURE,
    PAYLOAD_FIGURE,
    TORQUE_FIGURE,
    ZMP_FIGURE,
    Result,
    load_result,
)
from .model import PRISMATIC, guess_joint_types, joint_types, require_trajectory, result_urdf

DPI = 120
PNG_OPTIONS = {"compress_level": 1}  # zlib level: the figures are mostly flat colour, level 1 is enough
OPTIMAL, INITIAL = dict(ls="-", lw=1.8), dict(ls="--", lw=1.2)


def write_plots(out_dir: Path) -> list[Path]:
    """Write the figures of the result in ``out_dir`` next to it.

    Files: ``payload_iterations.png``, ``joints.png``, ``paths.png``, ``zmp_margin.png`` (with
    tip-over only) and one ``torque_<joint>.png`` per joint with torque-speed bounds.

    Returns:
        The paths written, in that order.

    Raises:
        InputError: The folder holds no result, or a result without trajectory.
    """
    out = Path(out_dir)
    result = load_result(out)
    require_trajectory(result, out, "plot")
    kinds = joint_kinds(result, out)
    figures = {PAYLOAD_FIGURE: payload_figure(result),
               JOINTS_FIGURE: joints_figure(result, kinds),
               PATHS_FIGURE: paths_figure(result)}
    if "zmp_margin" in result.trajectory:
        figures[ZMP_FIGURE] = zmp_margin_figure(result)
    for joint in actuated_joints(result):
        figures[TORQUE_FIGURE.format(joint)] = torque_figure(result, joint, kinds)
    paths = []
    for name, fig in figures.items():
        fig.savefig(out / name, dpi=DPI, pil_kwargs=PNG_OPTIONS)
        paths.append(out / name)
    return paths


def joint_names(result: Result) -> list[str]:
    """Planned then prescribed joints that have a position column."""
    names = list(result.problem.get("planned", [])) + list(result.problem.get("prescribed", {})) \
        + list(result.problem.get("base", {}).get("wheels", []))
    return [n for n in names if f"q_{n}" in result.trajectory]


def actuated_joints(result: Result) -> list[str]:
    """Joints whose torque and torque-speed bounds are in the trajectory table."""
    t = result.trajectory
    return [n for n in joint_names(result) if {f"tau_{n}", f"tau_min_{n}", f"tau_max_{n}"} <= t.keys()]


def torque_bounds(result: Result, joint: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The torque-speed bound curves the torque figure draws (eq 36-37).

    Returns:
        Knot times [s], lower and upper bound [N or N*m] at each knot.
    """
    t = result.trajectory
    return t["time"], t[f"tau_min_{joint}"], t[f"tau_max_{joint}"]


def torque_unit(kind: str) -> str:
    return "N" if kind == PRISMATIC else "N*m"


def joint_kinds(result: Result, out: Path) -> dict[str, str]:
    """``joint: URDF type`` of the result's joints, from its model file (or from the names)."""
    names = joint_names(result)
    try:
        types = joint_types(result_urdf(result, out)[0])
    except DlccError:
        # Units are all the figures need from the model; names decide when it is not at hand.
        return guess_joint_types(names)
    return {n: types.get(n, guess_joint_types([n])[n]) for n in names}


def new_figure(figsize) -> Figure:
    """A figure at the resolution it is saved at, on an Agg canvas of its own."""
    fig = Figure(figsize=figsize, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def payload_figure(result: Result) -> Figure:
    """Payload of the iterate per ILP iteration, iteration 0 being the initial guess (fig 3)."""
    it = result.iterations
    k = np.array([0] + [r["iteration"] for r in it])
    kg = np.array([result.initial_payload_kg] + [r["payload_kg"] for r in it])
    rejected = np.array([False] + [not r["accepted"] for r in it])
    fig = new_figure((7, 4))
    ax = fig.subplots()
    ax.plot(k, kg, "o-", color="tab:blue", ms=4, label="payload of the iterate")
    if rejected.any():
        ax.plot(k[rejected], kg[rejected], "x", color="tab:red", ms=9, mew=2,
                label="rejected step (iterate kept)")
    ax.axhline(result.payload_kg, color="0.5", lw=0.8, ls=":", label=f"result {result.payload_kg:.4f} kg")
    ax.set(xlabel="ILP iteration", ylabel="payload [kg]", title="Payload per iteration")
    ax.set_xlim(left=-0.3)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    return fig


def joints_figure(result: Result, kinds: dict[str, str]) -> Figure:
    """Joint positions and velocities, initial guess dashed and optimum solid (fig 4)."""
    names = joint_names(result)
    opt, ini = result.trajectory, result.initial_trajectory
    fig = new_figure((10, 2.3 * len(names) + 0.6))
    axes = fig.subplots(len(names), 2, sharex=True, squeeze=False)
    for row, n in zip(axes, names):
        pos_unit, vel_unit = ("m", "m/s") if kinds[n] == PRISMATIC else ("rad", "rad/s")
        for table, style, label in ((ini, INITIAL, "initial"), (opt, OPTIMAL, "optimal")):
            if f"q_{n}" not in table:
                continue
            q = table[f"q_{n}"] if kinds[n] == PRISMATIC else np.unwrap(table[f"q_{n}"])
            row[0].plot(table["time"], q, color="tab:blue", label=label, **style)
            row[1].plot(table["time"], table[f"qd_{n}"], color="tab:orange", label=label, **style)
        row[0].set_ylabel(f"{n} [{pos_unit}]")
        row[1].set_ylabel(f"{n} rate [{vel_unit}]")
        for ax in row:
            ax.grid(alpha=0.3)
    for ax in axes[0]:
        ax.legend(loc="best", fontsize="small")
    axes[0, 0].set_title("Joint positions")
    axes[0, 1].set_title("Joint velocities")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def paths_figure(result: Result) -> Figure:
    """Load and base paths, top view (x-y) and side view (x-z), initial and optimal (fig 5)."""
    opt, ini = result.trajectory, result.initial_trajectory
    fig = new_figure((11, 4.2))
    top, side = fig.subplots(1, 2)
    for ax, (a, b) in ((top, "xy"), (side, "xz")):
        for table, style, tag in ((ini, INITIAL, "initial"), (opt, OPTIMAL, "optimal")):
            if "payload_x" not in table:
                continue
            for path, color in (("payload", "tab:red"), ("base", "tab:blue")):
                ax.plot(table[f"{path}_{a}"], table[f"{path}_{b}"], color=color,
                        label=f"{'load' if path == 'payload' else 'base'}, {tag}", **style)
        ax.plot(opt[f"payload_{a}"][[0]], opt[f"payload_{b}"][[0]], "o", color="k", label="start")
        ax.plot(opt[f"payload_{a}"][[-1]], opt[f"payload_{b}"][[-1]], "s", color="k", label="goal")
        ax.set(xlabel=f"{a} [m]", ylabel=f"{b} [m]", aspect="equal", adjustable="datalim")  # a straight path too
        ax.margins(0.15)
        ax.grid(alpha=0.3)
    top.set_title("Top view (x-y)")
    side.set_title("Side view (x-z)")
    side.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def zmp_margin_figure(result: Result) -> Figure:
    """The ZMP's margin in the support polygon along the motion, the margin required dashed and
    the smallest margin marked."""
    opt, ini = result.trajectory, result.initial_trajectory
    required = result.problem.get("base", {}).get("tipover", {}).get("margin", 0.0)
    fig = new_figure((7, 4))
    ax = fig.subplots()
    if "zmp_margin" in ini:
        ax.plot(ini["time"], 1e3 * np.asarray(ini["zmp_margin"]), color="0.5", label="initial", **INITIAL)
    margin = 1e3 * np.asarray(opt["zmp_margin"])
    ax.plot(opt["time"], margin, color="tab:blue", label="optimal", **OPTIMAL)
    ax.axhline(1e3 * required, color="tab:red", lw=1.2, ls="--", label=f"required {1e3 * required:g} mm")
    k = int(np.argmin(margin))
    ax.plot(opt["time"][k], margin[k], "o", color="tab:blue", ms=5)
    ax.annotate(f"smallest {margin[k]:.2f} mm at t = {opt['time'][k]:.3f} s", (opt["time"][k], margin[k]),
                xytext=(0, 18), textcoords="offset points", ha="center", fontsize="small",
                arrowprops=dict(arrowstyle="-", color="0.4", lw=0.8))
    ax.set(xlabel="time [s]", ylabel="ZMP margin [mm]", title="ZMP distance to the support polygon's edge")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def torque_figure(result: Result, joint: str, kinds: dict[str, str]) -> Figure:
    """One joint's torque with its torque-speed bounds (figs 6-8).

    Explicit Euler holds the LP's torques over each interval (bounds at the interval's first
    knot): drawn as steps. The other transcriptions have torques at every knot, linear in between.
    """
    t, lower, upper = torque_bounds(result, joint)
    tau = result.trajectory[f"tau_{joint}"]
    unit = torque_unit(kinds[joint])
    fig = new_figure((7, 4.4))
    ax = fig.subplots()
    bound = dict(lw=1.2, ls="--")
    held = result.problem.get("transcription") == "euler"
    draw = (lambda y, **kw: ax.stairs(y[:-1], t, baseline=None, **kw)) if held else \
        (lambda y, **kw: ax.plot(t, y, **kw))
    draw(upper, color="tab:red", label="upper bound K1 - K2*qd", **bound)
    draw(lower, color="tab:purple", label="lower bound -K1 - K2*qd", **bound)
    draw(tau, color="tab:blue", lw=1.8, label="torque (optimal)")
    K = result.problem.get("actuators", {}).get(joint)
    title = f"Torque of joint {joint}"
    if K:
        title += f" (K1 = {K['K1']:g} {unit}, K2 = {K['K2']:g} {unit}*s/{'m' if unit == 'N' else 'rad'})"
    if joint in (result.problem.get("prescribed") or {}):
        title += "\nprescribed joint: follows its profile, bounds shown for reference"
    ax.set(xlabel="time [s]", ylabel=f"{joint} torque [{unit}]", title=title)
    ax.grid(alpha=0.3)
    # Below the axes: inside, the legend would hide a torque that runs along a bound.
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=3, fontsize="small", frameon=False)
    fig.tight_layout()
    return fig
