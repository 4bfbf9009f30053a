"""Random dynamics-limited study: PUMA and UR5 tasks whose payload the dynamics, not the statics,
decide; solves each and prints JSON lines (one per task, then a summary).

The tasks. Each candidate is drawn from its own generator, ``numpy.random.default_rng([seed,
robot, k])`` for the k-th candidate, so a set is reproducible and can be extended. Two families
alternate (the one with fewer tasks selected so far is drawn next):

- ``cartesian``: start and goal are the payload frame's positions at random configurations (the
  configuration is the IK guess, so the branch is the drawn one). PUMA (``shoulder_height 0``):
  track, waist and shoulder planned, the elbow prescribed on a quintic between two folded-back
  angles (-0.8 pi .. -0.6 pi, the paper's beta = pi/5 .. 2 pi/5). UR5: track, shoulder pan and
  lift planned, the elbow and the first wrist joint prescribed, the other wrist joints held.
- ``joints``: joint-space ends (``start: {joints: ...}``) with every joint planned (PUMA 4, UR5 7),
  so every actuator's torque-speed line is a constraint. PUMA: the forearm near vertical (the
  elbow's 6.67 N*m holds a load only so), mostly hanging down with the elbow folded back.

On the PUMA, T = 2.0-2.8 s and the track travels 0.5-1.1 m, as far as T is 1.05-1.12 times its
bang-bang time (below). On the UR5 it travels 0.6-1.4 m while
the shoulder pan swings 1.5-3.0 rad at 1.9-2.5 rad/s on average, so T = 0.6-1.6 s: the UR5's arm
holds 15-80 kg at rest and its track (400 N against 200 N*s/m) tops out at 2 m/s whatever it
carries, so slower motions leave the statics in charge.

A candidate qualifies when (cheap checks first, one ILP solve last):
1. it resolves (IK, joint limits, no singularity) and both ends hold at least MIN_CAPACITY kg
   at rest (the final constraint of section 4, ``static_capacity_kg``);
2. T is at least BOUND_FACTOR times the track's bang-bang minimum time for the bare robot: its
   whole mass pushed by -K1 - K2*v <= F <= K1 - K2*v over the travel of its centre of mass
   along the track between the two rest poses (the track's force alone moves it; the damping is
   on the track's speed, so the bound is rough): the motion is not hopelessly fast;
3. PUMA only: T is at most LOADED_FACTOR times the same bound with the static capacity aboard
   (the centre of mass then includes the load at the payload frame): otherwise the track carries
   the capacity in time and the statics decide (the UR5's track is limited by its speed, not by
   the mass: there the pan swing decides);
4. the quintic joint-space guess carries less than DYNAMICS_RATIO of the static capacity;
5. the ILP (the task's own tolerances and knots, at most SELECTION_ITERATIONS: 300 PUMA,
   150 UR5 iterations) converges with a payload of at least
   MIN_PAYLOAD kg and at most DYNAMICS_RATIO of the static capacity: clearly dynamics-limited.

Qualifying needs a solve, so the selected tasks are cached as YAML: ``--write DIR`` writes them
(``DIR/<name>.yaml`` with a one-line description, and ``DIR/index.yaml`` with the seed, the
model of each file and its figures at selection), ``--from DIR`` reuses them. The default set,
12 PUMA and 10 UR5 tasks of seed 1, is ``tasks/study/``; :func:`study_tasks` reads it when the seed
matches (and draws the missing tasks on from there otherwise).

The study solves each task with ``dlcc.solve(model, task, log=None, check=False)`` (``--method``
is passed only if ``dlcc.solve`` takes a ``method`` argument) and prints per task: T, knots,
converged, reason, iterations, wall time, payload, static capacity, and ``iterations_to_1e-4``,
the first iteration whose payload is within 1e-4 (relative) of the method's own fully converged
answer with the dynamics met (defects within the task's tolerance, end error within eps1). With
``--reference`` that answer is a second run of the same method with eps2 = eps3 = 1e-7 and
max_iterations 1000 (if it ends unconverged, its last iterate with the dynamics met stands in,
flagged ``reference_converged: false``); without it, the run's own final payload.

This replaces the former ``--pairs/--times`` study (random PUMA pairs, each solved at several
times, mostly statics-limited).

Usage: python scripts/convergence_study.py [--robot puma|ur5|all] [--count N] [--seed 1]
       [--method qp|ilp] [--lp-solver clarabel|highs] [--knots M] [--reference] [--from DIR] [--write DIR] [--fresh]
       [--no-solve]
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import re
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

import dlcc
from dlcc.kinematics import joint_values, payload_position, set_joint
from dlcc.optimize.ilp import ILP
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task

ROOT = Path(__file__).resolve().parent.parent
STUDY_DIR = ROOT / "tasks" / "study"
DEFAULT_SEED = 1
DEFAULT_COUNT = {"puma": 12, "ur5": 10}
ROBOT_ID = {"puma": 0, "ur5": 1}
FAMILIES = ("joints", "cartesian")

MIN_CAPACITY = 1.0    # kg both ends hold at rest
MIN_PAYLOAD = 0.5     # kg the ILP carries
DYNAMICS_RATIO = 0.9  # payload at most this share of the static capacity
BOUND_FACTOR = 1.05   # T at least this multiple of the track's bang-bang minimum time
LOADED_FACTOR = 1.1   # PUMA: T at most this multiple of it with the static capacity aboard
TIGHT = {"eps2": 1e-7, "eps3": 1e-7}
TIGHT_ITERATIONS = 1000
WITHIN = 1e-4

PUMA_MODEL = "models/puma_track.urdf.xacro"
UR5_MODEL = "models/ur5_track.urdf.xacro"
PUMA_MASS = 48.0          # kg, all the moving links of models/puma_track.urdf.xacro
PUMA_RATIO = (1.05, 1.12)  # T over the bare track's bang-bang time
UR5_SWING = (1.5, 3.0)   # rad of shoulder pan
UR5_SPEED = (1.9, 2.5)   # rad/s, the pan's average speed: T = swing / speed
SELECTION_ITERATIONS = {"puma": 300, "ur5": 150}  # the ILP at selection must converge within these


def _r(x, digits=4) -> float:
    return round(float(x), digits)


# ----------------------------------------------------------------------------------------- robots

def _puma_base() -> dict:
    src = yaml.safe_load((ROOT / "tasks" / "puma_shoulder_origin.yaml").read_text())
    return {"xacro_args": {"shoulder_height": 0.0}, "payload_frame": "tool", "knots": 50,
            "actuators": src["actuators"], "limits": src["limits"], "tolerances": src["tolerances"],
            "weights": src["weights"], "max_iterations": 300}


def _ur5_base() -> dict:
    src = yaml.safe_load((ROOT / "tasks" / "ur5_track_prescribed.yaml").read_text())
    return {"payload_frame": "ee_link", "knots": 50, "actuators": src["actuators"],
            "limits": src["limits"], "tolerances": src["tolerances"], "weights": src["weights"],
            "max_iterations": 300}


def travel_within(T: float, mass: float, K1: float, K2: float) -> float:
    """The travel whose :func:`track_bound` is ``T``."""
    lo, hi = 0.0, 10.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if track_bound(mass, mid, K1, K2) < T else (lo, mid)
    return 0.5 * (lo + hi)


def _track_pair(rng, lo, hi, travel):
    """Start and goal on the track [lo, hi] a drawn travel apart, in a drawn direction."""
    d = rng.uniform(*travel)
    sign = 1.0 if rng.random() < 0.5 else -1.0
    x0 = rng.uniform(lo, hi - d)
    return (x0, x0 + d) if sign > 0 else (x0 + d, x0)


def draw_puma(rng, family: str) -> dict:
    """A raw PUMA task of the family (see the module docstring); every draw uses the same numbers."""
    base = _puma_base()
    # T close above the bare track's bang-bang time over the travel: the track's 40.62 N, which
    # accelerates the whole 48 kg robot and the load, then decides the payload; further above it the
    # statics do (at T = 2.0-2.8 s drawn apart from the travel, 2 of 126 candidates qualified)
    T = rng.uniform(2.0, 2.8)
    travel = float(np.clip(travel_within(T / rng.uniform(*PUMA_RATIO), PUMA_MASS, 40.62, 6.15), 0.5, 1.1))
    t0, t1 = _track_pair(rng, 0.05, 1.95, (travel, travel))
    waist = rng.uniform(-np.pi, np.pi, 2)
    shoulder = rng.uniform(-0.3, 1.1, 2)        # cartesian: leaning away from the folded forearm
    folded = rng.uniform(-0.8 * np.pi, -0.6 * np.pi, 2)
    down = rng.random() < 0.8                   # joints family: forearm hanging (elbow folded back)
    side = 1.0 if rng.random() < 0.5 else -1.0  # which way the elbow folds
    magnitude = rng.uniform(2.45, 3.0, 2)        # folded elbow, |elbow| [rad]
    lean = rng.uniform(-0.15, 0.15, 2)           # forearm off vertical [rad]
    up_shoulder = rng.uniform(-0.4, 0.4, 2)
    ends = []
    for k, track in enumerate((t0, t1)):
        if family == "cartesian":
            ends.append({"track": track, "waist": waist[k], "shoulder": shoulder[k], "elbow": folded[k]})
        elif down:
            elbow = side * magnitude[k]
            ends.append({"track": track, "waist": waist[k], "shoulder": side * np.pi - elbow + lean[k],
                         "elbow": elbow})
        else:
            ends.append({"track": track, "waist": waist[k], "shoulder": up_shoulder[k],
                         "elbow": -up_shoulder[k] + lean[k]})
    ends = [{n: _r(v) for n, v in e.items()} for e in ends]
    raw = {"description": "", **base, "time": _r(T, 3)}
    if family == "cartesian":
        raw["joints"] = {"planned": ["track", "waist", "shoulder"],
                         "prescribed": {"elbow": {"start": ends[0]["elbow"], "goal": ends[1]["elbow"],
                                                  "profile": "quintic"}}}
        robot = load_robot(ROOT / PUMA_MODEL, parse_task({**raw, "start": {"joints": {"track": 0}},
                                                          "goal": {"joints": {"track": 0}}}))
        for key, e in zip(("start", "goal"), ends):
            q = pin.neutral(robot.model)
            for n, v in e.items():
                set_joint(robot, q, n, v)
            guess = {n: e[n] for n in ("track", "waist", "shoulder")}
            raw[key] = {"position": [_r(x) for x in payload_position(robot, q)], "guess": guess}
    else:
        raw["joints"] = {"planned": ["track", "waist", "shoulder", "elbow"]}
        # a planned elbow is bounded by its line like every planned joint
        raw["actuators"] = {**raw["actuators"], "elbow": {k: v for k, v in raw["actuators"]["elbow"].items()
                                                          if k != "bounded"}}
        raw["start"], raw["goal"] = {"joints": ends[0]}, {"joints": ends[1]}
    return raw


UR5_ARM = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
           "wrist_3_joint"]


def draw_ur5(rng, family: str) -> dict:
    """A raw UR5 task of the family (see the module docstring); every draw uses the same numbers."""
    base = _ur5_base()
    t0, t1 = _track_pair(rng, 0.1, 2.9, (0.6, 1.4))
    # The pan swings the load round 1.5-3.0 rad at 1.9-2.5 rad/s on average (its no-load speed is 3.15
    # rad/s; its torque-speed line leaves 150 - 47.6*2.5 = 31 N*m at 2.5 rad/s): T = swing / speed,
    # 0.6-1.6 s. Slower swings leave the statics in charge (at 1.6-2.3 rad/s, 4 of 48 candidates
    # qualified, none with all seven joints planned): the UR5's arm lifts 15-80 kg at rest, and its
    # track, which tops out at 2 m/s, is limited by its speed rather than by the mass it moves.
    swing = (1.0 if rng.random() < 0.5 else -1.0) * rng.uniform(*UR5_SWING)
    T = abs(swing) / rng.uniform(*UR5_SPEED)
    side = 1.0 if rng.random() < 0.5 else -1.0
    start = {"shoulder_pan_joint": rng.uniform(-np.pi, np.pi), "shoulder_lift_joint": rng.uniform(-2.4, -0.7),
             "elbow_joint": side * rng.uniform(0.6, 2.6), "wrist_1_joint": rng.uniform(-2.0, 0.3),
             "wrist_2_joint": rng.uniform(-np.pi, np.pi), "wrist_3_joint": rng.uniform(-np.pi, np.pi)}
    # each arm joint moves at most about its no-load speed times T / 3 (a quintic peaks at 1.875x)
    # except the pan (above)
    reach = {"shoulder_lift_joint": 0.8, "elbow_joint": 1.0, "wrist_1_joint": 0.8, "wrist_2_joint": 0.8,
             "wrist_3_joint": 0.8}
    bounds = {"shoulder_lift_joint": (-2.9, -0.25), "elbow_joint": (-3.0, 3.0)}
    goal = {"shoulder_pan_joint": start["shoulder_pan_joint"] + swing}
    for n in UR5_ARM[1:]:
        lo, hi = bounds.get(n, (-2 * np.pi, 2 * np.pi))
        goal[n] = float(np.clip(start[n] + rng.uniform(-reach[n], reach[n]), lo, hi))
    ends = [{"track": t0, **start}, {"track": t1, **goal}]
    ends = [{n: _r(v) for n, v in e.items()} for e in ends]
    raw = {"description": "", **base, "time": _r(T, 3)}
    if family == "cartesian":
        for e in ends:  # as in tasks/ur5_track_prescribed.yaml: the last two wrist joints held
            e["wrist_2_joint"], e["wrist_3_joint"] = _r(-np.pi / 2), 0.0
        planned = ["track", "shoulder_pan_joint", "shoulder_lift_joint"]
        raw["joints"] = {"planned": planned, "prescribed": {
            n: {"start": ends[0][n], "goal": ends[1][n], "profile": "quintic"}
            for n in UR5_ARM[2:]}}
        robot = load_robot(ROOT / UR5_MODEL, parse_task({**raw, "start": {"joints": {n: 0 for n in planned}},
                                                         "goal": {"joints": {n: 0 for n in planned}}}))
        for key, e in zip(("start", "goal"), ends):
            q = pin.neutral(robot.model)
            for n, v in e.items():
                set_joint(robot, q, n, v)
            raw[key] = {"position": [_r(x) for x in payload_position(robot, q)],
                        "guess": {n: e[n] for n in planned}}
    else:
        raw["joints"] = {"planned": ["track", *UR5_ARM]}
        raw["start"], raw["goal"] = {"joints": ends[0]}, {"joints": ends[1]}
    return raw


ROBOTS = {"puma": (PUMA_MODEL, draw_puma), "ur5": (UR5_MODEL, draw_ur5)}


# ----------------------------------------------------------------------------------- qualifying

def track_bound(mass: float, travel: float, K1: float, K2: float) -> float:
    """Bang-bang minimum time [s] to move ``mass`` by ``travel`` from rest to rest with a force
    -K1 - K2*v <= F <= K1 - K2*v (full push, then full brake)."""
    if travel <= 0:
        return 0.0
    if K2 <= 0:
        return math.sqrt(4 * mass * travel / K1)
    c = mass / K2
    vmax = K1 / K2

    def distance(v):  # accelerate 0 -> v, then brake v -> 0
        return c * (-v - vmax * math.log1p(-v / vmax)) + c * (v - vmax * math.log1p(v / vmax))

    lo, hi = 0.0, vmax * (1 - 1e-15)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if distance(mid) < travel else (lo, mid)
    v = 0.5 * (lo + hi)
    return c * (-math.log1p(-v / vmax) + math.log1p(v / vmax))


def screen(model: str, raw: dict) -> tuple[dict | None, str]:
    """The cheap checks 1-4: (figures, "") if the candidate passes, else (None, why not)."""
    try:
        task = parse_task(raw)
        problem = resolve(load_robot(model, task), task)
    except Exception as exc:  # unreachable, outside the limits, singular: draw again
        return None, f"resolve: {str(exc).splitlines()[0][:80]}"
    capacity = problem.payload_bound
    if not capacity >= MIN_CAPACITY:
        return None, f"static capacity {capacity:.3g} kg"
    robot = problem.robot
    mass = sum(inertia.mass for inertia in robot.model.inertias)
    travel = float(abs(joint_values(robot, problem.q_goal, "track") - joint_values(robot, problem.q_start, "track")))
    data = robot.model.createData()
    com = [float(pin.centerOfMass(robot.model, data, q)[0]) for q in (problem.q_start, problem.q_goal)]
    tool = [float(payload_position(robot, q)[0]) for q in (problem.q_start, problem.q_goal)]
    a = robot.actuators["track"]
    bound = track_bound(mass, abs(com[1] - com[0]), a.K1, a.K2)
    if task.time < BOUND_FACTOR * bound:
        return None, f"T {task.time} s below {BOUND_FACTOR} x track bound {bound:.3f} s"
    load = min(capacity, 1e3)
    shift = abs(mass * (com[1] - com[0]) + load * (tool[1] - tool[0])) / (mass + load)
    loaded = track_bound(mass + load, shift, a.K1, a.K2)
    if model.endswith("puma_track.urdf.xacro") and task.time > LOADED_FACTOR * loaded:
        return None, f"T {task.time} s above {LOADED_FACTOR} x the loaded track bound {loaded:.3f} s"
    guess = quintic_guess(problem)
    if guess.payload >= DYNAMICS_RATIO * capacity:
        return None, f"the quintic guess carries {guess.payload:.3g} of {capacity:.3g} kg"
    return {"static_capacity_kg": capacity, "track_travel_m": travel, "track_bound_s": bound,
            "loaded_track_bound_s": loaded,
            "guess_payload_kg": guess.payload, "problem": problem}, ""


def qualify(model: str, raw: dict) -> tuple[dict | None, str]:
    """Checks 1-5 (the ILP solve last); (figures at selection, "") or (None, why not)."""
    figures, why = screen(model, raw)
    if figures is None:
        return None, why
    problem = figures.pop("problem")
    robot = "puma" if model.endswith("puma_track.urdf.xacro") else "ur5"
    problem.task.max_iterations = min(problem.task.max_iterations, SELECTION_ITERATIONS[robot])
    start = time.perf_counter()
    out = ILP(problem).run(quintic_guess(problem).trajectory, log=None)
    payload, capacity = float(out.trajectory.mass), figures["static_capacity_kg"]
    figures.update(selection_payload_kg=payload, selection_iterations=len(out.iterations),
                   selection_wall_s=time.perf_counter() - start)
    if not out.converged:
        return None, f"ILP did not converge ({out.reason[:60]})"
    if payload < MIN_PAYLOAD:
        return None, f"payload {payload:.3g} kg"
    if payload > DYNAMICS_RATIO * capacity:
        return None, f"payload {payload:.4g} of static capacity {capacity:.4g} kg"
    return figures, ""


def _describe(name: str, robot: str, raw: dict, fig: dict, seed: int) -> str:
    model = ROBOTS[robot][0] + (" (shoulder_height 0)" if robot == "puma" else "")
    planned = raw["joints"]["planned"]
    ends = "joint-space ends" if "joints" in raw["start"] else "Cartesian ends"
    return (f"Study task {name} (seed {seed}) on {model}: {ends}, {len(planned)} joints planned, track "
            f"{fig['track_travel_m']:.2f} m in T = {raw['time']} s (bare-robot track bound "
            f"{fig['track_bound_s']:.2f} s); dynamics-limited: the ILP at selection carries "
            f"{fig['selection_payload_kg']:.3f} kg of the {fig['static_capacity_kg']:.3f} kg static capacity.")


def _entry(name, robot, raw, fig=None, k=None, family=None) -> dict:
    e = {"name": name, "model": str((ROOT / ROBOTS[robot][0]).resolve()), "task": raw}
    if fig is not None:
        e.update(robot=robot, candidate=k, family=family, figures=fig)
    return e


def select(robot: str, count: int, seed: int, done: list | None = None, examined: int = 0,
           log=sys.stderr) -> tuple[list, int]:
    """Draw and qualify candidates until ``count`` tasks; ``done`` (with ``examined`` candidates
    already seen) continues an earlier selection. Returns (entries, candidates examined)."""
    model, draw = ROBOTS[robot]
    model = str(ROOT / model)
    entries = list(done or [])
    k = examined
    while len(entries) < count:
        family = FAMILIES[k % 2]
        raw = draw(np.random.default_rng([seed, ROBOT_ID[robot], k]), family)
        t0 = time.perf_counter()
        fig, why = qualify(model, raw)
        if log:
            print(json.dumps({"robot": robot, "candidate": k, "family": family, "T": raw["time"],
                              "seconds": round(time.perf_counter() - t0, 1),
                              "selected": fig is not None, "why_not": why or None,
                              **{key: _r(v, 4) for key, v in (fig or {}).items()}}), file=log, flush=True)
        if fig is not None:
            name = f"{robot}_{len(entries) + 1:02d}"
            fig = {key: _r(v, 6) if isinstance(v, float) else v for key, v in fig.items()}
            raw["description"] = _describe(name, robot, raw, fig, seed)
            entries.append(_entry(name, robot, raw, fig, k, family))
        k += 1
    return entries[:count], k


# -------------------------------------------------------------------------------------- caching

def read_dir(folder) -> dict:
    """index.yaml of a task folder with each entry's task: {"seed", robot: {"examined", "entries"}}."""
    folder = Path(folder)
    index = yaml.safe_load((folder / "index.yaml").read_text())
    out = {"seed": index["seed"]}
    for robot, block in index["robots"].items():
        entries = []
        for t in block["tasks"]:
            raw = yaml.safe_load((folder / t["file"]).read_text())
            e = _entry(Path(t["file"]).stem, robot, raw, t.get("figures", {}), t.get("candidate"), t.get("family"))
            e["model"] = str((ROOT / t["model"]).resolve())
            entries.append(e)
        out[robot] = {"examined": block.get("examined", 0), "entries": entries}
    return out


