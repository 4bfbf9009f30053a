"""The fully resolved problem: endpoints in joint space, profiles at the knots, bounds, statics."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from .dynamics import Dynamics
from .kinematics import PoseTarget, is_free, joint_values, pose_ik, rest_to_rest, set_joint, solve_endpoint
from .robot import Robot
from .task import Task
from .trajectory import Trajectory, bound_violation, payload_interval

TIPOVER = "tip-over"  # what decides a static capacity that the support polygon bounds, in place of a joint


@dataclass
class StaticCapacity:
    """Largest payload held at rest at one pose, and the joint that decides it (TIPOVER: the ZMP's margin)."""

    kg: float
    joint: str
    needed: float        # torque [N*m or N] that joint needs with no payload
    K1: float

    @property
    def feasible(self) -> bool:
        return self.kg >= 0.0


@dataclass
class Problem:
    """A task resolved on a robot: everything the ILP needs, in arrays.

    Attributes:
        q_start, q_goal: Configurations (nq,) at the two rest states.
        t: Knot times (m+1,) [s]; h = T/m.
        profile_q, profile_v, profile_a: Prescribed joints' values, rates and accelerations at
            the knots, shape (m+1, n_prescribed).
        capacity: Static capacity at the start and at the goal.
    """

    robot: Robot
    task: Task
    dynamics: Dynamics
    q_start: np.ndarray
    q_goal: np.ndarray
    t: np.ndarray
    profile_q: np.ndarray
    profile_v: np.ndarray
    profile_a: np.ndarray
    capacity: dict[str, StaticCapacity] = field(default_factory=dict)
    targets: dict[str, PoseTarget | None] = field(default_factory=dict)
    support: object = None  # dlcc.tipover.Support when the task checks tip-over
    substeps: int = 4   # RK4 steps per interval of the rk4 transcription (optimize.transcription.rk4_substeps)

    @property
    def m(self) -> int:
        return len(self.t) - 1

    @property
    def h(self) -> float:
        return self.task.time / self.m

    def prescribed_motion(self, t):
        """Prescribed joints' values, rates and accelerations at times ``t``, each of shape
        ``t.shape + (n_r,)``: (len(t), n_r) for an array of times, (n_r,) at one time."""
        t = np.asarray(t, float)
        T = self.task.time
        out = [np.zeros(t.shape + (len(self.robot.prescribed),)) for _ in range(3)]
        for k, name in enumerate(self.robot.prescribed):
            spec = self.task.prescribed[name]
            s, sd, sdd = rest_to_rest(t / T, spec.profile)
            delta = spec.goal - spec.start
            out[0][..., k], out[1][..., k] = spec.start + delta * s, delta * sd / T
            out[2][..., k] = delta * sdd / T**2
        return out

    @property
    def bounded_prescribed(self) -> list[str]:
        """Prescribed joints whose torque-speed line is enforced: every one with an actuator, unless
        the task says ``bounded: false``."""
        r = self.robot
        return [n for n in r.prescribed if n in r.actuators and n not in self.task.unbounded]

    @property
    def bounded(self) -> list[str]:
        """Every joint whose torque-speed line is enforced: the planned, then the bounded prescribed."""
        return self.robot.planned + self.bounded_prescribed

    @property
    def top_speeds(self) -> dict[str, float]:
        """``name: velocity limit`` of the planned joints whose speed the task bounds (``velocity_limits``:
        those whose URDF gives a limit), in planned order; empty otherwise."""
        r = self.robot
        return {n: r.speeds[n] for n in r.planned if n in r.speeds} if self.task.velocity_limits else {}

    @property
    def payload_bound(self) -> float:
        """The final constraint of section 4: m_L at most the static capacity at both ends."""
        return min(c.kg for c in self.capacity.values())

    def describe(self) -> dict:
        """The resolved problem as plain data (``result.json['problem']``), enough to re-solve it."""
        r, task = self.robot, self.task
        value = lambda q, n: float(joint_values(r, q, n))
        return {
            "model": str(Path(r.model_path).resolve()),
            "xacro_args": task.xacro_args,
            "payload_frame": r.payload_frame,
            "time_s": task.time,
            "knots": self.m,
            "transcription": task.transcription,
            "planned": r.planned,
            "prescribed": {n: {"start": task.prescribed[n].start, "goal": task.prescribed[n].goal,
                               "profile": task.prescribed[n].profile} for n in r.prescribed},
            "locked": r.locked,
            "q_start": {n: value(self.q_start, n) for n in r.planned + r.prescribed},
            "q_goal": {n: value(self.q_goal, n) for n in r.planned + r.prescribed},
            # joints an end holds besides its pose (a Cartesian end that also lists joints)
            "held_at_ends": {where: sorted(end.joints) for where, end in (("start", task.start), ("goal", task.goal))
                             if end.position is not None and end.joints},
            "actuators": {**{n: {"K1": a.K1, "K2": a.K2, **({"bounded": False} if n in task.unbounded else {})}
                             for n, a in r.actuators.items()},
                          # the held joints' motors (dlcc.held), and those a brake holds
                          **{n: {"K1": a.K1, "K2": 0.0} for n, a in r.held_lines.items()},
                          **{n: {"bounded": False} for n in task.unbounded if n in r.locked}},
            "limits": {n: list(v) for n, v in r.limits.items()},
            **({"velocity_limits": self.top_speeds} if task.velocity_limits else {}),
            "gravity": self.dynamics.gravity.tolist(),
            "tolerances": vars(task.tolerances),
            "weights": {"W": task.end_weight, "defect": task.defect_weight},
            "base": {**(r.drive.describe() if r.drive is not None else {"kind": r.base_kind}),
                     **({"tipover": task.base.tipover.describe(), **self.support.describe()}
                        if self.support is not None else {})},
        }


def static_lines(dyn: Dynamics, q, names):
    """The torques holding ``q`` at rest, ``g0 + m_L gL``, of the joints ``names`` and then of the held
    joints whose motors are bounded (:mod:`dlcc.held`), with their stall torques: (names, g0, gL, K1)."""
    robot = dyn.robot
    g0, gL = dyn.static_torques(q)
    idx = [robot.v_index(n) for n in names]
    names, g0, gL, K1 = list(names), g0[idx], gL[idx], robot.K1(names)
    if dyn.held is not None:
        h0, hL = dyn.held.static(q)
        names += dyn.held.names
        g0, gL, K1 = np.r_[g0, h0], np.r_[gL, hL], np.r_[K1, dyn.held.K1]
    return names, g0, gL, K1


def static_capacity(dyn: Dynamics, q, names) -> StaticCapacity:
    """Largest payload held at rest at ``q`` by the joints ``names`` and the held joints whose motors
    are bounded (closed form; inf if unloaded)."""
    names, g0, gL, K1 = static_lines(dyn, q, names)
    lo, hi = payload_interval(g0[None], gL[None], -K1[None], K1[None])
    # the deciding joint: the one with the least margin at the capacity (or at no payload)
    at = hi if lo <= hi and np.isfinite(hi) else 0.0
    margin = K1 - np.abs(g0 + at * gL)
    k = int(np.argmin(margin))
    kg = hi if lo <= hi else -1.0
    return StaticCapacity(float(kg), names[k], float(g0[k]), float(K1[k]))


PHASE_INTERVALS = 3  # knot intervals a turn or drive of a differential drive's guess lasts at least
MOTION_PRICE = 1e-3  # kg per rad (or m) of joint motion in the search for the strongest configuration


def strongest_configuration(dyn: Dynamics, q: np.ndarray, target: PoseTarget, names: list[str],
                            iterations: int = 100, enough: float = np.inf):
    """The configuration on a free end's pose with the largest static capacity, from ``q``, or the
    first one found that holds ``enough`` [kg] (what a fixed other end holds: more would only move
    the joints away from the guess, e.g. a light wrist to its limits).

    Sequential LP on the end alone: maximize m_L subject to the linearized pose, the linearized
    holding torques ``|g + dg/dq dq + gL dm| <= K1`` and the joint limits, within a trust region;
    each step is projected back onto the pose and kept if its capacity (closed form) is larger.
    ``names`` are the bounded joints (planned first, in velocity order of the planned ones).
    """
    from scipy.optimize import linprog  # here: slow to import, used only for free ends

    robot = dyn.robot
    n, vp = robot.n, robot.vp
    vb = np.array([robot.v_index(j) for j in names], dtype=int)
    ix = np.ix_(vb, vp)
    K1 = robot.K1(names)
    values = lambda q: np.array([float(joint_values(robot, q, name)) for name in robot.planned])
    lo = np.array([robot.limits.get(name, (-np.inf, np.inf))[0] for name in robot.planned])
    hi = np.array([robot.limits.get(name, (-np.inf, np.inf))[1] for name in robot.planned])
    best = static_capacity(dyn, q, names).kg
    if not np.isfinite(best) or best >= enough:
        return q
    radius = 0.2
    for _ in range(iterations):
        m = max(best, 0.0)
        r, G = target.residual_and_jacobian(robot, q)
        g0, gL = dyn.static_torques(q)
        dyn.set_payload(m)
        dg = pin.computeGeneralizedGravityDerivatives(dyn.model, dyn.data, q)[ix]
        g = (g0 + m * gL)[vb]
        block = np.hstack([dg, gL[vb, None]])
        x = values(q)
        # Variables (dq, dm, t) with t >= |dq|: the joints the capacity does not depend on are priced
        # at MOTION_PRICE kg per rad or m, so they stay where they are instead of roaming the region.
        bounds = [(max(-radius, a - b), min(radius, c - b)) for a, b, c in zip(lo, x, hi)] + [(None, None)] \
            + [(0.0, None)] * n
        eye, zero_t, zero_m = np.eye(n), np.zeros((len(block), n)), np.zeros((n, 1))
        A_ub = np.vstack([np.hstack([block, zero_t]), np.hstack([-block, zero_t]),
                          np.hstack([eye, zero_m, -eye]), np.hstack([-eye, zero_m, -eye])])
        b_ub = np.r_[K1 - g, K1 + g, np.zeros(2 * n)]
        A_eq = np.hstack([G[:, vp], np.zeros((len(r), 1 + n))])
        lp = linprog(np.r_[np.zeros(n), -1.0, np.full(n, MOTION_PRICE)], A_ub=A_ub, b_ub=b_ub, A_eq=A_eq,
                     b_eq=-r, bounds=bounds, method="highs")
        if lp.status != 0:
            break
        step = np.zeros(robot.model.nv)
        step[vp] = lp.x[:n]
        trial, miss = pose_ik(robot, pin.integrate(robot.model, q, step), target, iterations=50)
        kg = static_capacity(dyn, trial, names).kg if miss < 1e-9 else -np.inf
        if kg > best + 1e-6:
            q, best = trial, kg
            radius = min(2 * radius, 0.5)
            if best >= enough:
                break
        else:
            radius *= 0.5
            if radius < 1e-3:
                break
    return q


def resolve(robot: Robot, task: Task) -> Problem:
    """Endpoints by IK, prescribed profiles at the knots, static capacities."""
    if robot.drive is not None:
        from .wheeled import WheeledDynamics

        dyn = WheeledDynamics(robot)
    else:
        dyn = Dynamics(robot)
    starts = {n: task.prescribed[n].start for n in robot.prescribed}
    goals = {n: task.prescribed[n].goal for n in robot.prescribed}
    q_start = solve_endpoint(robot, task.start, starts, "start")
    q_goal = solve_endpoint(robot, task.goal, goals, "goal")
    targets = {where: PoseTarget(end.position, end.orientation, end.joints) if is_free(robot, end) else None
               for where, end in (("start", task.start), ("goal", task.goal))}
    t = np.linspace(0.0, task.time, task.knots + 1)
    problem = Problem(robot, task, dyn, q_start, q_goal, t, None, None, None)
    # A free end's guess: the configuration on its pose that holds the most at rest, or as much as
    # a fixed other end.
    held = lambda where, q: static_capacity(dyn, q, problem.bounded).kg if targets[where] is None else np.inf
    if targets["start"] is not None:
        problem.q_start = q_start = strongest_configuration(dyn, q_start, targets["start"], problem.bounded,
                                                            enough=held("goal", q_goal))
    if targets["goal"] is not None:
        problem.q_goal = q_goal = strongest_configuration(dyn, q_goal, targets["goal"], problem.bounded,
                                                          enough=held("start", q_start))
    pq, pv, pa = problem.prescribed_motion(t)
    problem.profile_q, problem.profile_v, problem.profile_a = pq, pv, pa
    problem.targets = targets
    if task.base is not None and task.base.tipover is not None:
        from .tipover import support_polygon

        problem.support = support_polygon(robot, task.base.tipover)
    problem.capacity = end_capacities(problem)
    return problem


def end_capacities(problem: Problem) -> dict[str, StaticCapacity]:
    """The static capacity at the start and at the goal: what the bounded joints hold at rest there, and with
    tip-over what keeps the robot standing there (:func:`dlcc.tipover.rest_capacity`; TIPOVER then decides it,
    with the bare centre of mass's margin and the one asked [m] in place of a torque and K1)."""
    out = {}
    for where, q in (("start", problem.q_start), ("goal", problem.q_goal)):
        out[where] = held = static_capacity(problem.dynamics, q, problem.bounded)
        if problem.support is not None:
            from .tipover import rest_capacity

            kg, inside = rest_capacity(problem.dynamics, q, problem.support)
            if held.feasible and kg < held.kg:
                out[where] = StaticCapacity(kg, TIPOVER, inside, problem.support.margin)
    return out


def short_way_note(robot: Robot, task: Task) -> str:
    """One line on the end values of continuous planned joints beyond (-pi, pi]: the configuration holds
    the angle, so the motion reaches it the short way round; '' if there are none."""
    wrapped = []
    for where, end in (("start", task.start), ("goal", task.goal)):
        for n, v in end.joints.items():
            j = robot.model.joints[robot.joint_id(n)]
            angle = float(np.arctan2(np.sin(v), np.cos(v)))
            if j.nq == 2 and j.nv == 1 and abs(angle - v) > 1e-9:
                wrapped.append(f"{n}'s {where} value {v:g} rad is the same angle as {angle:.4g} rad")
    if not wrapped:
        return ""
    return f"continuous joint{'s' * (len(wrapped) > 1)}: " + "; ".join(wrapped) + ", reached the short way"


def choose_ends(problem: Problem, q_start: np.ndarray, q_goal: np.ndarray) -> None:
    """Make the configurations the optimizer chose at free ends the problem's endpoints, with the
    static capacities there."""
    problem.q_start, problem.q_goal = np.array(q_start), np.array(q_goal)
    problem.capacity = end_capacities(problem)


@dataclass
class InitialGuess:
    """The rest-to-rest joint-space guess, and the payload it allows (the paper's initial value)."""

    trajectory: Trajectory
    payload: float                  # largest payload the guess carries within the bounds (0 if none)
    violation: dict | None          # worst excess of the bounds with no payload, if any
    accelerations: np.ndarray       # (m+1, nv) of the guess


def quintic_guess(problem: Problem) -> InitialGuess:
    """Quintic rest-to-rest motion in joint space between the endpoints (prescribed on profile).

    Its torques come from inverse dynamics; the largest payload the motion allows follows in
    closed form because the torque is affine in m_L (eq 10). The torques handed to the ILP are
    clipped into the torque-speed bounds: the virtual control absorbs what that breaks.
    """
    robot, T = problem.robot, problem.task.time
    model = robot.model
    s, sd, sdd = rest_to_rest(problem.t / T, "quintic")
    delta = pin.difference(model, problem.q_start, problem.q_goal)
    Q = np.array([pin.interpolate(model, problem.q_start, problem.q_goal, si) for si in s])
    V = np.outer(sd / T, delta)
    A = np.outer(sdd / T**2, delta)
    for k, n in enumerate(robot.prescribed):
        set_joint(robot, Q, n, problem.profile_q[:, k])
        V[:, robot.vr[k]] = problem.profile_v[:, k]
        A[:, robot.vr[k]] = problem.profile_a[:, k]
    if robot.drive is not None:  # the base turns towards the goal, drives, turns: it rolls all along
        from .base import turn_drive_turn

        Q[:, :3], V[:, :3], A[:, :3] = turn_drive_turn(problem.t, T, problem.q_start[:3], problem.q_goal[:3],
                                                       robot.drive.track, least=PHASE_INTERVALS * problem.h)
    return guess_from_motion(problem, Q, V, A)


def cartesian_line_guess(problem: Problem) -> InitialGuess:
    """The paper's initial trajectory: the payload frame on a straight line with rest-to-rest
    (quintic) timing, mapped to the joints through J_a (eq 8-9), prescribed joints on profile."""
    from .errors import InputError
    from .kinematics import AXES, augmented_jacobian, newton_ik

    robot, task, T = problem.robot, problem.task, problem.task.time
    if any(t is not None for t in problem.targets.values()):
        raise InputError("initial_guess cartesian_line maps a straight line through a square J_a (eq 8-9), but "
                         "this task leaves an end configuration free (redundant joints or an orientation); "
                         "use initial_guess joint_quintic.")
    if any(end.joints and end.position is not None for end in (task.start, task.goal)):
        raise InputError("initial_guess cartesian_line moves every planned joint along the line, but an end of this "
                         "task holds some joints; use initial_guess joint_quintic.")
    if task.start.position is None or task.goal.position is None or \
            list(task.start.position) != list(task.goal.position):
        raise InputError("initial_guess cartesian_line needs Cartesian start and goal positions on the same "
                         "axes; use joint_quintic for joint-space endpoints.")
    axes = list(task.start.position)
    p0 = np.array([task.start.position[a] for a in axes])
    p1 = np.array([task.goal.position[a] for a in axes])
    s, sd, sdd = rest_to_rest(problem.t / T, "quintic")
    model, data = robot.model, robot.model.createData()
    rows = [AXES.index(a) for a in axes]
    Q, V, A = [], [], []
    q = problem.q_start.copy()
    for j in range(len(problem.t)):  # one IK per knot, warm-started: a one-off, not an ILP step
        for k, n in enumerate(robot.prescribed):
            set_joint(robot, q, n, problem.profile_q[j, k])
        q, miss = newton_ik(robot, q, axes, p0 + (p1 - p0) * s[j])
        if miss > 1e-9:
            raise InputError(f"the straight line from start to goal leaves the workspace at t = "
                             f"{problem.t[j]:.3f} s ({miss:.3g} m off); use initial_guess joint_quintic.")
        Ja = augmented_jacobian(robot, q, axes)
        v = np.linalg.solve(Ja, np.r_[(p1 - p0) * sd[j] / T, problem.profile_v[j]])       # eq 8
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        drift = pin.getFrameClassicalAcceleration(model, data, robot.payload_frame_id,
                                                  pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).linear[rows]
        a = np.linalg.solve(Ja, np.r_[(p1 - p0) * sdd[j] / T**2 - drift, problem.profile_a[j]])
        Q.append(q.copy()), V.append(v), A.append(a)
    return guess_from_motion(problem, np.array(Q), np.array(V), np.array(A))


def initial_guess(problem: Problem) -> InitialGuess:
    """The initial trajectory the task asks for."""
    if problem.task.initial_guess == "cartesian_line":
        return cartesian_line_guess(problem)
    return quintic_guess(problem)


def guess_from_motion(problem: Problem, Q, V, A) -> InitialGuess:
    """A motion's inverse-dynamics torques and the largest payload it allows (closed form)."""
    robot, dyn = problem.robot, problem.dynamics
    n, names = robot.n, problem.bounded  # the planned joints first, then the bounded prescribed
    vb = np.array([robot.v_index(j) for j in names], dtype=int)
    tau0 = dyn.inputs(Q, V, A, 0.0)[0][:, vb]
    if robot.drive is not None:  # the wheels' torques are affine in the payload too
        tauL = dyn.inputs(Q, V, A, 1.0)[0][:, vb] - tau0
    else:
        tauL = np.array([dyn.payload_torque(Q[j], V[j], A[j]) for j in range(len(Q))])[:, vb]
    K1, K2 = robot.K1(names), robot.K2(names)
    speed = dyn.slot_speeds(Q, V)[:, vb]
    lower, upper = -K1 - K2 * speed, K1 - K2 * speed
    lo, hi = payload_interval(tau0, tauL, lower, upper)
    hi = min(hi, problem.payload_bound)
    if hi == np.inf:  # (-inf: no payload works, an answer for the iteration to repair)
        raise unbounded_payload(problem)
    payload, violation = (hi, None) if lo <= hi else (0.0, None)
    excess, k, i = bound_violation(tau0, lower, upper)
    if lo > hi and excess > 0:
        violation = {"joint": robot.label(names[i]), "time_s": float(problem.t[k]), "excess": excess,
                     "torque": float(tau0[k, i]), "speed": float(speed[k, i]),
                     "above": bool(tau0[k, i] > upper[k, i]),
                     "bound": float(upper[k, i] if tau0[k, i] > upper[k, i] else lower[k, i])}
    tau = tau0[:, :n] + payload * tauL[:, :n]
    # At every knot (Euler's ILP drops the last); a prescribed joint has no torque to clip: the
    # LP's relaxation of its line absorbs what the guess breaks.
    tau = np.clip(tau, lower[:, :n], upper[:, :n])
    return InitialGuess(Trajectory(Q, V, tau, payload), payload, violation, A)


def unbounded_payload(problem: Problem):
    """The error for a payload no bounded joint carries (its capacity would be infinite)."""
    from .errors import InputError

    robot = problem.robot
    model = robot.model
    chain = [model.names[i] for i in model.supports[model.frames[robot.payload_frame_id].parentJoint][1:]]
    hangs = (f"it hangs from {', '.join(chain)}" if chain else "it hangs from no moving joint")
    return InputError(
        f'no torque-bounded joint limits the payload at "{robot.payload_frame}": the static capacity is '
        f"unbounded at the start and at the goal, and along the initial guess the payload adds no torque to "
        f"the planned joints ({', '.join(robot.planned)}), the only ones with torque-speed lines; {hangs}. "
        "Plan the joints the payload frame hangs from, or choose a payload frame they carry.")


def task_from_description(desc: dict) -> Task:
    """The task a ``result.json['problem']`` describes, with joint-space endpoints (no IK needed)."""
    from .task import parse_task

    planned = desc["planned"]
    raw = {
        "xacro_args": desc.get("xacro_args") or {},
        "payload_frame": desc["payload_frame"],
        "time": desc["time_s"],
        "knots": desc["knots"],
        "joints": {"planned": planned, "prescribed": desc.get("prescribed") or {},
                   "locked": desc.get("locked") or {}},
        "start": {"joints": {n: desc["q_start"][n] for n in planned}},
        "goal": {"joints": {n: desc["q_goal"][n] for n in planned}},
        "actuators": desc.get("actuators") or {},
        "limits": desc.get("limits") or {},
        "transcription": desc.get("transcription", "rk4"),
        **({"velocity_limits": True} if desc.get("velocity_limits") is not None else {}),
    }
    if desc.get("base", {}).get("kind", "fixed") != "fixed":
        raw["base"] = {k: v for k, v in desc["base"].items() if k not in ("support_polygon", "floor_z_m")}
        wheels = desc["base"].get("wheels") or ()  # they drive the base: held by the drive, not locked
        raw["joints"]["locked"] = {n: v for n, v in raw["joints"]["locked"].items() if n not in wheels}
    return parse_task(raw, "result.json problem")
