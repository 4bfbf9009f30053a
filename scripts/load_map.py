"""Load map of the PUMA on its track: the payload over a grid of goal positions (x, y) at z = 0.3 m.

The base task is tasks/puma_dynamics.yaml (start (0.5, 0.2, 0.3) m, T = 2.2 s, elbow held at
beta = pi/4). With the elbow held, the load point lies 0.383 m from the shoulder axis, so at
z = 0.3 m it can be 0.238 m from the track's line at most, and no further along x than the track's
end (2 m) plus that. The default grid, x 0.6..1.6 m and y -0.35..0.35 m, holds goals that are
reachable and goals that are not (too far to the side). Along x the track reaches every goal, but
the track's force (40.62 N for the whole robot and the load) limits how far the load can be carried
in T: the payload falls with the distance from the start, to none about 1 m along the track from it.

Writes the sweep folder (sweep.json, sweep.csv, points/, payload_map.png) and prints one JSON line:
the number of points per status, the reachable and unreachable cells, and the wall time.

Usage: python scripts/load_map.py [--nx 10] [--ny 10] [--x 0.6 1.6] [--y -0.35 0.35] [--knots 20]
       [--workers N] [--out out/load_map]
"""

import argparse
import collections
import csv
import json
import time
from pathlib import Path

from dlcc.sweep.runner import TABLE_FILE, plan, run
from dlcc.sweep.spec import Vary, linspace
from dlcc.viz.sweep_plots import write_sweep_plots

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", default=str(ROOT / "models" / "puma_track.urdf.xacro"))
    ap.add_argument("--task", default=str(ROOT / "tasks" / "puma_dynamics.yaml"))
    ap.add_argument("--x", type=float, nargs=2, default=[0.6, 1.6], metavar=("START", "STOP"),
                    help="goal x range [m]")
    ap.add_argument("--y", type=float, nargs=2, default=[-0.35, 0.35], metavar=("START", "STOP"),
                    help="goal y range [m]")
    ap.add_argument("--nx", type=int, default=10)
    ap.add_argument("--ny", type=int, default=10)
    ap.add_argument("--knots", type=int, default=20)
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: one per core)")
    ap.add_argument("--out", default="out/load_map")
    args = ap.parse_args(argv)
    varies = [Vary("goal.position.x", linspace(*args.x, args.nx)),
              Vary("goal.position.y", linspace(*args.y, args.ny))]
    start = time.perf_counter()
    sweep = plan(args.model, args.task, varies, Path(args.out), args.knots)
    outcome = run(sweep, workers=args.workers)
    plots = write_sweep_plots(sweep.out)
    with open(sweep.out / TABLE_FILE, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    statuses = collections.Counter(r["status"] for r in rows)
    print(json.dumps({"points": len(sweep.points), "solved_now": outcome.solved, "already_done": outcome.skipped,
                      "statuses": dict(statuses), "converged": statuses["converged"],
                      "unreachable": statuses["error"],
                      "no_payload": len(sweep.points) - statuses["converged"],
                      "interrupted": outcome.interrupted, "knots": args.knots,
                      "sweep_wall_time_s": round(outcome.wall_time_s, 1),
                      "wall_time_s": round(time.perf_counter() - start, 1),
                      "plots": [str(p) for p in plots]}))


if __name__ == "__main__":
    main()
