"""Grid refinement: a converged result that does not verify is solved again on more knots.

Between the knots the returned motion is only as good as the grid: on short, fast swings the
velocity bends between the knots, and the torque the motion needs there leaves the torque-speed
line although the line holds at every knot (:func:`dlcc.verify.failed_checks`). Such a result is
not called solved. Instead the grid is doubled, the converged trajectory is interpolated onto
the finer knots (:func:`interpolate`) and the iteration runs again from there, until the result
verifies or the knots reach the cap (the task's ``max_knots``, or ``--max-knots``).
"""

from __future__ import annotations

import copy
import time
from dataclasses import replace

import numpy as np
import pinocchio as pin

from . import interrupt
from .problem import Problem
from .trajectory import Trajectory
from .verify import excess

DEFAULT_MAX_KNOTS = 400  # the study's UR5 swings verify by then (halving the gap per doubling)


def max_knots_for(task, formulation: str = "sparse", override: int | None = None) -> int:
    """The knot cap of a solve: ``override`` (``--max-knots``), else the task's ``max_knots``, else
    DEFAULT_MAX_KNOTS (the condensed LP, dense in the knots, is not refined unless asked); never
    below the task's own knots."""
    cap = override if override is not None else getattr(task, "max_knots", None)
    if cap is None:
        cap = task.knots if formulation == "condensed" else DEFAULT_MAX_KNOTS
    return max(int(cap), task.knots)


def at_knots(problem: Problem, m: int) -> Problem:
    """The same problem on ``m`` uniform intervals (endpoints, statics and dynamics unchanged)."""
    task = copy.copy(problem.task)
    task.knots = int(m)
    t = np.linspace(0.0, task.time, m + 1)
    finer = replace(problem, task=task, t=t)
    finer.profile_q, finer.profile_v, finer.profile_a = finer.prescribed_motion(t)
    return finer


def _torques_at_knots(traj: Trajectory, m: int) -> np.ndarray:
    """Planned torques at knots ``0..m``; Euler's (held over each interval, none at knot m) repeat
    the last interval's."""
    tau = np.asarray(traj.tau, float)
    return tau if len(tau) == m + 1 else np.vstack([tau, tau[-1:]])


def interpolate(traj: Trajectory, problem: Problem, finer: Problem) -> Trajectory:
    """``traj`` (on ``problem``'s knots) on ``finer``'s knots, the payload kept.

    The planned joints' positions follow the cubic Hermite spline through the knots' positions and
    velocities, their velocities the cubic Hermite spline through the knots' velocities and the
    accelerations the returned torques produce there (forward dynamics), so positions, velocities
    and accelerations agree at every knot. Torques are linear between the knots (held over each
    interval for Euler, as that transcription reads them); prescribed joints sit on their profile.
    """
    from scipy.interpolate import CubicHermiteSpline  # here: slow to import, used only here

    robot, model = problem.robot, problem.robot.model
    vp, vr = robot.vp, robot.vr
    t, s = problem.t, finer.t
    m = len(t) - 1
    Q, V = np.asarray(traj.Q, float), np.asarray(traj.V, float)
    tau = _torques_at_knots(traj, m)
    A = problem.dynamics.accelerations(Q, V, tau, problem.profile_a, traj.mass)
    # Displacements from the first knot, accumulated interval by interval (continuous joints unwrap).
    steps = np.array([pin.difference(model, Q[j], Q[j + 1]) for j in range(m)])
    D = np.vstack([np.zeros((1, model.nv)), np.cumsum(steps, axis=0)])
    position = CubicHermiteSpline(t, D[:, vp], V[:, vp])
    velocity = CubicHermiteSpline(t, V[:, vp], A)
    step = np.zeros((len(s), model.nv))
    step[:, vp] = position(s)
    Qn = np.array([pin.integrate(model, Q[0], d) for d in step])
    from .kinematics import set_joint

    for k, name in enumerate(robot.prescribed):
        set_joint(robot, Qn, name, finer.profile_q[:, k])
    Vn = np.zeros((len(s), model.nv))
    Vn[:, vp] = velocity(s)
    Vn[:, vr] = finer.profile_v
    Vn[0, vp], Vn[-1, vp] = V[0, vp], V[-1, vp]  # the rest states exactly
    if problem.task.transcription == "euler":
        held = np.minimum(np.searchsorted(t, s, side="right") - 1, m - 1)
        taun = np.asarray(traj.tau, float)[held]
    else:
        taun = np.column_stack([np.interp(s, t, tau[:, i]) for i in range(tau.shape[1])])
    return Trajectory(Qn, Vn, taun, float(traj.mass))


PROGRESS = 0.8  # a refinement must take the failed checks' excess below this share of the last one