def write_dir(folder, seed: int, selections: dict) -> None:
    """Write each task as DIR/<name>.yaml and DIR/index.yaml (file -> model, figures at selection);
    an index of the same seed keeps its other robots."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    index = {"seed": seed,
             "qualification": {"min_capacity_kg": MIN_CAPACITY, "min_payload_kg": MIN_PAYLOAD,
                               "dynamics_ratio": DYNAMICS_RATIO, "track_bound_factor": BOUND_FACTOR,
                               "puma_loaded_bound_factor": LOADED_FACTOR,
                               "selection_iterations": SELECTION_ITERATIONS,
                               "method": "ilp, the task's tolerances and knots"},
             "robots": {}}
    if (folder / "index.yaml").is_file():  # keep the other robots of the same seed's selection
        old = yaml.safe_load((folder / "index.yaml").read_text())
        if old.get("seed") == seed:
            index["robots"] = {r: b for r, b in old.get("robots", {}).items() if r not in selections}
    for robot, (entries, examined) in selections.items():
        block = {"model": ROBOTS[robot][0], "examined": examined, "tasks": []}
        for e in entries:
            file = f"{e['name']}.yaml"
            (folder / file).write_text(yaml.safe_dump(e["task"], sort_keys=False, width=100000))
            block["tasks"].append({"file": file, "model": ROBOTS[robot][0], "candidate": e.get("candidate"),
                                   "family": e.get("family"), "figures": e.get("figures", {})})
        index["robots"][robot] = block
    (folder / "index.yaml").write_text(yaml.safe_dump(index, sort_keys=False, width=100000))


def _first(entries: list, count: int, examined: int):
    """The first ``count`` entries, and the candidates examined up to the last of them."""
    if count >= len(entries):
        return entries, examined
    last = entries[count - 1].get("candidate") if count else -1
    return entries[:count], (last + 1 if last is not None else examined)


def _selection(robot: str, count: int, seed: int, folder=STUDY_DIR, fresh=False, log=None):
    """(entries, examined): from ``folder`` when it holds this seed's selection, drawn on if short."""
    cached, examined = [], 0
    if not fresh and (Path(folder) / "index.yaml").is_file():
        data = read_dir(folder)
        if data["seed"] == seed and robot in data:
            cached, examined = data[robot]["entries"], data[robot]["examined"]
    if len(cached) >= count:
        return _first(cached, count, examined)
    return select(robot, count, seed, cached, examined, log=log)


