"""Solve every shipped task with its model, as `dlcc solve` would, and print one JSON line per task:
payload, status, verification, iterations (over every refinement), final knots, wall time and each
planned joint's torque changes summed over the knots (in K1).

Usage: python scripts/shipped_tasks.py [task-name ...]   (default: all of SHIPPED)
"""

import json
import sys
import time
from pathlib import Path

import dlcc
from dlcc.errors import DlccError

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = {
    "puma_paper": "models/puma_track.urdf.xacro",
    "puma_shoulder_origin": "models/puma_track.urdf.xacro",
    "puma_dynamics": "models/puma_track.urdf.xacro",
    "ur5_track_prescribed": "models/ur5_track.urdf.xacro",
    "ur5_track": "models/ur5_track.urdf.xacro",
    "panda_rail": "models/panda_rail.urdf",
    "tiago_table_shelf": "example-robot-data/robots/tiago_description/robots/tiago_no_hand.urdf",
}


def main(argv):
    for name in argv or SHIPPED:
        model = SHIPPED[name]
        path = ROOT / model if model.startswith("models/") else model
        start = time.perf_counter()
        try:
            r = dlcc.solve(path, ROOT / "tasks" / f"{name}.yaml", log=None)
        except DlccError as exc:
            print(json.dumps({"task": name, "error": str(exc)}), flush=True)
            continue
        print(json.dumps({
            "task": name, "model": model, "status": r.status, "payload_kg": round(r.payload_kg, 4),
            "static_capacity_kg": {k: round(v, 4) for k, v in r.static_capacity_kg.items()},
            "verified": r.verified, "failed_checks": r.failed_checks, "iterations": len(r.iterations),
            "knots": r.problem.get("knots"), "refinements": max(len(r.refinement) - 1, 0),
            "wall_time_s": round(time.perf_counter() - start, 2),
            "largest_torque_excess_percent_of_K1": None if not r.verification else
            round(r.verification["torque_violation"]["percent_of_K1"], 3),
            "torque_changes_K1": {j: round(v, 2) for j, v in r.torque_changes().items()}}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
