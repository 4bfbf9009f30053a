"""Grid convergence: payload and verified errors against knots for each transcription.

Prints one JSON object and writes a PNG plot (payload and verification errors against knots).

Usage: python scripts/grid_convergence.py [--task tasks/puma_dynamics.yaml] [--knots 25 50 ...]
       [--out grid_convergence.png]
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

import dlcc
from dlcc.task import TRANSCRIPTIONS

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--task", default=str(ROOT / "tasks" / "puma_dynamics.yaml"))
    ap.add_argument("--model", default=str(ROOT / "models" / "puma_track.urdf.xacro"))
    ap.add_argument("--knots", type=int, nargs="+", default=[25, 50, 100, 200, 400, 800])
    ap.add_argument("--transcriptions", nargs="+", default=list(TRANSCRIPTIONS))
    ap.add_argument("--out", default="grid_convergence.png")
    ap.add_argument("--replot", default=None, metavar="JSON", help="only redraw the plot from a previous run's JSON")
    args = ap.parse_args(argv)
    if args.replot:
        rows = json.loads(Path(args.replot).read_text())["runs"]
        _plot(rows, list(dict.fromkeys(r["transcription"] for r in rows)), Path(args.out))
        return
    rows = []
    for name in args.transcriptions:
        for m in args.knots:
            r = dlcc.solve(args.model, args.task, log=None, knots=m, transcription=name)
            v = r.verification or {}
            rows.append({"transcription": name, "knots": m, "converged": r.converged,
                         "payload_kg": r.payload_kg, "iterations": len(r.iterations),
                         "wall_time_s": round(r.wall_time_s, 2),
                         "open_loop_position_error": v.get("max_position_error"),
                         "payload_frame_error_m": v.get("payload_position_error_m"),
                         "interval_position_error": v.get("interval_position_error"),
                         "interval_velocity_error": v.get("interval_velocity_error"),
                         "torque_violation_percent_K1": (v.get("torque_violation") or {}).get("percent_of_K1")})
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    finest = {n: max((r for r in rows if r["transcription"] == n and r["converged"]),
                     key=lambda r: r["knots"], default=None) for n in args.transcriptions}
    for r in rows:
        ref = finest[r["transcription"]]
        r["payload_vs_finest_percent"] = (100 * (r["payload_kg"] / ref["payload_kg"] - 1)
                                          if ref and ref["payload_kg"] else None)
    _plot(rows, args.transcriptions, Path(args.out))
    print(json.dumps({"task": args.task, "plot": args.out, "runs": rows}, indent=1))


def _plot(rows, names, path: Path):
    fig = Figure(figsize=(12, 4.2), layout="constrained")
    ax_p, ax_e, ax_t = fig.subplots(1, 3)
    for name in names:
        rs = [r for r in rows if r["transcription"] == name and r["converged"]]
        k = np.array([r["knots"] for r in rs])
        line = ax_p.plot(k, [r["payload_kg"] for r in rs], "o-", label=name)[0]
        color = line.get_color()
        ax_e.plot(k, [r["open_loop_position_error"] for r in rs], "o-", color=color, label=f"{name}: open loop, at T")
        ax_e.plot(k, [r["interval_position_error"] for r in rs], "s--", color=color, label=f"{name}: per interval")
        ax_t.plot(k, [r["torque_violation_percent_K1"] for r in rs], "o-", color=color, label=name)
    ax_p.set(ylabel="payload [kg]", title="Payload against knots")
    ax_e.set(yscale="log", ylabel="re-simulated position error [m or rad]", title="Verified error")
    ax_t.set(ylabel="torque-speed violation [% of K1]", title="Torque check along the motion")
    knots = sorted({r["knots"] for r in rows})
    for ax in (ax_p, ax_e, ax_t):
        ax.set_xscale("log")
        ax.set_xticks(knots, [str(k) for k in knots])
        ax.xaxis.set_minor_locator(NullLocator())  # the knots themselves label the axis
        ax.set_xlabel("knots m")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
