"""Verification of a result: does the returned motion really carry its payload?

Checks that do not trust the transcription the LP used:

1. Re-simulation: the returned torque profile (held over each interval for Euler, linear between
   knots otherwise) drives the robot with its payload, integrated by scipy's DOP853 at tight
   tolerances over Pinocchio's dynamics, the prescribed joints on their profiles: open loop from
   the start state (final position and velocity error per joint and of the payload frame), and
   interval by interval from the returned knots (how far each interval's flow lands from the
   next knot).
2. Torque-speed lines and joint limits along the motion the torques produce (the per-interval
   flow, sampled between the knots): the torque it needs by inverse dynamics against
   ``|tau + K2*qd| <= K1`` (eq 36-37) at every joint whose line is enforced (the planned ones
   and the bounded prescribed ones) and the limits (eq 29). The same check on the knots joined
   by cubic Hermite splines is reported beside it.
"""

from __future__ import annotations

from bisect import bisect_right

import numpy as np
import pinocchio as pin

from .kinematics import payload_position
from .problem import Problem, resolve, static_lines, task_from_description
from .result import Result
from .robot import load_robot, value_writer

SAMPLES = 16  # evaluation points per interval for the torque check (at 8, an xArm7 on a rail showed 0.0% of K1
#                on its joint6 where 20 show 0.094%, and an SO-100 0.028% on its elbow against 0.064%)
RTOL = ATOL = 1e-10  # re-simulation tolerances
TORQUE_TOLERANCE = 0.5     # % of K1 a torque may leave its torque-speed line along the motion
LIMIT_TOLERANCE = 1e-4     # m or rad past a joint limit (0.1 mm, 0.006 degrees)
DRIFT_TOLERANCE = 1e-3       # m or rad: the intervals' misses of the next knot, summed over the motion
DRIFT_RATE_TOLERANCE = 1e-2  # m/s or rad/s, the same for the velocities
UNSTABLE_GROWTH = 1e3        # open-loop error growth over the motion beyond which the arm is called unstable
# m or rad: an open-loop run that leaves the returned motion by more at a knot is not followed further
# (TIAGo's, whose errors grow 1e75-fold, took 2e5 evaluations and 27 s to end 1100 rad off)
OPEN_LOOP_DEPARTURE = 1.0
SLIP_TOLERANCE = 1e-6        # m/s: a wheel's contact point sliding across or along its heading
ZMP_TOLERANCE = 1e-3         # m: how far the ZMP may come closer to the support polygon's edge than the margin


def problem_of(result: Result) -> Problem:
    """Rebuild the solved problem from ``result.problem`` (joint-space endpoints, no IK)."""
    desc = result.problem
    task = task_from_description(desc)
    return resolve(load_robot(desc["model"], task), task)


class _Motion:
    """Configuration and rates of all moving joints at any time, planned part given."""

    def __init__(self, problem: Problem):
        self.p = problem
        self.robot = problem.robot
        self.prescribed = problem.prescribed_motion
        self._writers = [value_writer(self.robot.model, n) for n in self.robot.prescribed]

    def configuration(self, delta_p, qr):
        """Full configuration: planned joints moved by ``delta_p`` from the start, prescribed at ``qr``."""
        model, robot = self.robot.model, self.robot
        step = np.zeros(model.nv)
        step[robot.vp] = delta_p
        q = pin.integrate(model, self.p.q_start, step)
        for write, value in zip(self._writers, qr):
            write(q, value)
        return q

    def sampled(self, s, q_p, v_p, a_p):
        """Configurations, rates and accelerations (len(s), nq or nv) of all moving joints at times
        ``s``, the planned joints' values given there, the prescribed ones on their profile."""
        robot = self.robot
        qr, vr, ar = self.prescribed(s)
        Q = np.array([self.configuration(q_p[k] - q_p[0], qr[k]) for k in range(len(s))])
        V, A = np.zeros((len(s), robot.model.nv)), np.zeros((len(s), robot.model.nv))
        V[:, robot.vp], V[:, robot.vr], A[:, robot.vp], A[:, robot.vr] = v_p, vr, a_p, ar
        return Q, V, A