def study_tasks(robot: str, count: int, seed: int) -> list[dict]:
    """The first ``count`` dynamics-limited study tasks of ``robot`` ("puma" or "ur5") for ``seed``.

    Each is {"name": "puma_01", "model": absolute path, "task": raw task dict for parse_task}.
    Deterministic: read from tasks/study/ when it holds this seed's selection (seed 1: 12 PUMA,
    10 UR5), otherwise drawn and qualified by one ILP solve per candidate (slow).
    """
    if robot not in ROBOTS:
        raise ValueError(f"robot must be one of {sorted(ROBOTS)}, not {robot!r}")
    entries, _ = _selection(robot, count, seed, log=None)
    return [{"name": e["name"], "model": e["model"], "task": e["task"]} for e in entries]


# ---------------------------------------------------------------------------------------- study

def _method_kwargs(method: str) -> dict:
    if "method" in inspect.signature(dlcc.solve).parameters:
        return {"method": method}
    if method != "ilp":
        sys.exit(f"dlcc.solve takes no 'method' argument in this version: only the ILP is available, "
                 f"not {method!r}.")
    return {}


def _reason(result) -> str:
    m = re.search(r"iterations \((.*)\); initial guess", result.message) or \
        re.search(r"iterations: (.*?)\. ", result.message)
    return m.group(1) if m else result.status


