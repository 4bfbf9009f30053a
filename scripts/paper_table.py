"""Solve the shipped PUMA tasks at several knot counts and print one JSON line per run.

Usage: python scripts/paper_table.py [knots ...]   (default: 50 200)
"""

import json
import sys
from pathlib import Path

import dlcc

ROOT = Path(__file__).resolve().parent.parent
TASKS = ["puma_shoulder_origin", "puma_dynamics"]


def main(argv):
    knots = [int(k) for k in argv] or [50, 200]
    for name in TASKS:
        for m in knots:
            r = dlcc.solve(ROOT / "models" / "puma_track.urdf.xacro", ROOT / "tasks" / f"{name}.yaml",
                           log=None, knots=m)
            print(json.dumps({"task": name, "knots": m, "payload_kg": round(r.payload_kg, 5),
                              "initial_payload_kg": round(r.initial_payload_kg, 5),
                              "static_capacity_kg": {k: round(v, 5) for k, v in r.static_capacity_kg.items()},
                              "converged": r.converged, "iterations": len(r.iterations),
                              "wall_time_s": round(r.wall_time_s, 2), "lp": r.lp}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