def _held(result: Result) -> bool:
    """Whether the result's torques are held over each interval (Euler's) rather than linear."""
    return result.problem.get("transcription", "euler") == "euler"


def _torque_function(result: Result, problem: Problem):
    """The returned planned torques at any time (scalar or array): held over each interval for
    Euler, linear between the knots otherwise."""
    t = np.asarray(result.trajectory["time"], float)
    robot, tr = problem.robot, result.trajectory
    # the torque slots: on a differential drive the wheels' in those of base_x and base_y, base_yaw's unused
    tau = np.column_stack([np.zeros(len(t)) if robot.drive is not None and n == "base_yaw" else
                           tr[f"tau_{robot.label(n)}"] for n in robot.planned]).astype(float)
    last = len(t) - 2
    if _held(result):
        return lambda s: tau[np.minimum(np.searchsorted(t, s, side="right") - 1, last)]
    slope = (tau[1:] - tau[:-1]) / (t[1:] - t[:-1])[:, None]
    knots, first, end = t.tolist(), float(t[0]), float(t[-1])  # the one-time path's, as Python floats

    def linear(s):  # np.interp of each column, to the bit, for all columns at once
        if isinstance(s, float):  # one time (a Python or NumPy float): the integrator's every evaluation
            if s >= end or s < first:
                return tau[-1] if s >= end else tau[0]
            j = bisect_right(knots, s) - 1  # np.searchsorted(t, s, side="right") - 1, without its overhead
            return slope[j] * (s - knots[j]) + tau[j]
        if np.ndim(s) == 0:
            return linear(float(s))
        j = np.clip(np.searchsorted(t, s, side="right") - 1, 0, last)
        value = slope[j] * (s - t[j])[:, None] + tau[j]
        value[s >= t[-1]], value[s < t[0]] = tau[-1], tau[0]
        return value

    return linear


class _Rates:
    """The integrator's right-hand side: planned ``(qd, qdd)`` at time ``s`` and planned state
    ``y = (q_p - q_p(0), qd_p)``, prescribed joints on their profile, the returned torques
    applied. One state per call (the accelerations as :meth:`Dynamics.accelerations` computes
    them, without its batching), or a batch of states through :meth:`many`."""

    def __init__(self, result: Result, problem: Problem):
        robot = problem.robot
        self.motion, self.dyn = _Motion(problem), problem.dynamics
        self.torque = _torque_function(result, problem)
        self.mass = float(result.payload_kg)
        self.n, self.vp, self.vr, self.nv = robot.n, robot.vp, robot.vr, robot.model.nv
        self.ix = np.ix_(self.vp, self.vp)
        self.wheeled = robot.drive is not None

    def __call__(self, s, y):
        n, dyn = self.n, self.dyn
        qr, vr, ar = self.motion.prescribed(s)
        q = self.motion.configuration(y[:n], qr)
        v, a0 = np.zeros(self.nv), np.zeros(self.nv)
        v[self.vp], v[self.vr], a0[self.vr] = y[n:], vr, ar
        if self.wheeled:  # the rolling constraint held by its multiplier (dlcc.wheeled)
            a = dyn.accelerations(q[None], v[None], self.torque(s)[None], a0[None, self.vr], self.mass)[0]
            return np.concatenate((y[n:], a))
        dyn.set_payload(self.mass)
        M = pin.crba(dyn.model, dyn.data, q)[self.ix]
        bias = pin.rnea(dyn.model, dyn.data, q, v, a0)[self.vp]
        return np.concatenate((y[n:], np.linalg.solve(M, self.torque(s) - bias)))

    def many(self, s, Y, torques=None):
        """Rates at times ``s`` (N,) and states ``Y`` (N, 2n), as rows of :meth:`__call__`; with
        ``torques`` (N, n) in place of the returned torques at ``s``."""
        n = self.n
        qr, vr, ar = self.motion.prescribed(s)
        Q = np.array([self.motion.configuration(y[:n], r) for y, r in zip(Y, qr)])
        V = np.zeros((len(s), self.nv))
        V[:, self.vp], V[:, self.vr] = Y[:, n:], vr
        tau = self.torque(s) if torques is None else torques
        return np.hstack([Y[:, n:], self.dyn.accelerations(Q, V, tau, ar, self.mass)])