def refine(problem: Problem, initial: Trajectory, run, max_knots: int, say=lambda *a: None,
           between: bool = False):
    """Solve ``problem`` from ``initial``; while the result converges but does not verify, double
    the knots (at most ``max_knots``) and solve again from the result interpolated onto them. A stop
    request (:mod:`dlcc.interrupt`) starts no further solve: the result's status becomes "interrupted".

    A result that breaks a planned joint's torque-speed line between the knots is first solved
    again on the same knots from itself, with the lines also at the substeps inside the intervals
    (:mod:`dlcc.optimize.between`); the grid is refined only if that does not verify, and then with
    those rows too.

    Args:
        run: ``run(problem, seed, between) -> (Result, Trajectory)``: one solve and its verification,
            ``between`` whether the lines between the knots are rows.
        say: Progress lines (one per refinement).
        between: Whether the solves can bound the lines between the knots (rk4, the sparse LP).

    Returns:
        The last result, with ``refinement`` (one entry per solve: knots, verified, failed checks,
        iterations, payload, wall time) and the iterations of every solve, each tagged with its knots.
    """
    history, iterations, seed = [], [], initial
    coarser = None  # the last result that converged without verifying, and its problem
    failed = ""     # why a refinement that carried less than it was given up
    rows = False    # the lines between the knots are rows
    while True:
        t0 = time.perf_counter()
        result, traj = run(problem, seed, rows)
        m = problem.m
        history.append({"knots": m, "lines_between_knots": rows, "status": result.status,
                        "verified": result.verified, "failed_checks": list(result.failed_checks),
                        "iterations": len(result.iterations), "payload_kg": result.payload_kg,
                        "wall_time_s": time.perf_counter() - t0,
                        "excess": excess(result.verification) if result.verification else 0.0})
        first = len(iterations)
        iterations += [{**r, "iteration": first + k + 1, "knots": m} for k, r in enumerate(result.iterations)]
        if coarser is not None and not result.converged and result.payload_kg < coarser[0].payload_kg:
            # never less than found: a refinement that fails keeps the coarser result it started from
            how = f"solving again at m = {m} with the lines between the knots" if m == coarser[1].m else \
                f"refining to m = {m}"
            failed = f"{how} did not converge ({result.status}: {result.message})"
            say(f"{failed}; the result at m = {coarser[1].m} is kept")
            result, problem = coarser
            break
        if not (result.converged and result.verified is False):
            break
        if interrupt.requested():  # a stop request: no further solve
            result.status = "interrupted"
            result.message += f". Interrupted before refining beyond m = {m}"
            say(f"interrupted: not refining beyond m = {m}")
            break
        if between and not rows and _between_the_knots(result, problem):
            say(f"verification failed at m = {m} ({'; '.join(result.failed_checks)}); solving again at m = {m} "
                "from the current solution with the torque-speed lines also between the knots")
            coarser, rows, seed = (result, problem), True, traj
            continue
        if m >= max_knots:
            break
        grids = [h for h in history if h["lines_between_knots"] == rows]
        if len(grids) > 1 and grids[-1]["excess"] > PROGRESS * grids[-2]["excess"]:
            say(f"refining from m = {grids[-2]['knots']} to m = {m} did not bring the failed checks closer to "
                f"passing ({'; '.join(result.failed_checks)}); more knots will not verify it")
            break
        finer_m = min(2 * m, max_knots)
        say(f"verification failed at m = {m} ({'; '.join(result.failed_checks)}); refining to m = {finer_m} "
            f"from the current solution")
        finer = at_knots(problem, finer_m)
        coarser = (result, problem)
        seed, problem = interpolate(traj, problem, finer), finer
    result.iterations, result.refinement = iterations, history
    if len(history) > 1 and not failed:
        runs = [f"m = {h['knots']}{' with the lines between the knots' if h['lines_between_knots'] else ''} "
                + ("verified" if h["verified"] else "not verified") for h in history]
        result.message += f" (solved at m = {problem.m} after refining from m = {history[0]['knots']}: {', '.join(runs)})"
    if result.status == "not_verified" and problem.m >= max_knots:
        result.message += (f". The knots reached the cap max_knots = {max_knots}; a larger max_knots "
                           "(task key or --max-knots) may verify")
        say(f"not verified at m = {problem.m} (max_knots {max_knots}): {'; '.join(result.failed_checks)}")
    elif result.status == "not_verified" and failed:
        result.message += f". The result at m = {problem.m} is kept: {failed}"
    elif result.status == "not_verified":
        result.message += (f". Refining to m = {problem.m} did not bring it closer to verifying, so the "
                           "refinement stopped there")
        say(f"not verified at m = {problem.m}: {'; '.join(result.failed_checks)}")
    return result


def _between_the_knots(result, problem: Problem) -> bool:
    """Whether ``result`` fails the torque check between the knots on a joint whose line the LP
    bounds (a planned joint's own, not a wheel's or a prescribed joint's)."""
    v = result.verification
    lined = set(problem.robot.planned) if problem.robot.drive is None else set(problem.robot.planned[3:])
    return bool(v) and any(c.startswith("torque:") for c in result.failed_checks) \
        and v["torque_violation"]["joint"] in lined
