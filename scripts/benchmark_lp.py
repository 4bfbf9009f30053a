"""Time the ILP with the sparse LP and with the paper's condensed LP (eq 20-45) as the knots grow.

For each task, number of knots m and formulation, runs the ILP from the quintic guess and reports
per-iteration medians of the linearization, LP build and LP solve times (the main LP of each
iteration; a second-order correction solves a second LP that only the total time includes), the
total time, iterations, payload and the LP's rows, columns and nonzeros. One JSON object goes to
stdout at the end, one progress line per run to stderr.

The condensed LP is dense in the states: its nonzeros grow as m^2 and Clarabel's time per LP
faster still. Its runs are capped (--max-iterations) and given a time budget: from the runs at
fewer knots the time of one iteration is predicted (power law, exponent at least 2); the cap is
lowered to fit the budget, and where one iteration would not fit, the LP is only built (its
size and build time measured) and its solve time is extrapolated, flagged as such in the JSON.
Every run happens in a child process, killed after --timeout seconds.

Usage:
    python scripts/benchmark_lp.py [--knots 25 50 ...] [--formulations sparse condensed]
                                   [--tasks puma ur5] [--max-iterations 3] [--budget 180]
                                   [--timeout 600] [--transcription NAME]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import platform
import resource
import sys
import time
import traceback
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
TASKS = {
    "puma": (ROOT / "models" / "puma_track.urdf.xacro", ROOT / "tasks" / "puma_shoulder_origin.yaml"),
    "ur5": (ROOT / "models" / "ur5_track.urdf.xacro", ROOT / "tasks" / "ur5_track_prescribed.yaml"),
}
KNOTS = (25, 50, 100, 200, 400, 800)
RATIO_KNOTS = (400, 800)
MIN_EXPONENT = 2.0  # the condensed LP's nonzeros grow as m^2: no iteration grows slower


def _median(values):
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


def run_case(task_name: str, formulation: str, knots: int, cap: int | None, build_only: bool,
             transcription: str | None = None) -> dict:
    """One ILP run (or one LP build) in this process; plain data for the JSON."""
    from dlcc.optimize.condensed import build_condensed_lp
    from dlcc.optimize.ilp import ILP
    from dlcc.problem import quintic_guess, resolve
    from dlcc.robot import load_robot
    from dlcc.task import load_task
    from dlcc.optimize.transcription import build_lp

    model, task_file = TASKS[task_name]
    t0 = time.perf_counter()
    task = load_task(task_file)
    task.knots = knots
    if transcription is not None:
        task.transcription = transcription
    if cap is not None:
        task.max_iterations = cap
    problem = resolve(load_robot(model, task), task)
    guess = quintic_guess(problem)
    ilp = ILP(problem, formulation=formulation)
    setup = time.perf_counter() - t0
    out = {"task": task_name, "formulation": formulation, "knots": knots, "transcription": task.transcription,
           "planned_joints": problem.robot.n, "moving_joints": problem.robot.model.nv, "setup_s": setup}
    if build_only:
        from dataclasses import replace

        traj = replace(guess.trajectory, tau=guess.trajectory.tau[: ilp.layout.tau_knots])
        t1 = time.perf_counter()
        lin = ilp.transcription.linearize(traj)
        t2 = time.perf_counter()
        bounds = ilp.bounds(traj)
        if formulation == "condensed":
            lp = build_condensed_lp(ilp.layout, traj, lin, bounds, task.initial_radius).lp
        else:
            lp = build_lp(ilp.layout, traj, lin, bounds, task.initial_radius)
        t3 = time.perf_counter()
        out.update(mode="build_only", iteration_cap=0,
                   median_s={"linearize": t2 - t1, "build": t3 - t2, "solve": None},
                   lp={"rows": lp.shape[0], "columns": lp.shape[1], "nonzeros": lp.nnz})
        return out
    t1 = time.perf_counter()
    result = ilp.run(guess.trajectory, log=None)
    total = time.perf_counter() - t1
    its = result.iterations
    med = {"linearize": _median([r.linearize_time_s for r in its if r.linearize_time_s > 0]),
           "build": _median([r.build_time_s for r in its]),
           "solve": _median([r.lp_time_s for r in its])}
    out.update(mode="ilp", iteration_cap=task.max_iterations, iterations=len(its),
               converged=result.converged, reason=result.reason, payload_kg=float(result.trajectory.mass),
               total_s=total, per_iteration_s=total / max(len(its), 1), median_s=med,
               lp={"rows": result.lp_size[0], "columns": result.lp_size[1], "nonzeros": result.lp_nnz})
    return out


def _child(conn, memory_gb, args):
    if memory_gb:
        limit = int(memory_gb * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    try:
        conn.send(run_case(*args))
    except MemoryError:
        conn.send({"error": f"out of memory (address space limited to {memory_gb} GB)"})
    except Exception as exc:  # reported in the JSON, the benchmark goes on
        conn.send({"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(limit=3)})
    conn.close()


def run_isolated(args, timeout: float, memory_gb: float) -> dict:
    """``run_case(*args)`` in a child process; killed after ``timeout`` seconds."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, memory_gb, args))
    start = time.perf_counter()
    proc.start()
    child.close()
    result = None
    if parent.poll(timeout):
        try:
            result = parent.recv()
        except EOFError:
            result = None
    proc.join(5.0)
    if proc.is_alive():
        proc.kill()
        proc.join()
    if result is None:
        reason = (f"killed after {timeout:.0f} s" if time.perf_counter() - start >= timeout
                  else f"child exited with code {proc.exitcode}")
        result = {"error": reason, "timed_out": time.perf_counter() - start >= timeout}
    result.setdefault("task", args[0])
    result.setdefault("formulation", args[1])
    result.setdefault("knots", args[2])
    result["wall_s"] = time.perf_counter() - start
    return result