def _planned_positions(result: Result, problem: Problem) -> np.ndarray:
    """The planned joints' positions at the knots, shape (m+1, n); continuous joints' angles (written
    in [-pi, pi]) unwrapped, so a joint that turns past pi does not jump by 2 pi between two knots."""
    robot, tr = problem.robot, result.trajectory
    columns = []
    for n in robot.planned:
        q = np.asarray(tr[f"q_{n}"], float)
        j = robot.model.joints[robot.joint_id(n)]
        columns.append(np.unwrap(q) if j.nq == 2 and j.nv == 1 else q)
    return np.column_stack(columns)


def _planned_state(result: Result, problem: Problem):
    """The returned trajectory's planned (q - q_start, qd) at the knots, shape (m+1, 2n)."""
    tr, robot = result.trajectory, problem.robot
    q = _planned_positions(result, problem)
    v = np.column_stack([tr[f"qd_{n}"] for n in robot.planned])
    return np.hstack([q - q[0], v])


def resimulate(result: Result, problem: Problem) -> dict:
    """Integrate the returned torques: open loop from the start, and interval by interval.

    Open loop answers "does the motion reach the goal?"; on an unstable arm its error grows like
    ``exp(lambda_max * T)``, so the per-interval check (each interval started from the returned
    knot state) measures the transcription's own accuracy.
    """
    from scipy.integrate import solve_ivp  # here: SciPy's integrators take a while to import

    robot = problem.robot
    motion = _Motion(problem)
    rhs = _Rates(result, problem)
    n = robot.n
    mass = float(result.payload_kg)

    t = problem.t
    X = _planned_state(result, problem)
    # Open loop, interval by interval: the torques' slope (or, for Euler, the torques) jump at the
    # knots, and one run across them costs the integrator eight times the evaluations. It stops at a
    # knot where it has left the returned motion by more than OPEN_LOOP_DEPARTURE.
    y, evaluations, stop = np.zeros(2 * n), 0, len(t) - 1
    for j, span in enumerate(zip(t[:-1], t[1:]), start=1):
        sol = solve_ivp(rhs, span, y, method="DOP853", rtol=RTOL, atol=ATOL)
        y, evaluations = sol.y[:, -1], evaluations + sol.nfev
        if j < stop and np.abs(y[:n] - X[j, :n]).max() > OPEN_LOOP_DEPARTURE:
            stop = j
            break
    local, times, states = _from_the_knots(result, problem, rhs, X)
    rates = rhs.many(times, states)
    q_p = states[:, :n] + _start(result, problem)
    sampled = motion.sampled(times, q_p, states[:, n:], rates[:, n:])
    flown = _bounds_check(problem, mass, times, q_p, *sampled)
    qr = motion.prescribed(t[stop])[0]
    q_end = motion.configuration(y[:n], qr)
    at_goal = stop == len(t) - 1
    target = problem.q_goal if at_goal else motion.configuration(X[stop, :n], qr)  # the goal, or the knot left
    dq = pin.difference(robot.model, target, q_end)[robot.vp]
    dv = y[n:] if at_goal else y[n:] - X[stop, n:]
    ee = payload_position(robot, q_end) - payload_position(robot, target)
    growth = _open_loop_growth(result, problem)
    drift = interval_drift(local, n)
    ends = [motion.configuration(X[k, :n], motion.prescribed(t[k])[0]) for k in (0, -1)]
    flown["end_hold_violation"] = _ends_check(problem, mass, ends)
    if robot.drive is not None:
        flown.update(_rolling_check(problem, times, *sampled[:2]))
    if problem.support is not None:
        flown.update(_tipover_check(problem, mass, times, *sampled, ends))
    return {
        "integrator": f"DOP853 rtol={RTOL:g} atol={ATOL:g}; open loop (until it leaves the returned motion "
                      f"by {OPEN_LOOP_DEPARTURE:g} m or rad at a knot), and every interval at once from its knot",
        "function_evaluations": int(evaluations),
        "open_loop_stopped_at_s": None if at_goal else float(t[stop]),
        "final_position_error": dict(zip(robot.planned, dq.tolist())),
        "final_velocity_error": dict(zip(robot.planned, dv.tolist())),
        "max_position_error": float(np.abs(dq).max()),
        "max_velocity_error": float(np.abs(dv).max()),
        "payload_position_error_m": float(np.linalg.norm(ee)),
        "interval_position_error": float(np.abs(local[:, :n]).max()),
        "interval_velocity_error": float(np.abs(local[:, n:]).max()),
        "interval_position_drift": drift[0],
        "interval_velocity_drift": drift[1],
        "open_loop_rate_per_s": growth,
        "open_loop_growth": float(np.exp(growth * problem.task.time)),
        "samples_per_interval": SAMPLES,
        **flown,
    }


