"""Why a task cannot be done, in the user's units: which joint, where, by how much.

- :func:`static_infeasibility`: an end point the robot cannot hold at rest with no payload;
- :func:`shortfall`: where a trajectory that did not converge misses the goal or the dynamics;
- :func:`least_widening`: the least widening of each torque-speed line that makes the motion
  possible with no payload (a second iteration with the lines relaxed), and
  :func:`least_widening_from` the least of it from several starts.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ..problem import TIPOVER, Problem
from ..trajectory import Trajectory

PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")
SPEED_SHARE = 0.9  # a speed-limited joint averaging this share of its limit over T is named in a diagnosis


def torque_unit(robot, joint: str) -> str:
    """N for a prismatic joint, N*m for a revolute one (a differential drive's wheel too)."""
    if robot.drive is not None and joint in robot.drive.wheels:
        return "N*m"
    model = robot.model if robot.model.existJointName(joint) else robot.full_model  # a held joint: welded
    return "N" if model.joints[model.getJointId(joint)].shortname().startswith("JointModelP") else "N*m"


def position_unit(robot, joint: str) -> str:
    """m for a prismatic joint, rad for a revolute one (speeds per second of it)."""
    return "m" if torque_unit(robot, joint) == "N" else "rad"


def static_infeasibility(problem: Problem):
    """(message, diagnosis) when an end point cannot be held at rest with no payload, else None."""
    robot = problem.robot
    infeasible = [(k, c) for k, c in problem.capacity.items() if not c.feasible]
    if not infeasible:
        return None
    joints = [(k, c) for k, c in infeasible if c.joint != TIPOVER]
    if not joints:
        return _tips_over(problem, infeasible[0])
    where, c = max(joints, key=lambda kc: abs(kc[1].needed) - kc[1].K1)
    short = abs(c.needed) - c.K1
    unit = torque_unit(robot, c.joint)
    held = c.joint in robot.held_lines  # a locked or unlisted joint, held still by its motor
    message = (f'infeasible: at the {where} pose the {"held " if held else ""}{c.joint} joint needs '
               f"{abs(c.needed):.2f} {unit} to hold the robot at rest with no payload, {short:.2f} {unit} more than "
               f"its K1 = {c.K1:g} {unit}. No trajectory can carry a payload between rest states the robot cannot "
               "hold. Move that end point, change the prescribed joints, or use a stronger actuator"
               + (f" (or hold {c.joint} elsewhere under joints.locked, plan it, or give it 'bounded: false' under "
                  "actuators if a brake holds it)." if held else "."))
    others = [f"{k} needs {abs(v.needed):.2f} of {v.K1:g}" for k, v in problem.capacity.items()
              if k != where and not v.feasible]
    if others:
        message += f" (The {c.joint} joint at the {', '.join(others)}.)"
    diagnosis = {"kind": "static", "where": where, "joint": c.joint, "needed": abs(c.needed),
                 "K1": c.K1, "short_by": short,
                 "endpoints": {k: {"joint": v.joint, "needed": abs(v.needed), "K1": v.K1,
                                   "feasible": v.feasible} for k, v in problem.capacity.items()}}
    return message, diagnosis


def _tips_over(problem: Problem, at) -> tuple[str, dict]:
    """The static infeasibility of an end where the bare robot standing at rest keeps its centre of mass less than
    the margin base.tipover asks inside the support polygon (:func:`dlcc.tipover.rest_capacity`)."""
    where, c = at
    inside, margin = c.needed, c.K1
    lies = f"{abs(inside) * 1e3:.1f} mm {'inside' if inside >= 0 else 'outside'}"
    message = (f"infeasible: at the {where} pose, standing at rest with no payload, the robot's centre of mass lies "
               f"{lies} the support polygon's nearest edge, against the {margin * 1e3:g} mm margin base.tipover asks, "
               "so it could not stand there with any payload. Move that end point (an arm's reach over the base), "
               "or ask a smaller margin.")
    diagnosis = {"kind": "tipover", "where": where, "com_margin_m": inside, "margin_m": margin}
    return message, diagnosis


def fixed_travel(problem: Problem) -> np.ndarray | None:
    """Each planned joint's travel between the ends, (n,) [m or rad]; None where an end is free (the
    optimizer then chooses it)."""
    if any(t is not None for t in problem.targets.values()):
        return None
    robot = problem.robot
    return np.abs(pin.difference(robot.model, problem.q_start, problem.q_goal)[robot.vp])


def speed_infeasibility(problem: Problem):
    """(message, diagnosis) when a task that bounds the speeds (``velocity_limits``) asks a planned
    joint between fixed ends to travel farther than its velocity limit covers in T, else None."""
    robot, task = problem.robot, problem.task
    travel = fixed_travel(problem)
    if not problem.top_speeds or travel is None:
        return None
    reach = {n: top * task.time for n, top in problem.top_speeds.items()}
    short = {n: travel[i] - reach[n] for i, n in enumerate(robot.planned) if n in reach and travel[i] >= reach[n]}
    if not short:
        return None
    joint = max(short, key=lambda n: short[n] / reach[n])
    i = robot.planned.index(joint)
    unit, top = position_unit(robot, joint), problem.top_speeds[joint]
    message = (f"infeasible: the {joint} joint must travel {travel[i]:.4g} {unit} in T = {task.time:g} s, and at "
               f"its velocity limit of {top:g} {unit}/s it covers at most {reach[joint]:.4g} {unit} in that time "
               f"({short[joint]:.3g} {unit} short), however strong its drive. Give a time longer than "
               f"{travel[i] / top:.4g} s (more, for speeding up and slowing down), or velocity_limits: false.")
    diagnosis = {"kind": "speed", "joint": joint, "travel": float(travel[i]), "velocity_limit": top,
                 "time_s": task.time, "short_by": float(short[joint])}
    return message, diagnosis


def translating_joints(robot) -> list[str]:
    """The planned joints that translate the whole robot along a horizontal direction fixed in the world:
    prismatic, with only prismatic joints between them and the world (a rail, a planar base's x and y;
    not a differential drive's, whose wheels carry the lines). The robot's Lagrangian does not depend
    on their position, so the impulse of their force over a motion from rest to rest is zero."""
    if robot.drive is not None:
        return []
    model = robot.model
    data = model.createData()
    q0 = pin.neutral(model)
    pin.computeJointJacobians(model, data, q0)
    gravity = model.gravity.linear
    found = []
    for name in robot.planned:
        j = model.getJointId(name)
        chain, k = [], j
        while k > 0:
            chain.append(k)
            k = model.parents[k]
        if not all(model.joints[c].shortname() in PRISMATIC for c in chain):
            continue
        jacobian = np.reshape(pin.getJointJacobian(model, data, j, pin.ReferenceFrame.WORLD), (6, model.nv))
        column = jacobian[:, model.joints[j].idx_v]
        axis = column[:3] / np.linalg.norm(column[:3])
        if abs(axis @ gravity) <= 1e-9 * np.linalg.norm(gravity):
            found.append(name)
    return found


def line_speed_infeasibility(problem: Problem):
    """(message, diagnosis) when a translating joint (:func:`translating_joints`) between fixed ends must
    travel d in T beyond what its torque-speed line allows on average, else None.

    From rest to rest the robot's momentum along the joint starts and ends at zero and only the joint's
    force F changes it, so the integral of F over T vanishes; integrating F <= K1 - K2 v then gives
    K2 d <= K1 T, whatever the rest of the robot does (eq 36-37 over the whole motion)."""
    robot, task = problem.robot, problem.task
    travel = fixed_travel(problem)
    if travel is None:
        return None
    short = {}
    for name in translating_joints(robot):
        a = robot.actuators[name]
        i = robot.planned.index(name)
        if a.K2 > 0 and travel[i] >= a.K1 / a.K2 * task.time:
            short[name] = travel[i] - a.K1 / a.K2 * task.time
    if not short:
        return None
    joint = max(short, key=short.get)
    i, a = robot.planned.index(joint), robot.actuators[joint]
    top = a.K1 / a.K2
    message = (f"infeasible: the {joint} joint must travel {travel[i]:.4g} m in T = {task.time:g} s, and its "
               f"torque-speed line lets it average at most its no-load speed K1/K2 = {top:.4g} m/s: from rest to "
               "rest the impulse of its force is zero (the robot's momentum along it starts and ends at zero, and "
               "only that force changes it), so |F + K2 v| <= K1 gives K2 * travel <= K1 * T whatever the rest of "
               f"the robot does ({short[joint]:.3g} m short). Give a time longer than {travel[i] / top:.4g} s "
               "(more, for speeding up and slowing down), a shorter travel, or a drive with a higher no-load speed.")
    diagnosis = {"kind": "no_load_speed", "joint": joint, "travel": float(travel[i]), "no_load_speed": top,
                 "time_s": task.time, "short_by": float(short[joint])}
    return message, diagnosis


def drive_speed_note(problem: Problem) -> str:
    """One line where a differential drive must carry its base farther between fixed ends than its wheels'
    no-load speed covers in T while it keeps its heading; '' otherwise.

    Heading fixed, the robot's momentum along it starts and ends at zero and only the wheels' traction forces
    change it, and each wheel's spin starts and ends at rest, so the wheels' torque impulses sum to zero; summing
    their lines ``tau + K2 spin <= K1`` over T then bounds the distance by ``r T (K1_R + K1_L) / (K2_R + K2_L)``
    (eq 36-37 over the whole motion). A motion that turns on its way is not so bounded: a note, not a verdict."""
    robot, drive, T = problem.robot, problem.robot.drive, problem.task.time
    travel = fixed_travel(problem)
    if drive is None or travel is None:
        return ""
    right, left = (robot.actuators[w] for w in drive.wheels)
    if right.K2 + left.K2 <= 0.0:
        return ""
    top = drive.radius * (right.K1 + left.K1) / (right.K2 + left.K2)
    distance = float(np.hypot(travel[0], travel[1]))
    if distance < top * T:
        return ""
    return (f"base: it must cover {distance:.4g} m in T = {T:g} s, and while it keeps its heading its wheels' "
            f"no-load speed lets it average at most {top:.4g} m/s ({top * T:.4g} m; from rest to rest the wheels' "
            "torque impulses cancel, so their lines bound the distance): only a motion that turns on its way can "
            f"get there, and the search may well end infeasible. A time longer than {distance / top:.4g} s (more, "
            "for speeding up and slowing down) or wheels with a higher no-load speed lift that bound")


def shortfall(problem: Problem, method, traj: Trajectory) -> dict:
    """Where a trajectory falls short: its end-state error, and its dynamics defects as the torque
    [N*m or N] that would close them (velocity defect times M / h)."""
    robot = problem.robot
    d = method.transcription.defects(traj)
    n = robot.n
    M = np.array([pin.crba(problem.dynamics.model, problem.dynamics.data, q) for q in traj.Q[:-1]])
    M = np.triu(M) + np.transpose(np.triu(M, 1), (0, 2, 1))
    vp = robot.vp
    torque = np.einsum("kij,kj->ki", M[:, vp][:, :, vp], d[:, n:]) / problem.h
    k, i = np.unravel_index(np.argmax(np.abs(torque)), torque.shape)
    end = method.end_error(traj)
    e = int(np.argmax(np.abs(end)))
    name, kind = method.ends.labels()[e]
    return {"kind": "dynamics", "joint": robot.planned[i], "time_s": float(problem.t[k]),
            "short_by": float(abs(torque[k, i])), "max_defect": float(np.abs(d).max()),
            "end_error": float(abs(end[e])), "end_joint": name, "end_error_kind": kind,
            **({"speed_share": shares} if (shares := speed_shares(problem)) else {})}


def speed_shares(problem: Problem, least: float = SPEED_SHARE) -> dict:
    """{joint: its travel between fixed ends over its velocity limit times T} for the speed-limited
    joints (``velocity_limits``) that must average at least ``least`` of their limit."""
    travel, robot = fixed_travel(problem), problem.robot
    if not problem.top_speeds or travel is None:
        return {}
    shares = {n: float(travel[robot.planned.index(n)] / (top * problem.task.time))
              for n, top in problem.top_speeds.items()}
    return {n: x for n, x in shares.items() if x >= least}


class Widening(NamedTuple):
    """What the iteration with the lines relaxed finds: each actuator's widening where it needs one,
    the time it needs it most, and the motion (with no payload)."""

    needed: dict   # {actuator: widening [N*m or N]}: the joints (or a differential drive's wheels) short
    most: dict     # {actuator: time [s]} where each needs its widening most
    motion: Trajectory

    def cost(self, robot) -> float:
        """The widenings summed over each actuator's K1."""
        return sum(x / robot.actuators[n].K1 for n, x in self.needed.items())


def least_widening(problem: Problem, formulation: str, traj: Trajectory, log=None) -> Widening | None:
    """The least widening of each planned joint's torque-speed line that makes a motion with no payload
    possible, from ``traj``: the iteration with the lines relaxed (the regularized method's on the
    sparse formulation, the paper's ILP on the condensed one), its progress printed to ``log``.

    Returns:
        The :class:`Widening` found, or None if that iteration does not converge.
    """
    if formulation == "sparse":
        from .qp import RegularizedQP

        repair = RegularizedQP(problem, relax=True)
    else:
        from .ilp import ILP

        repair = ILP(problem, formulation, relax=True)
    fixed = repair.run(replace(traj, mass=0.0), log=log)
    if not fixed.converged:
        return None
    motion, robot = fixed.trajectory, problem.robot
    line = repair.line_excess(motion)
    wide = [(str(robot.label(n)), i) for i, n in enumerate(robot.planned) if line[:, i].max() > 1e-6]
    needed = {name: float(line[:, i].max()) for name, i in wide}
    most = {name: float(problem.t[int(np.argmax(line[:, i]))]) for name, i in wide}
    return Widening(needed, most, motion)


def least_widening_from(problem: Problem, formulation: str, starts: dict, log=None) -> Widening | None:
    """:func:`least_widening` from each of ``starts`` ({what it is: trajectory}) in turn (the search is
    local), the least found: the first that needs no widening ends the search; otherwise the smallest in
    the sum of the widenings over K1. None if no search converges."""
    best, cost = None, np.inf
    for name, start in starts.items():
        if log:
            print(f"      from {name}:", file=log, flush=True)
        found = least_widening(problem, formulation, start, log)
        if found is None:
            continue
        if not found.needed:
            return found
        total = found.cost(problem.robot)
        if total < cost:
            best, cost = found, total
    return best


def describe_shortfall(robot, d: dict, eps1: float) -> str:
    """One or two sentences on a :func:`shortfall` for the user."""
    return " ".join(filter(None, [_describe_torques(robot, d, eps1), _describe_speeds(robot, d)]))


def _describe_speeds(robot, d: dict) -> str:
    """A sentence on the speed-limited joints that must run near their limits all the way, or ''."""
    shares = d.get("speed_share") or {}
    if not shares:
        return ""
    (first, share), *others = sorted(shares.items(), key=lambda item: -item[1])
    also = f" (and {', '.join(f'the {n} joint {100 * x:.1f}%' for n, x in others)})" if others else ""
    return (f"With velocity_limits, the {first} joint must average {100 * share:.1f}% of its velocity limit over "
            f"T{also}: that leaves little time to speed up and slow down, which a stronger drive does not give "
            "back; a longer time, or more knots (the speeds settle only at them), may.")


def _describe_torques(robot, d: dict, eps1: float) -> str:
    if d.get("torque_needed"):
        most = d.get("torque_needed_at_s", {})
        short = " and ".join(f"the {n} joint gets {x:.3g} {torque_unit(robot, n)} more than its torque-speed "
                             f"line allows (K1 {robot.actuators[n].K1:g} -> {robot.actuators[n].K1 + x:.4g}"
                             + (f", most at t = {most[n]:.3f} s" if n in most else "") + ")"
                             for n, x in d["torque_needed"].items())
        return (f"Even with no payload no motion was found within the torque-speed lines: the nearest one "
                f"found (the lines widened as little as that search could) is possible only if {short}. A "
                "longer motion time, other end points or a stronger actuator may make the task feasible.")
    parts = []
    if d["end_error"] > eps1:
        name, kind = d["end_joint"], d["end_error_kind"]
        if name.startswith("payload frame"):  # a free end's pose row
            unit = "rad" if "orientation" in kind else "m"
            parts.append(f"The closest motion found misses its {kind} by {d['end_error']:.3g} {unit} "
                         f"({name}).")
        else:
            unit = position_unit(robot, name) + ("/s" if kind == "velocity" else "")
            parts.append(f"The closest motion found ends with the {name} joint {d['end_error']:.3g} {unit} "
                         f"off its goal {kind}.")
    wheeled = robot.drive is not None and d["joint"] in ("base_x", "base_y")  # a slot the wheels drive
    K1 = robot.actuator(d["joint"]).K1 if d["joint"] in robot.actuators or wheeled else 1.0
    if not np.isfinite(d["short_by"]) or d["short_by"] > 1e3 * K1:  # no torque closes that: the flow diverged
        parts.append(f"The integrated motion diverges near the {d['joint']} joint at t = {d['time_s']:.3f} s "
                     f"(dynamics defects up to {d['max_defect']:.3g}): the intervals are too long for the arm's "
                     "fastest dynamics there. Use more knots, or a longer time.")
    elif d["short_by"] > 1e-3 and robot.drive is not None and d["joint"] in ("base_x", "base_y", "base_yaw"):
        axis = d["joint"].removeprefix("base_")
        parts.append(f"It breaks the dynamics most in the base's {axis} motion at t = {d['time_s']:.3f} s, "
                     f"which would need {d['short_by']:.3g} {'N*m' if axis == 'yaw' else 'N'} more than the "
                     "wheels give.")
    elif d["short_by"] > 1e-3:
        parts.append(f"It breaks the dynamics most at the {d['joint']} joint at t = {d['time_s']:.3f} s, which "
                     f"would need {d['short_by']:.3g} {torque_unit(robot, d['joint'])} more than its "
                     "torque-speed line allows.")
    parts.append("A longer motion time or other end points may make the task feasible.")
    return " ".join(parts)