def _within(iterations, reference: float, tol) -> int | None:
    """First iteration with the payload within WITHIN of ``reference`` and the dynamics met."""
    for r in iterations:
        if abs(r["payload_kg"] - reference) <= WITHIN * max(abs(reference), 1e-12) and \
                r["max_defect"] <= tol.defect and r["end_error"] <= tol.eps1:
            return int(r["iteration"])
    return None


def _last_feasible(iterations, tol) -> float | None:
    """The payload of the last iterate with the dynamics met (an unconverged run's best answer)."""
    for r in reversed(iterations):
        if r["max_defect"] <= tol.defect and r["end_error"] <= tol.eps1:
            return float(r["payload_kg"])
    return None


def run_task(entry: dict, robot: str, kwargs: dict, knots=None, transcription=None, reference=False) -> dict:
    raw = entry["task"]
    task = parse_task(raw, entry["name"])
    result = dlcc.solve(entry["model"], task, log=None, check=False, knots=knots, transcription=transcription,
                        **kwargs)
    capacity = min(result.static_capacity_kg.values())
    row = {"name": entry["name"], "robot": robot, "T": task.time, "knots": int(result.problem.get("knots", task.knots)),
           "converged": result.converged, "reason": _reason(result), "iterations": len(result.iterations),
           "wall_time_s": round(result.wall_time_s, 3), "payload_kg": round(result.payload_kg, 6),
           "static_capacity_kg": round(capacity, 6),
           "payload_share": round(result.payload_kg / capacity, 4) if capacity > 0 else None,
           "torque_changes_K1": round(max(result.torque_changes().values(), default=0.0), 3)}
    ref_iterations = []
    if reference:
        tight = dict(raw, tolerances={**raw.get("tolerances", {}), **TIGHT}, max_iterations=TIGHT_ITERATIONS)
        ref = dlcc.solve(entry["model"], parse_task(tight, entry["name"]), log=None, check=False, knots=knots,
                         transcription=transcription, **kwargs)
        row.update(reference="tight run", reference_converged=ref.converged,
                   reference_kg=round(ref.payload_kg, 8), reference_iterations=len(ref.iterations),
                   reference_wall_time_s=round(ref.wall_time_s, 3))
        ref_kg = ref.payload_kg if ref.converged else _last_feasible(ref.iterations, task.tolerances)
        if not ref.converged:
            row["reference_kg"] = round(ref_kg, 8) if ref_kg is not None else None
        ref_iterations = ref.iterations
    else:
        row.update(reference="final iterate")
        ref_kg = result.payload_kg if result.converged else None
    hit, source = None, None
    if ref_kg:
        hit, source = _within(result.iterations, ref_kg, task.tolerances), "run"
        if hit is None and ref_iterations:
            hit, source = _within(ref_iterations, ref_kg, task.tolerances), "reference run"
        row["payload_rel_error"] = float(f"{abs(result.payload_kg - ref_kg) / ref_kg:.3g}")
    row["iterations_to_1e-4"] = hit
    row["iterations_to_1e-4_from"] = source if hit is not None else None
    return row


