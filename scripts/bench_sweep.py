"""Wall time of one sweep run serially, on local processes and on a Dask LocalCluster, with and
without warm starts; prints one JSON line per run and a summary line.

Usage: python scripts/bench_sweep.py [--points 40] [--knots 20] [--workers 2] [--runs serial,local,dask,warm]
The sweep is T over [1.8, 3.2] s on tasks/puma_dynamics.yaml (the PUMA on its track). Each run writes
its own folder under a temporary directory, so nothing is resumed.
"""

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from dlcc.sweep import runner  # noqa: E402
from dlcc.sweep.spec import parse_vary  # noqa: E402

MODEL = ROOT / "models" / "puma_track.urdf.xacro"
TASK = ROOT / "tasks" / "puma_dynamics.yaml"


def one(kind: str, out: Path, points: int, knots: int, workers: int) -> dict:
    sweep = runner.plan(MODEL, TASK, [parse_vary(f"time=1.8:3.2:{points}")], out, knots=knots)
    warm = kind.startswith("warm")
    t0 = time.perf_counter()
    if kind == "dask":
        from distributed import LocalCluster

        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as c:
            started = time.perf_counter()
            outcome = runner.run(sweep, scheduler=c.scheduler_address, warm=False,
                                 progress=runner.Progress(points, stream=open("/dev/null", "w")))
            cluster_start = started - t0
    else:
        cluster_start = 0.0
        outcome = runner.run(sweep, workers=1 if kind in ("serial", "warm_serial") else workers, warm=warm,
                             progress=runner.Progress(points, stream=open("/dev/null", "w")))
    wall = time.perf_counter() - t0
    import csv

    rows = list(csv.DictReader(open(out / runner.TABLE_FILE)))
    per_point = [float(r["wall_time_s"]) for r in rows]
    return {"run": kind, "points": points, "knots": knots, "workers": 1 if "serial" in kind else workers,
            "wall_s": round(wall, 2), "cluster_start_s": round(cluster_start, 2),
            "median_point_s": round(statistics.median(per_point), 3), "sum_point_s": round(sum(per_point), 2),
            "median_iterations": statistics.median(int(r["iterations"] or 0) for r in rows),
            "converged": sum(r["status"] == "converged" for r in rows), "solved": outcome.solved,
            "warm_started": sum(r["warm_start"] == "True" for r in rows),
            "payloads": {int(r["point"]): float(r["payload_kg"] or 0.0) for r in rows},
            "point_s": {int(r["point"]): float(r["wall_time_s"]) for r in rows}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--knots", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--runs", default="serial,local,dask,warm_serial")
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for kind in args.runs.split(","):
            r = one(kind, Path(tmp) / kind, args.points, args.knots, args.workers)
            results.append(r)
            print(json.dumps({k: v for k, v in r.items() if k not in ("payloads", "point_s")}), flush=True)
    by = {r["run"]: r for r in results}
    summary = {}
    if "serial" in by:
        for k in ("local", "dask"):
            if k in by:
                summary[f"speedup_{k}"] = round(by["serial"]["wall_s"] / by[k]["wall_s"], 2)
        if "warm_serial" in by:
            cold, warm = by["serial"], by["warm_serial"]
            summary["warm_over_cold_per_point"] = round(warm["sum_point_s"] / cold["sum_point_s"], 3)
            ratios = [warm["point_s"][k] / cold["point_s"][k] for k in cold["point_s"]]
            summary["median_point_time_ratio_warm_over_cold"] = round(statistics.median(ratios), 3)
            diff = [(warm["payloads"][k] - cold["payloads"][k]) / max(cold["payloads"][k], 1e-9)
                    for k in cold["payloads"] if cold["payloads"][k] > 0]
            summary["warm_payload_rel_diff_min_max"] = [round(min(diff), 5), round(max(diff), 5)] if diff else None
    print(json.dumps({"summary": summary}))


if __name__ == "__main__":
    main()