def interval_drift(misses: np.ndarray, n: int) -> tuple[float, float]:
    """The intervals' misses of the next knot (m, 2n) summed over the motion, each interval's largest
    over the joints: (positions, velocities), the figures DRIFT_TOLERANCE and DRIFT_RATE_TOLERANCE bound."""
    misses = np.abs(misses)
    return float(misses[:, :n].max(axis=1).sum()), float(misses[:, n:].max(axis=1).sum())


def _from_the_knots(result: Result, problem: Problem, rhs: _Rates, X: np.ndarray):
    """Every interval integrated at once from its returned knot state, the motion the torques
    produce: one DOP853 run in the interval's own time ``sigma`` in [0, 1] (each interval its own
    torques, held or linear), the intervals' states side by side.

    Returns:
        The end-of-interval misses (m, 2n), and the sample times and states of the torque check
        (``SAMPLES`` per interval, then the last knot).
    """
    from scipy.integrate import solve_ivp

    t = problem.t
    m, width = len(t) - 1, X.shape[1]
    h = np.diff(t)
    tau = np.asarray(rhs.torque(t), float)
    tau0, tau1 = tau[:-1], (tau[:-1] if _held(result) else tau[1:])

    def rates(sigma, flat):
        Y = flat.reshape(m, width)
        return (rhs.many(t[:-1] + sigma * h, Y, tau0 + sigma * (tau1 - tau0)) * h[:, None]).ravel()

    sol = solve_ivp(rates, (0.0, 1.0), X[:-1].ravel(), method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
    local = sol.y[:, -1].reshape(m, width) - X[1:]
    sigma = np.arange(SAMPLES) / SAMPLES
    sampled = sol.sol(sigma).reshape(m, width, SAMPLES)           # (interval, state, sample)
    times = np.concatenate([(t[:-1, None] + h[:, None] * sigma).ravel(), t[-1:]])
    states = np.vstack([np.swapaxes(sampled, 1, 2).reshape(m * SAMPLES, width), X[-1:]])
    return local, times, states


def _ends_check(problem: Problem, mass: float, ends) -> dict:
    """The final constraint of section 4 on the returned ends: the torque that holds each end
    configuration at rest with the payload, against the stall torques of the bounded and held joints."""
    worst = {"percent_of_K1": 0.0, "joint": None, "where": None}
    for where, q in zip(("start", "goal"), ends):
        names, g0, gL, K1 = static_lines(problem.dynamics, q, problem.bounded)
        over = (np.abs(g0 + mass * gL) - K1) / K1 * 100
        i = int(np.argmax(over))
        if over[i] > worst["percent_of_K1"]:
            worst = {"percent_of_K1": float(over[i]), "joint": problem.robot.label(names[i]), "where": where}
    return worst


def _rolling_check(problem: Problem, s, Q, V) -> dict:
    """Slip and rolling error of the wheels along a sampled motion (:func:`dlcc.base.contact_velocities`)."""
    from .base import contact_velocities

    robot = problem.robot
    c = contact_velocities(robot, Q, V)
    slip, roll = np.abs(c["slip_m_s"]), np.abs(c["rolling_m_s"])
    k, w = np.unravel_index(np.argmax(slip), slip.shape)
    return {"slip_velocity": {"max_m_s": float(slip.max()), "wheel": robot.drive.wheels[w], "time_s": float(s[k])},
            "rolling_error": {"max_m_s": float(roll.max()),
                              "wheel": robot.drive.wheels[int(np.unravel_index(np.argmax(roll), roll.shape)[1])]},
            "axle_lateral_velocity_max_m_s": float(np.abs(robot.drive.slip(Q, V)).max())}


def _tipover_check(problem: Problem, mass: float, s, Q, V, A, ends) -> dict:
    """The ZMP's margin in the support polygon along a sampled motion (:mod:`dlcc.tipover`), and standing at rest
    at the returned ``ends`` (their configurations)."""
    from .tipover import zmp

    support = problem.support
    P = zmp(problem.dynamics, Q, V, A, mass, support.z)
    margin = support.margins(P)
    k = int(np.argmin(margin))
    # once the motion has ended the robot stands at its goal with the payload (and stood so at its start): at rest
    # the ZMP is the centre of mass's projection, whatever the last knot's acceleration
    still = np.zeros((2, A.shape[1]))
    rest = support.margins(zmp(problem.dynamics, np.array(ends), still, still, mass, support.z))
    e = int(np.argmin(rest))
    return {"zmp_margin": {"min_m": float(margin[k]), "time_s": float(s[k]), "zmp_m": P[k].tolist(),
                           "required_m": support.margin},
            "zmp_rest_margin": {"min_m": float(rest[e]), "where": ("start", "goal")[e], "required_m": support.margin}}


def _open_loop_growth(result: Result, problem: Problem) -> float:
    """Largest real eigenvalue [1/s] of the linearized dynamics along the returned motion."""
    robot, tr = problem.robot, result.trajectory
    K = len(problem.t) - 1
    motion = _Motion(problem)
    Q = np.array([motion.configuration(x[:robot.n], qr) for x, qr in zip(_planned_state(result, problem),
                                                                       problem.profile_q)])
    V = np.zeros((K + 1, robot.model.nv))
    V[:, robot.vp] = np.column_stack([tr[f"qd_{n}"] for n in robot.planned])
    V[:, robot.vr] = problem.profile_v
    tau = _torque_function(result, problem)(problem.t)
    _, fq, fv, _, _ = problem.dynamics.linearize(Q, V, tau, problem.profile_a, float(result.payload_kg))
    n = robot.n
    A = np.zeros((K + 1, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n], A[:, n:, n:] = fq, fv
    return float(np.linalg.eigvals(A).real.max())


def _start(result: Result, problem: Problem) -> np.ndarray:
    return np.array([result.trajectory[f"q_{n}"][0] for n in problem.robot.planned])


def _bounds_check(problem: Problem, mass: float, s, q_p, Q, V, A) -> dict:
    """Inverse-dynamics torque of a sampled motion (at times ``s``; the planned joints' values ``q_p``,
    all joints' Q, V, A from :meth:`_Motion.sampled`) against the torque-speed lines (eq 36-37), and
    its positions against the joint limits (eq 29)."""
    robot, dyn = problem.robot, problem.dynamics
    names = problem.bounded  # every joint whose line the LP enforces: planned and bounded prescribed
    if robot.drive is not None:  # the wheels in the slots of base_x and base_y; base_yaw's is unused
        names = [n for n in names if n != "base_yaw"]
    vb = np.array([robot.v_index(n) for n in names], dtype=int)
    tau, vel = dyn.inputs(Q, V, A, mass)[0][:, vb], dyn.slot_speeds(Q, V)[:, vb]
    K1, K2 = robot.K1(names), robot.K2(names)
    excess = np.maximum(tau - (K1 - K2 * vel), (-K1 - K2 * vel) - tau)
    k, i = np.unravel_index(np.argmax(excess / K1), excess.shape)
    out = {"torque_violation": {"max": float(max(excess[k, i], 0.0)),
                                "percent_of_K1": float(max(excess[k, i], 0.0) / K1[i] * 100),
                                "joint": robot.label(names[i]), "time_s": float(s[k])},
           # % of K1 by which each checked joint leaves its line at worst (0 inside)
           "torque_violation_by_joint": {robot.label(n): float(max(x, 0.0))
                                         for n, x in zip(names, (excess / K1 * 100).max(axis=0))},
           "joint_limit_violation": {"max": 0.0, "joint": None, "time_s": None}}
    if problem.task.velocity_limits:  # the speeds too, where the task bounds them by the URDF's limits
        fast = list(problem.top_speeds)
        out["speed_violation"] = {"max": 0.0, "percent": 0.0, "joint": None, "time_s": None}
        if fast:
            top = np.array(list(problem.top_speeds.values()))
            over = np.abs(V[:, [robot.v_index(n) for n in fast]]) - top
            k, i = np.unravel_index(np.argmax(over / top), over.shape)
            if over[k, i] > 0:
                out["speed_violation"] = {"max": float(over[k, i]), "percent": float(over[k, i] / top[i] * 100),
                                          "joint": robot.label(fast[i]), "time_s": float(s[k])}
    if dyn.held is not None:  # the held joints' motors, still: |tau| <= K1 (dlcc.held)
        over = np.abs(dyn.held.torques(Q, V, A, mass)) - dyn.held.K1
        k, i = np.unravel_index(np.argmax(over / dyn.held.K1), over.shape)
        out["held_torque_violation"] = {"max": float(max(over[k, i], 0.0)),
                                        "percent_of_K1": float(max(over[k, i], 0.0) / dyn.held.K1[i] * 100),
                                        "joint": dyn.held.names[i], "time_s": float(s[k])}
    worst = 0.0
    for i, n in enumerate(robot.planned):
        if n in robot.limits:
            lo, hi = robot.limits[n]
            over = np.maximum(q_p[:, i] - hi, lo - q_p[:, i])
            if over.max() > worst:
                worst = float(over.max())
                out["joint_limit_violation"] = {"max": worst, "joint": n, "time_s": float(s[np.argmax(over)])}
    return out


def interpolated_check(result: Result, problem: Problem, samples: int = SAMPLES) -> dict:
    """The same check on the knots joined by cubic Hermite splines (positions and velocities)."""
    from scipy.interpolate import CubicHermiteSpline  # here: slow to import, used only here

    tr, robot = result.trajectory, problem.robot
    t = np.asarray(tr["time"])
    spline = CubicHermiteSpline(t, _planned_positions(result, problem),
                                np.column_stack([tr[f"qd_{n}"] for n in robot.planned]))
    inner = t[:-1, None] + np.diff(t)[:, None] * np.arange(samples)[None, :] / samples
    s = np.r_[inner.ravel(), t[-1]]
    q_p = spline(s)
    check = _bounds_check(problem, float(result.payload_kg), s, q_p,
                          *_Motion(problem).sampled(s, q_p, spline(s, 1), spline(s, 2)))
    return {"interpolated_torque_violation": check["torque_violation"]}


def verify(result: Result, problem: Problem | None = None) -> dict:
    """Both checks of the module docstring, as the ``verification`` entry of result.json."""
    problem = problem or problem_of(result)
    return {**resimulate(result, problem), **interpolated_check(result, problem)}


def failed_checks(v: dict) -> list[str]:
    """The checks a verification fails, one sentence each (empty: the robot can do it).

    The open-loop end error is not among them: on an open-loop unstable arm it grows like
    ``open_loop_growth`` whatever the transcription. The intervals' misses of the next knot,
    summed without that growth, say whether the returned knots are a motion the torques produce.
    """
    failed = []
    tv, jl = v["torque_violation"], v["joint_limit_violation"]
    if tv["percent_of_K1"] > TORQUE_TOLERANCE:
        failed.append(f"torque: the {tv['joint']} joint needs {tv['percent_of_K1']:.3g}% of K1 more than its "
                      f"torque-speed line allows at t = {tv['time_s']:.3f} s (tolerance {TORQUE_TOLERANCE:g}%)")
    ev = v.get("end_hold_violation")
    if ev and ev["percent_of_K1"] > TORQUE_TOLERANCE:
        failed.append(f"ends: holding the {ev['where']} at rest with the payload, the {ev['joint']} joint needs "
                      f"{ev['percent_of_K1']:.3g}% of K1 more than it gives (the final constraint; tolerance "
                      f"{TORQUE_TOLERANCE:g}%)")
    hv = v.get("held_torque_violation")
    if hv and hv["percent_of_K1"] > TORQUE_TOLERANCE:
        failed.append(f"held: the held {hv['joint']} joint needs {hv['percent_of_K1']:.3g}% of K1 more than its motor "
                      f"holds at t = {hv['time_s']:.3f} s (tolerance {TORQUE_TOLERANCE:g}%); plan or prescribe it, "
                      "or give it 'bounded: false' under actuators if a brake holds it")
    if jl["max"] > LIMIT_TOLERANCE:
        failed.append(f"limits: the {jl['joint']} joint passes its limit by {jl['max']:.3g} at t = "
                      f"{jl['time_s']:.3f} s")
    sv = v.get("speed_violation")
    if sv and sv["percent"] > TORQUE_TOLERANCE:
        failed.append(f"speed: the {sv['joint']} joint runs {sv['percent']:.3g}% faster than its velocity limit "
                      f"at t = {sv['time_s']:.3f} s (tolerance {TORQUE_TOLERANCE:g}%)")
    for key, what in (("slip_velocity", "slips sideways"), ("rolling_error", "slides along its heading")):
        if key in v and v[key]["max_m_s"] > SLIP_TOLERANCE:
            failed.append(f"wheels: the {v[key]['wheel']} contact {what} at up to {v[key]['max_m_s']:.3g} m/s "
                          f"(tolerance {SLIP_TOLERANCE:g} m/s)")
    if "zmp_margin" in v and v["zmp_margin"]["min_m"] < v["zmp_margin"]["required_m"] - ZMP_TOLERANCE:
        z = v["zmp_margin"]
        failed.append(f"tip-over: the ZMP comes within {z['min_m'] * 1e3:.2f} mm of the support polygon's edge at "
                      f"t = {z['time_s']:.3f} s (margin {z['required_m'] * 1e3:g} mm, tolerance "
                      f"{ZMP_TOLERANCE * 1e3:g} mm)")
    rest = v.get("zmp_rest_margin")
    if rest and rest["min_m"] < rest["required_m"] - ZMP_TOLERANCE:
        inside = "inside" if rest["min_m"] >= 0 else "outside"
        failed.append(f"tip-over: at rest at the {rest['where']} with its payload the robot's centre of mass lies "
                      f"{abs(rest['min_m']) * 1e3:.2f} mm {inside} the support polygon's edge (margin "
                      f"{rest['required_m'] * 1e3:g} mm, tolerance {ZMP_TOLERANCE * 1e3:g} mm)")
    drift, rate = v["interval_position_drift"], v["interval_velocity_drift"]
    if drift > DRIFT_TOLERANCE or rate > DRIFT_RATE_TOLERANCE:
        failed.append(f"dynamics: the torques do not produce the returned knots; each interval's flow misses the "
                      f"next knot, by {drift:.2g} m or rad and {rate:.2g} m/s or rad/s summed over the motion "
                      f"(tolerances {DRIFT_TOLERANCE:g} and {DRIFT_RATE_TOLERANCE:g}); use more knots (or rk4 in "
                      "place of euler or trapezoidal)")
    return failed


def excess(v: dict) -> float:
    """How far a verification is from passing: the largest of each check's figure over its
    tolerance (at most 1 when it passes)."""
    ratios = [v["torque_violation"]["percent_of_K1"] / TORQUE_TOLERANCE,
              v.get("speed_violation", {}).get("percent", 0.0) / TORQUE_TOLERANCE,
              v.get("held_torque_violation", {}).get("percent_of_K1", 0.0) / TORQUE_TOLERANCE,
              v.get("end_hold_violation", {}).get("percent_of_K1", 0.0) / TORQUE_TOLERANCE,
              v["joint_limit_violation"]["max"] / LIMIT_TOLERANCE,
              v["interval_position_drift"] / DRIFT_TOLERANCE, v["interval_velocity_drift"] / DRIFT_RATE_TOLERANCE]
    ratios += [v[key]["max_m_s"] / SLIP_TOLERANCE for key in ("slip_velocity", "rolling_error") if key in v]
    for key in ("zmp_margin", "zmp_rest_margin"):
        if key in v:
            ratios.append(max(v[key]["required_m"] - v[key]["min_m"], 0.0) / ZMP_TOLERANCE)
    return float(max(ratios))


def record_verification(result: Result, v: dict) -> None:
    """Store a verification in ``result`` with its verdict."""
    result.verification = v
    result.failed_checks = failed_checks(v)
    result.verified = not result.failed_checks


def summary(v: dict) -> str:
    """Three lines for the terminal."""
    tv, jl = v["torque_violation"], v["joint_limit_violation"]
    torque = (f"largest torque-speed violation {tv['max']:.3g} ({tv['percent_of_K1']:.3g}% of K1) at the "
              f"{tv['joint']} joint, t = {tv['time_s']:.3f} s" if tv["max"] > 0 else
              "no torque-speed violation at or between the knots")
    sv = v.get("speed_violation")
    if sv is not None:  # the task bounds the speeds by the URDF's velocity limits
        torque += (f"; velocity limits exceeded by {sv['percent']:.3g}% at the {sv['joint']} joint, t = "
                   f"{sv['time_s']:.3f} s" if sv["max"] > 0 else "; velocity limits hold")
    hv = v.get("held_torque_violation")
    if hv is not None:  # the held joints' motors
        torque += (f"; a held joint's motor short by {hv['percent_of_K1']:.3g}% of K1 at the {hv['joint']} joint, "
                   f"t = {hv['time_s']:.3f} s" if hv["max"] > 0 else "; the held joints' motors hold them")
    limits = (f"joint limits exceeded by {jl['max']:.3g} at the {jl['joint']} joint" if jl["max"] > LIMIT_TOLERANCE
              else f"joint limits hold (the {jl['joint']} joint reaches its limit, {jl['max']:.1g} past it, within "
                   f"the tolerance of {LIMIT_TOLERANCE:g})" if jl["max"] > 0
              else "joint limits hold")
    unstable = v["open_loop_growth"] > UNSTABLE_GROWTH
    growth = (f"errors grow up to x{v['open_loop_growth']:.3g} over the motion"
              + (": the arm is open-loop unstable, so this end error is not a check; the per-interval "
                 "error below is" if unstable else ""))
    stopped = v.get("open_loop_stopped_at_s")
    open_loop = (f"leaves the returned motion by {v['max_position_error']:.3g} m or rad at the knot at "
                 f"t = {stopped:.3f} s and is not followed further" if stopped is not None else
                 f"ends {v['max_position_error']:.2e} m or rad and {v['max_velocity_error']:.2e} m/s or rad/s "
                 f"from the goal, the payload frame {v['payload_position_error_m'] * 1e3:.3f} mm")
    return (f"verification: open-loop re-simulation {open_loop} ({growth})\n"
            f"verification: per interval, the re-simulation departs from the returned knots by "
            f"{v['interval_position_error']:.2e} (positions) and {v['interval_velocity_error']:.2e} (velocities)\n"
            f"verification: along the motion the torques produce, {torque}; {limits}\n"
            + (f"verification: wheels: contact slip at most {v['slip_velocity']['max_m_s']:.2e} m/s, rolling error "
               f"at most {v['rolling_error']['max_m_s']:.2e} m/s\n" if "slip_velocity" in v else "")
            + (f"verification: tip-over: the ZMP stays at least {v['zmp_margin']['min_m'] * 1e3:.2f} mm inside the "
               f"support polygon (t = {v['zmp_margin']['time_s']:.3f} s; margin required "
               f"{v['zmp_margin']['required_m'] * 1e3:g} mm)"
               + (f", and at rest at the ends its centre of mass {v['zmp_rest_margin']['min_m'] * 1e3:.2f} mm"
                  if "zmp_rest_margin" in v else "") + "\n" if "zmp_margin" in v else "")
            + (f"verification failed: {'; '.join(failed_checks(v))}" if failed_checks(v) else
               "verification passed: the torques drive the robot along the returned knots within its "
               "torque-speed lines and joint limits"))