def _stats(values) -> dict:
    values = [v for v in values if v is not None]
    if not values:
        return {"median": None, "max": None}
    return {"median": round(statistics.median(values), 4), "max": round(max(values), 4)}


def summarize(rows: list, method: str, knots) -> dict:
    out = {"method": method, "knots": knots or "task default (50)", "tasks": len(rows),
           "converged": sum(r["converged"] for r in rows)}
    for key in ("iterations", "iterations_to_1e-4", "wall_time_s", "payload_share", "payload_rel_error",
                "reference_iterations"):
        if any(key in r for r in rows):
            out[key] = _stats([r.get(key) for r in rows if r["converged"] or key == "iterations_to_1e-4"])
    out["reached_1e-4"] = sum(r["iterations_to_1e-4"] is not None for r in rows)
    out["not_converged"] = [r["name"] for r in rows if not r["converged"]]
    out["per_robot"] = {robot: {"tasks": sum(r["robot"] == robot for r in rows),
                                "converged": sum(r["converged"] for r in rows if r["robot"] == robot),
                                "iterations": _stats([r["iterations"] for r in rows if r["robot"] == robot]),
                                "iterations_to_1e-4": _stats([r["iterations_to_1e-4"] for r in rows
                                                              if r["robot"] == robot]),
                                "wall_time_s": _stats([r["wall_time_s"] for r in rows if r["robot"] == robot])}
                        for robot in dict.fromkeys(r["robot"] for r in rows)}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", choices=["puma", "ur5", "all"], default="all")
    ap.add_argument("--count", type=int, default=None,
                    help="tasks per robot (default: 12 PUMA, 10 UR5; with --from, all in the folder)")
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--method", choices=["qp", "ilp"], default="qp")
    ap.add_argument("--knots", type=int, default=None, help="override the tasks' knots")
    ap.add_argument("--transcription", default=None, help="override the tasks' transcription (rk4)")
    ap.add_argument("--lp-solver", choices=["clarabel", "highs"], default="clarabel",
                    help="the subproblems' solver (highs with --method ilp)")
    ap.add_argument("--reference", action="store_true",
                    help="a second, tight run per task (eps2 = eps3 = 1e-7) as the converged answer")
    ap.add_argument("--from", dest="source", metavar="DIR", default=None, help="reuse the tasks cached in DIR")
    ap.add_argument("--write", metavar="DIR", default=None, help="cache the selected tasks in DIR as YAML")
    ap.add_argument("--fresh", action="store_true", help="draw and qualify again, ignoring tasks/study/")
    ap.add_argument("--no-solve", action="store_true", help="only select (and --write) the tasks")
    args = ap.parse_args(argv)
    robots = list(ROBOTS) if args.robot == "all" else [args.robot]
    kwargs = _method_kwargs(args.method)
    if args.lp_solver != "clarabel":
        kwargs["lp_solver"] = args.lp_solver

    selections = {}
    if args.source:
        data = read_dir(args.source)
        for robot in robots:
            block = data.get(robot, {"entries": [], "examined": 0})
            n = len(block["entries"]) if args.count is None else args.count
            if n > len(block["entries"]):
                if data["seed"] is None:
                    sys.exit(f"{args.source} holds {len(block['entries'])} {robot} tasks, not {n}.")
                selections[robot] = select(robot, n, data["seed"], block["entries"], block["examined"])
            else:
                selections[robot] = _first(block["entries"], n, block["examined"])
        seed = data["seed"]
    else:
        seed = args.seed
        for robot in robots:
            n = DEFAULT_COUNT[robot] if args.count is None else args.count
            selections[robot] = _selection(robot, n, seed, fresh=args.fresh, log=sys.stderr)
    if args.write:
        write_dir(args.write, seed, selections)
        print(f"wrote {sum(len(e) for e, _ in selections.values())} tasks to {args.write}", file=sys.stderr)
    if args.no_solve:
        return

    rows = []
    for robot, (entries, _) in selections.items():
        for entry in entries:
            rows.append(run_task(entry, robot, kwargs, args.knots, args.transcription, args.reference))
            print(json.dumps(rows[-1]), flush=True)
    print(json.dumps({"summary": summarize(rows, args.method, args.knots)}), flush=True)


if __name__ == "__main__":
    main()
