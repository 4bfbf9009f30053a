"""The methods side by side on the shipped tasks; prints one JSON line per task and method.

For each: converged, iterations, solve wall time, payload, each planned joint's torque changes
summed over the knots (in K1), and the verified torque-speed violation between the knots.

Usage: python scripts/compare_methods.py [--methods qp ilp] [--knots M] [--tasks MODEL:TASK ...]
"""

import argparse
import json
import time
from pathlib import Path

import dlcc

ROOT = Path(__file__).resolve().parent.parent
TASKS = [("models/puma_track.urdf.xacro", "tasks/puma_shoulder_origin.yaml"),
         ("models/puma_track.urdf.xacro", "tasks/puma_dynamics.yaml"),
         ("models/ur5_track.urdf.xacro", "tasks/ur5_track_prescribed.yaml")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--methods", nargs="+", default=["qp", "ilp"])
    ap.add_argument("--knots", type=int, default=None)
    ap.add_argument("--tasks", nargs="+", default=None, help="MODEL:TASK pairs (default: the shipped tasks)")
    args = ap.parse_args(argv)
    pairs = [tuple(p.split(":", 1)) for p in args.tasks] if args.tasks else TASKS
    for model, task in pairs:
        for method in args.methods:
            start = time.perf_counter()
            r = dlcc.solve(str(ROOT / model), ROOT / task, log=None, knots=args.knots, method=method)
            wall = time.perf_counter() - start
            v = r.verification or {}
            print(json.dumps({
                "task": task, "method": method, "knots": r.problem["knots"], "converged": r.converged,
                "iterations": len(r.iterations), "solve_and_verify_s": round(wall, 3),
                "payload_kg": round(r.payload_kg, 5),
                "static_capacity_kg": round(min(r.static_capacity_kg.values()), 5),
                "torque_changes_K1": {j: round(v, 3) for j, v in r.torque_changes().items()},
                "torque_violation_percent_of_K1": v.get("torque_violation", {}).get("percent_of_K1"),
                "interval_position_error": v.get("interval_position_error")}), flush=True)


if __name__ == "__main__":
    main()
