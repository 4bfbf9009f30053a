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
from .optimize.transcription import RK4_SUBSTEPS, rk4_substeps
from .problem import Problem
from .task import Tolerances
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


# A grid-sequenced solve's first, coarser run is solved to these multiples of the task's tolerances: eq 48-49's
# eps2 and eps3, and the defects'. Its answer is only the finer run's start, and moving it onto the finer grid
# costs more than that: on the study's first four PUMA and four UR5 tasks at m = 200, their payloads on 50 and
# 200 knots differ by about 0.3% (0.02 kg on 6 kg, 30 times eps3) and the first finer iterate's defects are
# about 1e-4 (100 times the tolerance). Solved to the task's own tolerances, the coarse runs took 149 of the 241
# iterations, and a median of 25.5 came within 1e-4 of the answer (at most 39); so, 101 of 185 and 19.5 (at most
# 26), every answer within 4e-5 of its tight reference.
COARSE_TOLERANCE, COARSE_DEFECT = 30.0, 300.0


def coarse_tolerances(tol: Tolerances) -> Tolerances:
    """The tolerances of a grid-sequenced solve's first, coarser run (COARSE_TOLERANCE, COARSE_DEFECT)."""
    return replace(tol, eps2=COARSE_TOLERANCE * tol.eps2, eps3=COARSE_TOLERANCE * tol.eps3,
                   defect=COARSE_DEFECT * tol.defect)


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
SEQUENCE_KNOTS = 50  # a task on at least twice this many knots is solved first on about this many
# A verified result with the lines between the knots as rows that carries less than this share of the motion
# on the same knots without them is told that its grid is coarse for the motion: an xArm7 on a rail, 30 knots
# in 1.3 s, carried 4.7467 kg on the knots (its joint3 breaking its line between them by 1540% of K1) and
# 1.1166 kg verified with the lines between them; on 60 knots 2.8188 kg verifies.
COARSE_GRID_SHARE = 0.8


def start_knots(m: int, least: int = 0) -> int | None:
    """The knots of a grid-sequenced solve's first run for a task on ``m`` knots: ``m`` halved while
    it stays at least SEQUENCE_KNOTS and ``least``; None when ``m`` is below twice that.

    Most of an iteration's steps find which torque-speed bounds end up active (on
    ``tasks/puma_dynamics.yaml``, about 14 of the 19 it takes to come within 1e-4 of its answer),
    at about any knot count, while each step costs about in proportion to the knots. Solved first on
    50 knots, the task on 200 knots takes 7 steps there instead of 29.
    """
    c, floor = m, max(SEQUENCE_KNOTS, least)
    while c // 2 >= floor:
        c //= 2
    return c if c < m else None