def _build_solve(run: dict):
    med = run.get("median_s") or {}
    if med.get("build") is None or med.get("solve") is None:
        return None
    return med["build"] + med["solve"]


def fit_exponent(knots, values):
    """Least-squares slope of log(values) against log(knots)."""
    pts = [(k, v) for k, v in zip(knots, values) if v is not None and v > 0]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def _local_exponent(points):
    """Exponent of the last two measured (knots, value) points, at least MIN_EXPONENT."""
    if len(points) < 2:
        return MIN_EXPONENT
    (k1, v1), (k2, v2) = points[-2:]
    return max(MIN_EXPONENT, float(np.log(v2 / v1) / np.log(k2 / k1)))


def plan(formulation, knots, measured, args):
    """Iteration cap and mode of a run, from the runs already measured at fewer knots."""
    if formulation == "sparse":
        return None, False, None
    cap = args.max_iterations
    done = [(r["knots"], r["per_iteration_s"]) for r in measured if r.get("mode") == "ilp" and r.get("iterations")]
    if not done:
        return cap, False, None
    k_last, t_last = done[-1]
    predicted = t_last * (knots / k_last) ** _local_exponent(done)
    fits = int(args.budget // predicted)
    if fits < 1:
        return 0, True, predicted
    return min(cap, fits), False, predicted


def extrapolate_solve(runs, knots):
    """Condensed solve time at ``knots`` from the last two measured solves (power law), and its basis."""
    pts = [(r["knots"], r["median_s"]["solve"]) for r in runs
           if r.get("mode") == "ilp" and r.get("median_s", {}).get("solve")]
    pts = [p for p in pts if p[0] < knots]
    if len(pts) < 2:
        return None, None
    (k1, v1), (k2, v2) = pts[-2:]
    p = float(np.log(v2 / v1) / np.log(k2 / k1))
    return v2 * (knots / k2) ** p, {"from_knots": [k1, k2], "exponent": p}


def summarize(runs, tasks, knots):
    """Condensed/sparse ratios at 400 and 800 knots and the sparse time's exponent in m."""
    ratios, exponents = {}, {}
    for t in tasks:
        sparse = {r["knots"]: r for r in runs if r["task"] == t and r["formulation"] == "sparse" and "error" not in r}
        cond = [r for r in runs if r["task"] == t and r["formulation"] == "condensed" and "error" not in r]
        cond_by = {r["knots"]: r for r in cond}
        ks = sorted(sparse)
        exponents[t] = {
            "sparse_build_solve": fit_exponent(ks, [_build_solve(sparse[k]) for k in ks]),
            "sparse_per_iteration_total": fit_exponent(ks, [sparse[k].get("per_iteration_s") for k in ks]),
            "sparse_solve": fit_exponent(ks, [sparse[k]["median_s"]["solve"] for k in ks]),
            "sparse_nonzeros": fit_exponent(ks, [sparse[k]["lp"]["nonzeros"] for k in ks]),
        }
        ck = sorted(k for k, r in cond_by.items() if r.get("mode") == "ilp")
        exponents[t]["condensed_build_solve"] = fit_exponent(ck, [_build_solve(cond_by[k]) for k in ck])
        ak = sorted(cond_by)
        exponents[t]["condensed_nonzeros"] = fit_exponent(ak, [cond_by[k]["lp"]["nonzeros"] for k in ak])
        ratios[t] = {}
        for k in RATIO_KNOTS:
            if k not in knots or k not in sparse or k not in cond_by:
                continue
            c, s = cond_by[k], _build_solve(sparse[k])
            entry = {"sparse_build_solve_s": s}
            if c.get("mode") == "ilp":
                entry.update(condensed_build_solve_s=_build_solve(c), measured=True)
            else:
                solve, basis = extrapolate_solve(cond, k)
                build = c["median_s"]["build"]
                entry.update(condensed_build_s=build, condensed_solve_s_extrapolated=solve,
                             condensed_build_solve_s=None if solve is None else build + solve,
                             measured=False, extrapolation=basis)
            cbs = entry["condensed_build_solve_s"]
            entry["ratio"] = None if cbs is None or not s else cbs / s
            ratios[t][str(k)] = entry
    return ratios, exponents


def _progress(r: dict) -> str:
    if "error" in r:
        return f"{r['task']:5s} {r['formulation']:9s} m={r['knots']:4d}  ERROR {r['error']}"
    med, lp = r["median_s"], r["lp"]
    fmt = lambda v: "   -   " if v is None else f"{v:7.3f}"
    head = (f"{r['task']:5s} {r['formulation']:9s} m={r['knots']:4d}  lin {fmt(med['linearize'])}  "
            f"build {fmt(med['build'])}  solve {fmt(med['solve'])}  LP {lp['rows']}x{lp['columns']} "
            f"nnz {lp['nonzeros']}")
    if r["mode"] == "build_only":
        return head + "  (built only)"
    return head + (f"  its {r['iterations']}{'*' if not r['converged'] else ''}  total {r['total_s']:.2f} s  "
                   f"payload {r['payload_kg']:.5f} kg")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--knots", type=int, nargs="+", default=list(KNOTS))
    p.add_argument("--formulations", nargs="+", default=["sparse", "condensed"], choices=["sparse", "condensed"])
    p.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    p.add_argument("--max-iterations", type=int, default=3,
                   help="iteration cap of the condensed runs (the sparse runs use the task's own)")
    p.add_argument("--budget", type=float, default=180.0,
                   help="seconds a condensed run may take; beyond it the LP is only built")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds after which a run is killed")
    p.add_argument("--memory-gb", type=float, default=16.0, help="address-space limit of each run")
    p.add_argument("--transcription", default=None, help="override the tasks' transcription of the dynamics")
    args = p.parse_args(argv)

    started = time.perf_counter()
    runs = []
    for t in args.tasks:
        for f in args.formulations:
            measured, timed_out = [], None
            for k in sorted(args.knots):
                cap, build_only, predicted = plan(f, k, measured, args)
                if timed_out is not None:
                    cap, build_only = 0, True
                r = run_isolated((t, f, k, cap, build_only, args.transcription), args.timeout, args.memory_gb)
                if predicted is not None:
                    r["predicted_iteration_s"] = predicted
                if timed_out is not None:
                    r["note"] = f"the run at {timed_out} knots was killed: the LP was built, not solved"
                elif build_only:
                    r["note"] = (f"one iteration predicted to take {predicted:.0f} s, over the {args.budget:.0f} s "
                                 "budget: the LP was built, not solved")
                print(_progress(r), file=sys.stderr, flush=True)
                runs.append(r)
                if r.get("timed_out"):
                    timed_out = k
                if "error" not in r:
                    measured.append(r)
    ratios, exponents = summarize(runs, args.tasks, args.knots)

    import clarabel

    report = {
        "machine": {"cpus": mp.cpu_count(), "python": platform.python_version(), "clarabel": clarabel.__version__,
                    "platform": platform.platform()},
        "settings": {"knots": sorted(args.knots), "formulations": args.formulations, "tasks": args.tasks,
                     "condensed_iteration_cap": args.max_iterations, "sparse_iteration_cap": "the task's",
                     "condensed_budget_s": args.budget, "timeout_s": args.timeout,
                     "transcription": args.transcription or "the task's (see each run)"},
        "notes": [
            "median_s: medians over the ILP iterations of the linearization (iterations that relinearize), the "
            "LP build and the main LP's Clarabel solve; per_iteration_s = total_s / iterations includes the "
            "second-order-correction LPs.",
            "Condensed runs stop at their iteration cap (converged false): compare their per-iteration times, "
            "not their payloads.",
            "ratios: condensed / sparse median build+solve time of one iteration; where the condensed LP was only "
            "built, its solve time is extrapolated from the two largest measured solves (measured false).",
            "exponents: least-squares slopes of log(time or nonzeros) against log(knots).",
        ],
        "runs": runs,
        "ratios": ratios,
        "exponents": exponents,
        "wall_s": time.perf_counter() - started,
    }
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
