"""Convergence of the ILP on a set of random PUMA tasks; prints one JSON summary.

Start and goal are the payload frame's positions at random joint configurations (so they are
reachable, and the configuration itself is the IK guess), kept only when both can be held at rest
(static capacity > 0). Each pair is solved at several motion times.

Usage: python scripts/convergence_study.py [--pairs 8] [--times 2.0 2.6 3.2] [--knots 50] [--seed 1]
"""

import argparse
import json
import statistics
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

from dlcc.optimize.ilp import ILP
from dlcc.kinematics import payload_position, set_joint
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task

ROOT = Path(__file__).resolve().parent.parent
MODEL = ROOT / "models" / "puma_track.urdf.xacro"
BASE = yaml.safe_load((ROOT / "tasks" / "puma_shoulder_origin.yaml").read_text())


def random_endpoint(robot, rng, elbow):
    values = {"track": rng.uniform(0.3, 1.7), "waist": rng.uniform(-np.pi, np.pi),
              "shoulder": rng.uniform(-1.2, 1.2)}
    q = pin.neutral(robot.model)
    for n, v in values.items():
        set_joint(robot, q, n, v)
    set_joint(robot, q, "elbow", elbow)
    return payload_position(robot, q).tolist(), {n: float(v) for n, v in values.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pairs", type=int, default=8)
    ap.add_argument("--times", type=float, nargs="+", default=[2.0, 2.6, 3.2])
    ap.add_argument("--knots", type=int, default=50)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--transcription", default=None, help="default: the task default (rk4)")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    elbow0, elbow1 = -3 * np.pi / 4, -3 * np.pi / 5
    robot = load_robot(MODEL, parse_task(BASE))
    runs, pairs = [], 0
    while pairs < args.pairs:
        (p0, g0), (p1, g1) = random_endpoint(robot, rng, elbow0), random_endpoint(robot, rng, elbow1)
        raw = dict(BASE, knots=args.knots, start={"position": p0, "guess": g0}, goal={"position": p1, "guess": g1})
        if args.transcription:
            raw["transcription"] = args.transcription
        try:
            problem = resolve(load_robot(MODEL, parse_task(raw)), parse_task(raw))
        except Exception:
            continue  # singular or outside the limits: draw again
        if problem.payload_bound <= 0:
            continue
        pairs += 1
        for T in args.times:
            task = parse_task(dict(raw, time=T))
            problem = resolve(load_robot(MODEL, task), task)
            guess = quintic_guess(problem)
            out = ILP(problem).run(guess.trajectory, log=None)
            # Bang-bang minimum time of the track moving the whole bare robot by its travel: a rough
            # feasibility bound (it ignores K2, which slows the track, and the arm's reactions).
            mass = sum(inertia.mass for inertia in problem.robot.model.inertias)
            travel = abs(g1["track"] - g0["track"])
            track_time = float(np.sqrt(4 * mass * travel / problem.robot.actuators["track"].K1))
            runs.append({"pair": pairs, "time_s": T, "track_bound_s": round(track_time, 3),
                         "start": raw["start"], "goal": raw["goal"], "converged": out.converged, "reason": out.reason,
                         "iterations": len(out.iterations), "payload_kg": round(out.trajectory.mass, 5),
                         "static_capacity_kg": round(problem.payload_bound, 5),
                         "initial_payload_kg": round(guess.payload, 5)})
            print(json.dumps(runs[-1]), file=sys.stderr, flush=True)
    done = [r for r in runs if r["converged"]]
    summary = {"tasks": len(runs), "converged": len(done), "convergence_rate": len(done) / len(runs),
               "median_iterations_converged": statistics.median(r["iterations"] for r in done) if done else None,
               "max_iterations_converged": max((r["iterations"] for r in done), default=None),
               "at_static_capacity": sum(abs(r["payload_kg"] - r["static_capacity_kg"]) < 1e-4 for r in done),
               "not_converged_reasons": sorted({r["reason"] for r in runs if not r["converged"]}),
               "not_converged_below_track_bound": sum(not r["converged"] and r["time_s"] < r["track_bound_s"]
                                                      for r in runs),
               "converged_when_time_exceeds_track_bound": [sum(r["converged"] for r in runs
                                                               if r["time_s"] >= r["track_bound_s"]),
                                                           sum(r["time_s"] >= r["track_bound_s"] for r in runs)],
               "knots": args.knots, "transcription": parse_task(raw).transcription, "runs": runs}
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