def refine(problem: Problem, initial: Trajectory, run, max_knots: int, say=lambda *a: None,
           between: bool = False, start: int | None = None):
    """Solve ``problem`` from ``initial``; while the result converges but does not verify, double
    the knots (at most ``max_knots``) and solve again from the result interpolated onto them. A stop
    request (:mod:`dlcc.interrupt`) starts no further solve: the result's status becomes "interrupted".
    Stopped in the first run, the result is its best iterate (not verified); once a result exists that
    does not verify, only a verified one is kept (:func:`_stopped`), or none (``nothing_kept``).

    With ``start`` (grid sequencing, :func:`start_knots`) the task is first solved on ``start``
    knots from ``initial`` sampled there, and then on its own knots from that answer (from
    ``initial`` if the first run did not converge).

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
    target = None   # grid sequencing: the task's own problem and initial trajectory, solved second
    verified = None  # the verified result that carries the most so far, and its problem
    if start is not None:
        target, problem = (problem, initial), at_knots(problem, start)
        problem.task.tolerances = coarse_tolerances(problem.task.tolerances)
        seed = interpolate(initial, target[0], problem)
        if problem.task.transcription == "rk4":  # longer intervals: as many RK4 steps per second of motion
            problem.substeps = max(problem.substeps, rk4_substeps(problem, seed)[0])
        say(f"grid sequencing: solving first on m = {start} knots (eps2 and eps3 {COARSE_TOLERANCE:g} times the "
            f"task's, the defects {COARSE_DEFECT:g} times), then on m = {target[0].m} from that answer")
    while True:
        t0 = time.perf_counter()
        result, traj = run(problem, seed, rows)
        m = problem.m
        history.append({"knots": m, "lines_between_knots": rows, "sequencing": target is not None,
                        **({"substeps": problem.substeps} if problem.task.transcription == "rk4" else {}),
                        "status": result.status, "verified": result.verified,
                        "failed_checks": list(result.failed_checks),
                        "iterations": len(result.iterations), "payload_kg": result.payload_kg,
                        "wall_time_s": time.perf_counter() - t0,
                        "excess": excess(result.verification) if result.verification else 0.0})
        first = len(iterations)
        iterations += [{**r, "iteration": first + k + 1, "knots": m} for k, r in enumerate(result.iterations)]
        if result.verified and (verified is None or result.payload_kg >= verified[0].payload_kg):
            verified = (result, problem)
        if result.status == "interrupted" and len(history) > 1:  # stopped while solving again
            result, problem = _stopped(history, verified, result, problem, say)
            break
        if target is not None:  # the first run of a grid-sequenced solve: on to the task's own knots
            finer, guess = target
            target = None
            if interrupt.requested():
                if result.status != "interrupted" and not result.verified:  # a result that does not verify
                    result, problem = _stopped(history, verified, result, problem, say)
                    break
                result.status = "interrupted"
                result.message += f". Interrupted before solving on the task's m = {finer.m} knots"
                break
            # A coarse grid that finds no motion even without payload does not answer for the task's: its
            # torques switch, and its speeds settle, only at its own knots (a cart asked for 1 m in 1.27 s at
            # most 0.8 m/s cannot on 50 knots and can on 100); the task's knots decide.
            seed = interpolate(traj, problem, finer) if result.converged else guess
            if result.verified:  # a motion the robot can do: kept if the run on the task's knots carries less
                coarser = (result, problem)
            say(f"solving on m = {finer.m} knots from the answer on m = {m}" if result.converged else
                f"infeasible on m = {m} knots; solving on m = {finer.m} from the initial guess"
                if result.status == "infeasible" else
                f"the run on m = {m} did not converge; solving on m = {finer.m} from the initial guess")
            problem = finer
            continue
        if (coarser is not None and not result.converged and result.payload_kg < coarser[0].payload_kg
                and (coarser[0].verified or result.status != "infeasible")
                and (coarser[0].verified or not result.verified)):  # a motion that verifies beats one that does not
            # never less than found: a refinement that fails keeps the coarser result it started from,
            # unless that one is no motion (it does not verify) and the refinement, the more exact
            # problem, finds that no motion meets the lines even without payload: its diagnosis stands
            if m != coarser[1].m:
                how = f"refining to m = {m}"
            elif rows != history[-2]["lines_between_knots"]:
                how = f"solving again at m = {m} with the lines between the knots"
            else:
                how = f"solving again at m = {m} with {problem.substeps} RK4 steps per interval"
            failed = f"{how} did not converge ({result.status}: {result.message})"
            say(f"{failed}; the result at m = {coarser[1].m} is kept")
            result, problem = coarser
            break
        if result.verified is not False:
            break
        if interrupt.requested():  # a stop request: no further solve, and this result does not verify
            result, problem = _stopped(history, verified, result, problem, say)
            break
        # a stopped run's best iterate that does not verify is solved again only with a finer flow,
        # which alone tells its payload; a converged one first with the rows between the knots
        if result.converged and between and not rows and _between_the_knots(result, problem):
            say(f"verification failed at m = {m} ({'; '.join(result.failed_checks)}); solving again at "
                f"m = {m} from the current solution with the torque-speed lines also between the knots")
            coarser, rows, seed = (result, problem), True, traj
            problem = replace(problem, substeps=max(problem.substeps, RK4_SUBSTEPS))  # points inside to bound
            continue
        steps = _finer_flow(result, problem, traj)
        if steps:
            what = f"verification failed at m = {m}" if result.converged else \
                f"the best iterate at m = {m} does not verify"
            say(f"{what} ({'; '.join(result.failed_checks)}); the flow of {problem.substeps} RK4 "
                f"steps per interval is too coarse along this motion: solving again at m = {m} with {steps} RK4 "
                "steps per interval from the current solution")
            coarser, seed, problem = (result, problem), traj, replace(problem, substeps=steps)
            continue
        if not result.converged or m >= max_knots:
            break
        grids = [h for h in history if h["lines_between_knots"] == rows and not h["sequencing"]]
        if len(grids) > 1 and grids[-1]["excess"] > PROGRESS * grids[-2]["excess"]:
            say(f"refining from m = {grids[-2]['knots']} to m = {m} did not bring the failed checks closer "
                f"to passing ({'; '.join(result.failed_checks)}); more knots will not verify it")
            break
        finer_m = min(2 * m, max_knots)
        say(f"verification failed at m = {m} ({'; '.join(result.failed_checks)}); refining to m = {finer_m} "
            f"from the current solution")
        finer = at_knots(problem, finer_m)
        coarser = (result, problem)
        seed, problem = interpolate(traj, problem, finer), finer
    result.iterations, result.refinement = iterations, history
    if result.status == "interrupted":
        return result
    runs = [h for h in history if not h["sequencing"]]
    if history[0]["sequencing"] and runs:
        first = history[0]
        done = "solved first" if first["status"] in ("converged", "not_verified") else \
            "a first run that did not converge"
        result.message += f" (grid sequencing: {done} on m = {first['knots']} in {first['iterations']} " \
            "iterations)"
    if len(runs) > 1 and not failed:
        done = [f"m = {h['knots']}{' with the lines between the knots' if h['lines_between_knots'] else ''} "
                + ("verified" if h["verified"] else "not verified") for h in runs]
        how = (f"solved at m = {problem.m} after refining from m = {runs[0]['knots']}"
               if problem.m != runs[0]["knots"] else f"solved {len(runs)} times at m = {problem.m}")
        result.message += f" ({how}: {', '.join(done)}; {len(iterations)} iterations in all)"
    if result.status == "not_verified" and problem.m >= max_knots:
        result.message += (f". The knots reached the cap max_knots = {max_knots}; a larger max_knots "
                           "(task key or --max-knots) may verify")
        say(f"not verified at m = {problem.m} (max_knots {max_knots}): {'; '.join(result.failed_checks)}")
    elif failed:
        result.message += f". The result at m = {problem.m} is kept: {failed}"
    elif result.status == "not_verified":
        result.message += (f". Refining to m = {problem.m} did not bring it closer to verifying, so the "
                           "refinement stopped there")
        say(f"not verified at m = {problem.m}: {'; '.join(result.failed_checks)}")
    coarse = _coarse_grid(runs, result, problem)
    if coarse:
        result.message += f". {coarse[0].upper()}{coarse[1:]}"
        say(coarse)
    return result


def _coarse_grid(runs: list, result, problem: Problem) -> str:
    """What a verified result with the lines between the knots is told where it carries less than
    COARSE_GRID_SHARE of the motion found on the same knots without them: between the knots, that motion
    swings where the knots do not see it, and the lines there hold the torques back on this grid."""
    if not (result.verified and runs and runs[-1]["lines_between_knots"]):
        return ""
    alone = [h for h in runs if h["knots"] == problem.m and not h["lines_between_knots"]
             and h["status"] in ("converged", "not_verified")]
    if not alone or not result.payload_kg < COARSE_GRID_SHARE * alone[-1]["payload_kg"]:
        return ""
    kg = alone[-1]["payload_kg"]
    return (f"with the lines between the knots as rows it carries {1 - result.payload_kg / kg:.0%} less than the "
            f"motion on the knots alone ({kg:.4f} kg), which breaks them between the knots: m = {problem.m} is "
            f"coarse for this motion, and more knots (knots: {2 * problem.m}) may carry more")


def _stopped(history: list, verified, result, problem: Problem, say):
    """What a stop request keeps once a run has ended without a verified result, or a run solving again
    was stopped: the verified result that carries the most so far, with status "interrupted", or none
    (``nothing_kept``: no payload and no trajectory, nothing to write). Returns it and its problem."""
    def run(h):
        return f"m = {h['knots']}{' with the lines between the knots' if h['lines_between_knots'] else ''}"

    def outcome(h):
        kg = f"{h['payload_kg']:.4f} kg"
        if h["status"] == "interrupted":
            return f"stopped at {kg}, not verified"
        return f"{kg}, " + ("verified" if h["verified"] else "did not verify" if h["status"] == "not_verified"
                            else h["status"].replace("_", " "))

    when = (f"while solving on {run(history[-1])}" if result.status == "interrupted" else
            f"before solving again after {run(history[-1])}")
    runs = "; ".join(f"{run(h)}: {outcome(h)}" for h in history)
    if verified is not None:
        kept, problem = verified
        kept.status = "interrupted"
        kept.message += (f". Interrupted {when}: the verified result on m = {problem.m}, {kept.payload_kg:.4f} kg, "
                         f"is kept ({runs})")
        say(f"interrupted {when}: keeping the verified result on m = {problem.m}, {kept.payload_kg:.4f} kg")
        return kept, problem
    message = (f"interrupted {when}: no verified result exists ({runs}), so none is kept and nothing is "
               "written")
    say(message)
    return replace(result, status="interrupted", message=message, payload_kg=0.0, trajectory={},
                   verification=None, verified=None, failed_checks=[], nothing_kept=True), problem


ANSWER_MARGIN = 10.0  # a re-solve's flow error held this far below the verification's drift tolerances


def _finer_flow(result, problem: Problem, traj: Trajectory) -> int | None:
    """RK4 steps per interval that would resolve the flow along ``traj``, a result that misses its
    knots (the dynamics check) on the rk4 transcription, where they are more than it had; else None.

    The steps are chosen along the initial guess; along the answer a light wrist or an unstable arm
    can make the flow's error thousands of times the guess's (example-robot-data's Z1 at T = 1.6 s:
    0.14 m summed over the motion at 4 steps, against 1.5e-6 along the guess).
    """
    if problem.task.transcription != "rk4" or not any(c.startswith("dynamics:") for c in result.failed_checks):
        return None
    steps, _ = rk4_substeps(problem, traj, margin=ANSWER_MARGIN)
    return steps if steps > problem.substeps else None


def _between_the_knots(result, problem: Problem) -> bool:
    """Whether ``result`` fails the torque check between the knots on a joint whose line the LP
    bounds (a planned joint's own or a differential drive's wheel, not a prescribed joint's), or the
    speed check of a velocity limit, and not the flow's: where the flow also misses the knots, the
    transcription is too coarse, and rows do not make it finer."""
    v, robot = result.verification, problem.robot
    checks = result.failed_checks
    wheels = set(robot.drive.wheels) if robot.drive is not None else set()
    lined = v and any(c.startswith("torque:") for c in checks) \
        and v["torque_violation"]["joint"] in {robot.planned[i] for i in robot.lined} | wheels
    fast = v and any(c.startswith("speed:") for c in checks)  # a planned joint's velocity limit between them
    return bool(lined or fast) and not any(c.startswith("dynamics:") for c in checks)
