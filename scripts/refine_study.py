"""Grid refinement on the study set: how many of the results that converge but do not verify at
the task's knots verify after refinement, and at what time cost. Prints JSON lines (one per task,
then a summary).

Each task of ``tasks/study/`` (``index.yaml`` maps it to its model) is solved once by
``dlcc.solve`` with the default refinement (the knots doubled from the converged result while it
does not verify, up to ``--max-knots``, after a solve again on the same knots with the lines
between the knots as rows where a planned joint's line fails there). The first entry of the
refinement history is the solve at the task's own knots, so a task reports: its verdict there and
its wall time, the verdict after refinement, the knots it ended at, the payloads, each
refinement's knots, iterations and wall time, and the total wall time.

Usage: python scripts/refine_study.py [--robot puma|ur5|all] [--max-knots 400] [--method qp|ilp]
       [--only ur5_05,ur5_07]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import yaml

import dlcc

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "tasks" / "study"


def tasks(robot: str, only: set[str] | None):
    index = yaml.safe_load((STUDY / "index.yaml").read_text())
    for name, entry in index["robots"].items():
        if robot not in ("all", name):
            continue
        for t in entry["tasks"]:
            stem = Path(t["file"]).stem
            if only is None or stem in only:
                yield stem, ROOT / t["model"], STUDY / t["file"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="all", choices=["puma", "ur5", "all"])
    ap.add_argument("--max-knots", type=int, default=400)
    ap.add_argument("--method", default="qp", choices=["qp", "ilp"])
    ap.add_argument("--only", default=None, help="comma-separated task names")
    args = ap.parse_args()
    only = set(args.only.split(",")) if args.only else None
    rows = []
    for name, model, path in tasks(args.robot, only):
        t0 = time.perf_counter()
        r = dlcc.solve(model, path, log=None, method=args.method, max_knots=args.max_knots)
        wall = time.perf_counter() - t0
        first = r.refinement[0]
        row = {"task": name, "knots": first["knots"], "status_at_knots": first["status"],
               "verified_at_knots": first["verified"], "failed_at_knots": first["failed_checks"],
               "wall_at_knots_s": round(first["wall_time_s"], 2), "payload_at_knots_kg": round(first["payload_kg"], 4),
               "status": r.status, "verified": r.verified, "final_knots": r.problem["knots"],
               "payload_kg": round(r.payload_kg, 4), "failed_checks": r.failed_checks,
               "torque_violation_percent_of_K1": round(r.verification["torque_violation"]["percent_of_K1"], 3)
               if r.verification else None,
               "refinement": [{"knots": h["knots"],
                               "lines_between_knots": h.get("lines_between_knots", False),
                               "verified": h["verified"], "iterations": h["iterations"],
                               "wall_s": round(h["wall_time_s"], 2)} for h in r.refinement],
               "wall_s": round(wall, 2), "exit_code": r.exit_code}
        rows.append(row)
        print(json.dumps(row), flush=True)
    failed = [r for r in rows if r["status_at_knots"] == "not_verified"]
    rescued = [r for r in failed if r["verified"]]
    extra = [r["wall_s"] - r["wall_at_knots_s"] for r in failed]
    print(json.dumps({"summary": {
        "tasks": len(rows), "max_knots": args.max_knots, "method": args.method,
        "not_verified_at_knots": len(failed), "verified_after_refinement": len(rescued),
        "still_not_verified": [r["task"] for r in failed if not r["verified"]],
        "final_knots": {r["task"]: r["final_knots"] for r in failed},
        "wall_at_knots_s_median": round(statistics.median([r["wall_at_knots_s"] for r in failed]), 2) if failed else None,
        "wall_refined_s_median": round(statistics.median([r["wall_s"] for r in failed]), 2) if failed else None,
        "extra_wall_s_median": round(statistics.median(extra), 2) if extra else None,
        "extra_wall_s_max": round(max(extra), 2) if extra else None,
        "time_ratio_median": round(statistics.median([r["wall_s"] / r["wall_at_knots_s"] for r in failed]), 2)
        if failed else None}}), flush=True)


if __name__ == "__main__":
    main()
