"""The subproblems' solvers side by side: each task solved with each ``--lp-solver``, interleaved.

For every task (the shipped tasks with their models, and the dynamics-limited study of
``scripts/convergence_study.py``) the same solve runs once per solver, one after the other, so
that the machine's noise falls on both alike. Per task and solver it reports the iterations, the
payload, the solve's wall time and the time spent in the subproblems (the iterations' LP time,
corrections included); per task the ratios to the first solver; at the end the medians of those
ratios. One JSON object per line to stdout, the summary last.

Usage:
    python scripts/compare_lp_solvers.py [--solvers clarabel piqp] [--method qp] [--knots M]
                                         [--shipped] [--study puma ur5] [--count N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

SHIPPED = {  # free ends and prescribed joints, which the study's tasks do not have
    "puma_dynamics": ("models/puma_track.urdf.xacro", "tasks/puma_dynamics.yaml"),
    "ur5_track": ("models/ur5_track.urdf.xacro", "tasks/ur5_track.yaml"),
    "ur5_track_prescribed": ("models/ur5_track.urdf.xacro", "tasks/ur5_track_prescribed.yaml"),
    "panda_rail": ("models/panda_rail.urdf", "tasks/panda_rail.yaml"),
}


def tasks(shipped: bool, study: list[str], count: int | None):
    """(name, model path, Task) of the tasks to run."""
    from dlcc.task import load_task, parse_task

    out = []
    if shipped:
        out += [(name, str(ROOT / m), load_task(ROOT / t)) for name, (m, t) in SHIPPED.items()]
    if study:
        import convergence_study as cs

        for robot in study:
            n = count if count is not None else (12 if robot == "puma" else 10)
            out += [(e["name"], e["model"], parse_task(e["task"], e["name"]))
                    for e in cs.study_tasks(robot, n, 1)]
    return out


def run(model: str, task, method: str, solver: str, knots: int | None) -> dict:
    import dlcc

    start = time.perf_counter()
    r = dlcc.solve(model, task, log=None, check=False, method=method, lp_solver=solver, knots=knots)
    wall = time.perf_counter() - start
    return {"iterations": len(r.iterations), "payload_kg": round(r.payload_kg, 6), "status": r.status,
            "wall_time_s": round(wall, 4),
            "subproblem_time_s": round(sum(i["lp_time_s"] for i in r.iterations), 4)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--solvers", nargs="+", default=["clarabel", "piqp"])
    ap.add_argument("--method", default="qp", choices=["qp", "ilp"])
    ap.add_argument("--knots", type=int, default=None, help="override the tasks' knots")
    ap.add_argument("--shipped", action="store_true", help="the shipped tasks of SHIPPED")
    ap.add_argument("--study", nargs="*", default=None, choices=["puma", "ur5"],
                    help="the dynamics-limited study's tasks of these robots")
    ap.add_argument("--count", type=int, default=None, help="study tasks per robot")
    args = ap.parse_args(argv)
    shipped = args.shipped or args.study is None
    chosen = tasks(shipped, args.study or [], args.count)
    ratios = {s: {"wall": [], "subproblem": []} for s in args.solvers[1:]}
    first = args.solvers[0]
    for name, model, task in chosen:
        row = {"task": name, "knots": args.knots or task.knots, "method": args.method}
        for solver in args.solvers:
            row[solver] = run(model, task, args.method, solver, args.knots)
        for solver in args.solvers[1:]:
            wall = row[solver]["wall_time_s"] / row[first]["wall_time_s"]
            sub = row[solver]["subproblem_time_s"] / max(row[first]["subproblem_time_s"], 1e-9)
            payload = row[solver]["payload_kg"] / max(row[first]["payload_kg"], 1e-12) - 1
            row[f"{solver}_over_{first}"] = {"wall": round(wall, 3), "subproblem": round(sub, 3),
                                            "payload_rel": float(f"{payload:.2e}")}
            ratios[solver]["wall"].append(wall)
            ratios[solver]["subproblem"].append(sub)
        print(json.dumps(row), flush=True)
    summary = {"summary": {f"{s}_over_{first}": {"median_wall": round(statistics.median(r["wall"]), 3),
                                                 "median_subproblem": round(statistics.median(r["subproblem"]), 3),
                                                 "tasks": len(r["wall"])}
                           for s, r in ratios.items()}}
    print(json.dumps(summary), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
