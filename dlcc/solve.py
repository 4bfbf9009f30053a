"""``dlcc.solve``: model + task -> endpoints and initial guess -> optimizer -> :class:`Result`."""

from __future__ import annotations

import sys
import time
import numpy as np
import pinocchio as pin

from .kinematics import joint_values
from .optimize import check_method, make_method
from .optimize.diagnosis import (describe_shortfall, drive_speed_note, least_widening_from, position_unit, shortfall,
                                 line_speed_infeasibility, speed_infeasibility, static_infeasibility,
                                 torque_unit)
from .optimize.method import CAP_REACHED, record_dict
from .optimize.transcription import GUESS_MARGIN, fastest_mode, rk4_substeps
from .problem import TIPOVER, Problem, choose_ends, initial_guess, resolve, short_way_note
from .refine import max_knots_for, refine, start_knots
from .result import Result
from .robot import load_robot
from .task import Task, check_knots, load_task
from .trajectory import Trajectory
from .verify import TORQUE_TOLERANCE, record_verification, summary, verify


def solve(model, task, log=sys.stdout, knots: int | None = None, transcription: str | None = None,
          check: bool = True, formulation: str = "sparse", method: str = "qp",
          max_knots: int | None = None, seed: Result | None = None, lp_solver: str = "clarabel") -> Result:
    """Largest payload and its trajectory for ``task`` on the robot in ``model``.

    Args:
        model: Path of the robot's ``.urdf`` or ``.xacro`` file.
        task: Path of a task YAML file, or a :class:`dlcc.task.Task`.
        log: Stream for progress lines (None for silence).
        knots: Override the task's number of knots m.
        transcription: Override the task's transcription ("rk4", "trapezoidal" or "euler").
        check: Verify the result (re-simulation and torque check, :mod:`dlcc.verify`).
        formulation: "sparse" (states as LP variables) or "condensed" (the paper's eq 20-45).
        method: "qp" (the default: the LP with a torque-rate price and a proximal term) or "ilp"
            (the paper's LP per iteration); see :mod:`dlcc.optimize`.
        max_knots: Override the task's knot cap: a converged result that does not verify is solved
            again on twice the knots, from itself, up to this many (:mod:`dlcc.refine`).
        seed: A related task's result (a neighbour in a sweep) whose motion and payload to start
            from instead of the task's initial guess (:mod:`dlcc.warmstart`).
        lp_solver: "clarabel" (the default), "piqp" (PIQP's interior point, the trust region as
            bounds; :mod:`dlcc.optimize.piqp`) or "highs" (with method "ilp": HiGHS's simplex, each LP
            from the last one's basis; :mod:`dlcc.optimize.highs`).

    Under :func:`dlcc.interrupt.stop_on_signal` a first SIGINT or SIGTERM ends the iteration: the
    result's status is "interrupted", its payload the best found that meets the dynamics (0 and no
    trajectory if none), not verified and not refined; stopped once a result that does not verify is
    solved again, the verified result found so far, or none (``nothing_kept``, :mod:`dlcc.refine`).
    """
    start = time.perf_counter()
    check_method(method, formulation, lp_solver)  # before any work or log line
    task = task if isinstance(task, Task) else load_task(task)
    if knots is not None:
        knots = int(knots) if isinstance(knots, np.integer) else knots
        check_knots(knots, "knots")
        task.knots = knots
    if transcription is not None:
        task.transcription = transcription
    robot = load_robot(model, task)
    problem = resolve(robot, task)
    say = (lambda *a: print(*a, file=log, flush=True)) if log else (lambda *a: None)
    say(robot.held())
    for line in robot.drive.notes() if robot.drive is not None else ():
        say(line)
    if note := short_way_note(robot, task):
        say(note)
    if note := robot.losses():
        say(note)
    if note := drive_speed_note(problem):
        say(note)
    capacity = {k: c.kg for k, c in problem.capacity.items()}
    described = {**problem.describe(), "formulation": formulation, "method": method, "lp_solver": lp_solver}

    static = static_infeasibility(problem) or speed_infeasibility(problem) or line_speed_infeasibility(problem)
    if static:
        message, diagnosis = static
        say(message)
        return Result(0.0, 0.0, None, capacity, False, "infeasible", message, [],
                      time.perf_counter() - start, described, diagnosis=diagnosis)

    guess, kind = None, None
    if seed is not None:
        from .warmstart import seed_guess

        guess = seed_guess(problem, seed.trajectory, seed.payload_kg) if seed.trajectory else None
        kind = "the neighbour's motion, retimed and blended onto the ends"
        if guess is None:
            say("warm start: the neighbour's trajectory does not fit this task; starting from the task's guess")
    if guess is None:
        guess = initial_guess(problem)
        kind = {"joint_quintic": "quintic rest-to-rest in joint space",
                "cartesian_line": "straight Cartesian line, rest-to-rest"}[task.initial_guess]
    if guess.violation:
        v = guess.violation
        unit = torque_unit(robot, v["joint"])
        say(f"initial guess: {kind} carries no payload: the {v['joint']} joint needs {v['torque']:.2f} {unit} "
            f"at t = {v['time_s']:.3f} s, where at {v['speed']:.3g} {position_unit(robot, v['joint'])}/s its "
            f"torque-speed line allows {'at most' if v['above'] else 'at least'} {v['bound']:.2f} {unit} (over by "
            f"{v['excess']:.2f}); the iteration starts from it and repairs it")
    else:
        say(f"initial guess: {kind} carries {guess.payload:.4f} kg")
    top = problem.top_speeds  # the speeds' own bound, where the task asks for it
    if top:
        fast = list(top)
        V = guess.trajectory.V[:, [robot.v_index(n) for n in fast]]
        over = np.abs(V) / np.array(list(top.values()))
        k, i = np.unravel_index(np.argmax(over), over.shape)
        if over[k, i] > 1.0:
            unit = position_unit(robot, fast[i]) + "/s"
            say(f"initial guess: it breaks a velocity limit: the {fast[i]} joint runs at {abs(V[k, i]):.3g} {unit} "
                f"at t = {problem.t[k]:.3f} s, over its limit of {top[fast[i]]:.3g} {unit}; the iteration "
                "repairs it")
    free = [w for w in ("start", "goal") if problem.targets.get(w) is not None]
    tipping = [w for w in ("start", "goal") if problem.capacity[w].joint == TIPOVER]
    say(f"static capacity: {capacity['start']:.4f} kg at the start, {capacity['goal']:.4f} kg at the goal"
        + (f" (at the {' and '.join(tipping)} the ZMP's margin at rest decides: a heavier load tips the robot "
           "standing there)" if tipping else "")
        + (f" (at the inverse kinematics' configurations: the iteration chooses the {' and '.join(free)} "
           f"configuration{'s' * (len(free) > 1)} on {'their poses' if len(free) > 1 else 'its pose'}, and the "
           "result holds the capacity there)" if free else ""))
    rate = None
    if task.transcription == "rk4" or robot.base_kind != "fixed":
        rate = fastest_mode(problem, guess.trajectory)
        check_interval(problem, rate)
    if task.transcription == "rk4":
        substeps, _ = rk4_substeps(problem, guess.trajectory, rate=rate)
        problem.substeps = substeps
        say(f"rk4: {substeps} step{'s' * (substeps > 1)} per interval (they resolve the initial guess's fastest "
            f"mode, {rate:.3g} 1/s, and its flow to 1/{GUESS_MARGIN:g} of the verification's tolerances)")

    initial = initial_table(problem, guess)
    cap = max_knots_for(task, formulation, max_knots) if check else task.knots  # refined only if verified
    described["max_knots"] = cap

    runs = []  # the runs so far: a later one from another's motion starts from that, not from the guess

    def run(problem: Problem, seed: Trajectory, between: bool = False):
        optimizer = make_method(problem, method, formulation, lp_solver)
        optimizer.lines_between_knots = between
        outcome = optimizer.run(seed, log=log)
        started = (f"started from the last run's motion ({seed.mass:.4f} kg)" if runs and seed is not guess.trajectory
                   else f"initial guess {guess.payload:.4f} kg")
        runs.append(outcome)
        return _result(problem, optimizer, outcome, guess, capacity, {**described, "knots": problem.m,
                       **({"substeps": problem.substeps} if task.transcription == "rk4" else {})},
                       initial, start, check, say, seed, log, started), outcome.trajectory

    sequenced = seed is None and method == "qp" and formulation == "sparse" and robot.base_kind == "fixed"
    # the first, coarser grid's intervals follow the fastest mode too
    least = int(np.ceil(task.time * rate / mode_interval(robot))) if rate is not None else 0
    result = refine(problem, guess.trajectory, run, cap, say,
                    between=task.transcription == "rk4" and formulation == "sparse",
                    start=start_knots(task.knots, least) if sequenced else None)
    if note := speed_note(problem, result):
        say(note)
    return result


def speed_note(problem: Problem, result: Result) -> str:
    """One line on the planned joints the returned motion runs beyond their URDF velocity limit (by more
    than the speed check's tolerance) where the task leaves the speeds unbounded; '' if none."""
    robot = problem.robot
    if problem.task.velocity_limits or not result.trajectory:
        return ""
    over = []
    for n, limit in robot.speeds.items():
        top = float(np.max(np.abs(result.trajectory[f"qd_{n}"])))
        if top > limit * (1 + TORQUE_TOLERANCE / 100):
            over.append(f"{n} at up to {top:.3g} {position_unit(robot, n)}/s against {limit:g}")
    if not over:
        return ""
    return (f"velocity limits: the motion runs {', '.join(over)}, beyond the URDF's velocity limit"
            f"{'s' * (len(over) > 1)}: only the torque-speed lines bound the speeds here, and velocity_limits: "
            f"true bounds {'them' if len(over) > 1 else 'it'} too")


# The largest knot interval times the fastest mode's rate that the iteration follows: on a moving base, and on
# a fixed one (a Kinova arm on a rail, its wrist's mode at 73 1/s, ran 300 iterations at h*rate = 10.9 without
# meeting the dynamics and crawled at 7.3; it converges in 31 iterations at 5.8 and 25 at 4.4; the study's tasks
# and the shipped ones are at 1.1 at most).
MODE_INTERVAL = {"moving": 2.5, "fixed": 5.0}


def mode_interval(robot) -> float:
    """MODE_INTERVAL for the robot's base."""
    return MODE_INTERVAL["fixed" if robot.base_kind == "fixed" else "moving"]


def check_interval(problem: Problem, rate: float) -> None:
    """Refuse knot intervals too long for the fastest mode of the dynamics.

    Over an interval of h the linearized shooting follows a mode of rate r as e^(h r): far beyond it,
    the steps' model is wrong except in tiny trust regions. On a moving base each joint's defect rows
    are priced by its inertia, so a light wrist's cost next to nothing: the steps break its dynamics
    and the iteration diverges (TIAGo at 20 knots in 6 s, h*rate = 5). On a fixed base the iteration
    crawls without meeting the dynamics.
    """
    from .errors import InputError

    h, T, limit = problem.h, problem.task.time, mode_interval(problem.robot)
    if h * rate > limit:
        need = int(np.ceil(1.2 * T * rate / limit))  # a margin: the rate moves with the guess
        what = ("on a moving base the linearized steps cannot follow it, and the iteration diverges"
                if problem.robot.base_kind != "fixed" else
                "the linearized steps cannot follow it, and the iteration crawls without meeting the dynamics")
        raise InputError(
            f"knots: {problem.m} intervals of {h:.3g} s are too long for the fastest mode of the dynamics along "
            f"the initial guess ({rate:.3g} 1/s; h*rate = {h * rate:.2f} > {limit:g}): {what}. "
            f"Use knots: {need} or more.")


def _outrun(problem: Problem, traj: Trajectory) -> str:
    """Where the fastest mode of the dynamics along a motion that does not verify outruns the knot interval
    (MODE_INTERVAL, as :func:`check_interval` asks of the initial guess), what the steps cannot follow and the
    knots that would: a payload can make a light joint's mode far faster than along the guess."""
    h, limit = problem.h, mode_interval(problem.robot)
    rate = fastest_mode(problem, traj)
    if not h * rate > limit:
        return ""
    need = int(np.ceil(1.2 * problem.task.time * rate / limit))
    return (f"along this motion the fastest mode of the dynamics is {rate:.3g} 1/s (h*rate = {h * rate:.2f} > "
            f"{limit:g} on {problem.m} knots): between the knots the motion can swing where the steps, linearized "
            f"over each interval, do not see it, and they follow it only on knots: {need} or more")


def _result(problem, optimizer, outcome, guess, capacity, described, initial, start, check, say,
            seed, log=None, started: str = "") -> Result:
    """The result of one run of the iteration from ``seed``, verified if ``check`` and its motion is real;
    a diagnosis's iterations printed to ``log``; ``started``: what the run started from, for its message (the
    initial guess's payload by default)."""
    robot, formulation = problem.robot, described["formulation"]
    traj = outcome.trajectory
    if optimizer.ends.free:  # the configurations chosen at the free ends become the endpoints
        choose_ends(problem, traj.Q[0], traj.Q[-1])
        capacity = {k: c.kg for k, c in problem.capacity.items()}
        chosen = problem.describe()
        described.update(q_start=chosen["q_start"], q_goal=chosen["q_goal"],
                         free_ends=[k for k, v in problem.targets.items() if v is not None])
        say("end configurations chosen: " + "; ".join(
            f"{where} " + ", ".join(f"{n} {v:.4f}" for n, v in chosen[f"q_{where}"].items())
            for where in described["free_ends"]))
    wall = time.perf_counter() - start
    diagnosis = None
    count = len(outcome.iterations)
    its = f"{count} iteration{'s' * (count != 1)}"
    if outcome.interrupted:  # no diagnosis and no verification: the user asked to stop
        status = "interrupted"
        message = (f"interrupted after {its}; the best motion found that meets the dynamics and "
                   f"the goal carries {traj.mass:.4f} kg (not verified)" if outcome.feasible else
                   f"interrupted after {its}, before any iterate met the dynamics and the goal: "
                   "no payload and no trajectory")
    elif outcome.converged:
        status = "converged"
        started = started or f"initial guess {guess.payload:.4f} kg"
        message = (f"payload {traj.mass:.4f} kg after {its} ({outcome.reason}); {started}, static capacity "
                   f"{min(capacity.values()):.4f} kg")
    elif outcome.feasible:  # never less than found: the best iterate that meets the dynamics
        status = "not_converged"
        diagnosis = shortfall(problem, optimizer, outcome.last)
        more = ("it carries the static capacity of the end points, which no motion exceeds"
                if optimizer.at_capacity(traj) else "more iterations (max_iterations) may carry more"
                if outcome.reason == CAP_REACHED else "")
        message = (f"not converged after {its} ({outcome.reason}); the best motion found that "
                   f"meets the dynamics and the goal carries {traj.mass:.4f} kg (static capacity "
                   f"{min(capacity.values()):.4f} kg)" + (f": {more}" if more else ""))
    else:
        diagnosis = shortfall(problem, optimizer, traj)
        status = "not_converged"
        found = outcome.widening  # the run itself found that no motion meets the lines
        if found is None:  # from the failed iterate and from the run's start (an iterate stuck far from
            # the goal may leave the repair stuck too)
            say("the torque-speed lines widened as little as possible, with no payload:")
            starts = {"the last iterate": traj, "the initial guess": seed}
            found = least_widening_from(problem, formulation, starts, log)
        if found is not None and found.needed:
            diagnosis["torque_needed"], diagnosis["torque_needed_at_s"] = found.needed, found.most
            status = "infeasible"
        message = (f"infeasible after {its} ({outcome.reason}). " if status == "infeasible" else
                   f"did not converge after {its}: {outcome.reason}. ") + \
            describe_shortfall(robot, diagnosis, problem.task.tolerances.eps1)
    say(message)
    result = Result(
        payload_kg=float(traj.mass) if outcome.feasible else 0.0,
        initial_payload_kg=guess.payload, initial_violation=guess.violation,
        static_capacity_kg=capacity, converged=outcome.converged, status=status, message=message,
        iterations=[record_dict(r) for r in outcome.iterations], wall_time_s=wall, problem=described,
        lp={"rows": outcome.lp_size[0], "columns": outcome.lp_size[1], "nonzeros": outcome.lp_nnz},
        diagnosis=diagnosis, trajectory=trajectory_table(problem, traj)
        if outcome.feasible or not outcome.interrupted else {}, initial_trajectory=initial)
    if check and outcome.feasible and not outcome.interrupted:
        record_verification(result, verify(result, problem))
        say(summary(result.verification))
        outrun = "" if result.verified else _outrun(problem, traj)
        if outrun:
            say(outrun)
        if result.converged and not result.verified:
            result.status = "not_verified"
            result.message += (". It does not verify, so it is not called solved: "
                               + "; ".join(result.failed_checks) + (f". {outrun}" if outrun else ""))
        elif not result.verified:  # the discretized dynamics met, the robot's perhaps not
            result.message += (". It does not verify, so that payload is not one the robot is known to carry: "
                               + "; ".join(result.failed_checks) + (f". {outrun}" if outrun else ""))
    result.wall_time_s = time.perf_counter() - start
    return result


def _table(problem: Problem, Q, V, tau_full, mass) -> dict:
    robot = problem.robot
    table = {"time": problem.t}
    names = robot.planned + robot.prescribed
    for n in names:
        values = joint_values(robot, Q, n)
        continuous = robot.model.joints[robot.joint_id(n)].nq == 2
        table[f"q_{n}"] = np.unwrap(values) if continuous else values  # a turning wheel's angle grows on
    for n in names:
        table[f"qd_{n}"] = V[:, robot.v_index(n)]
    for n in names:
        table[f"tau_{n}"] = tau_full[:, robot.v_index(n)]
        if n in robot.actuators:
            a = robot.actuators[n]
            table[f"tau_min_{n}"] = -a.K1 - a.K2 * V[:, robot.v_index(n)]
            table[f"tau_max_{n}"] = a.K1 - a.K2 * V[:, robot.v_index(n)]
    model = robot.model
    data = model.createData()
    ee, base = np.empty((len(Q), 3)), np.empty((len(Q), 3))
    base_joint = robot.joint_id(names[0]) if robot.planned else 1
    if robot.base_kind != "fixed":  # the root link rides on the last virtual joint
        base_joint = robot.joint_id("base_yaw")
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        ee[k] = data.oMf[robot.payload_frame_id].translation
        base[k] = data.oMi[base_joint].translation
    for a, axis in enumerate("xyz"):
        table[f"payload_{axis}"] = ee[:, a]
    for a, axis in enumerate("xyz"):
        table[f"base_{axis}"] = base[:, a]
    return table


def _wheel_columns(problem: Problem, table: dict, Q, V, U, lateral) -> dict:
    """A differential drive's wheels in the table: angle (integrated spin), spin, torque (``U``,
    the torque slots, the wheels' first) and its bounds, and the floor's lateral force on the axle
    (``lateral``); the base's own torque columns are the generalized forces the wheels and the
    floor put on the virtual joints."""
    robot = problem.robot
    spin = robot.drive.wheel_speeds(Q, V)
    t = problem.t
    angle = np.vstack([np.zeros((1, 2)), np.cumsum(0.5 * (spin[1:] + spin[:-1]) * np.diff(t)[:, None], axis=0)])
    for k, w in enumerate(robot.drive.wheels):
        a = robot.actuators[w]
        table[f"q_{w}"], table[f"qd_{w}"], table[f"tau_{w}"] = angle[:, k], spin[:, k], U[:, k]
        table[f"tau_min_{w}"], table[f"tau_max_{w}"] = -a.K1 - a.K2 * spin[:, k], a.K1 - a.K2 * spin[:, k]
    table["lateral_force"] = lateral
    return table


def _zmp_columns(problem: Problem, table: dict, Q, V, A, mass) -> dict:
    """The ZMP in the root frame and its margin in the support polygon at the knots (tip-over on)."""
    if problem.support is None:
        return table
    from .tipover import zmp

    P = zmp(problem.dynamics, Q, V, A, mass, problem.support.z)
    table["zmp_x"], table["zmp_y"], table["zmp_margin"] = P[:, 0], P[:, 1], problem.support.margins(P)
    return table


def trajectory_table(problem: Problem, traj: Trajectory) -> dict:
    """Columns of trajectory.csv: time, joint positions, velocities, torques and bounds, paths."""
    A = _knot_accelerations(problem, traj)
    return _zmp_columns(problem, _trajectory_table(problem, traj, A), traj.Q, traj.V, A, traj.mass)


def _knot_accelerations(problem: Problem, traj: Trajectory) -> np.ndarray:
    """Accelerations of all joints at the knots (forward dynamics of the planned ones); Euler's last
    knot at rest."""
    robot, K = problem.robot, len(traj.tau)
    A = np.zeros_like(traj.V)
    A[:K, robot.vp] = problem.dynamics.accelerations(traj.Q[:K], traj.V[:K], traj.tau, problem.profile_a[:K],
                                                     traj.mass)
    A[:, robot.vr] = problem.profile_a
    return A


def _trajectory_table(problem: Problem, traj: Trajectory, A: np.ndarray) -> dict:
    robot, dyn = problem.robot, problem.dynamics
    K = len(traj.tau)
    tau = dyn.inverse_dynamics(traj.Q, traj.V, A, traj.mass)
    if robot.drive is not None:  # the wheels' torques sit in the base's slots
        Qk, Vk = traj.Q[:K], traj.V[:K]
        U, lateral = traj.tau[:, :2], dyn.lateral_force(Qk, Vk, traj.tau, problem.profile_a[:K], traj.mass)
        if K < len(traj.Q):  # Euler's last knot
            U_end, lateral_end = dyn.inputs(traj.Q[K:], traj.V[K:], A[K:], traj.mass)
            U, lateral = np.vstack([U, U_end[:, :2]]), np.r_[lateral, lateral_end]
        # the planned rows' forces; the prescribed joints' torques are their inverse dynamics
        tau[:K, robot.vp] = dyn.generalized_forces(Qk, traj.tau) + \
            lateral[:K, None] * dyn._constraint(Qk, Vk)[0][:, robot.vp]
        table = _table(problem, traj.Q, traj.V, tau, traj.mass)
        return _wheel_columns(problem, table, traj.Q, traj.V, U, lateral)
    tau[:K, robot.vp] = traj.tau  # the LP's torques (Euler: held over each interval, eq 13)
    return _table(problem, traj.Q, traj.V, tau, traj.mass)


def initial_table(problem: Problem, guess) -> dict:
    """The initial guess with its exact inverse-dynamics torques at its own payload."""
    traj = guess.trajectory
    tau = problem.dynamics.inverse_dynamics(traj.Q, traj.V, guess.accelerations, guess.payload)
    table = _table(problem, traj.Q, traj.V, tau, guess.payload)
    if problem.robot.drive is not None:
        U, lateral = problem.dynamics.inputs(traj.Q, traj.V, guess.accelerations, guess.payload)
        table = _wheel_columns(problem, table, traj.Q, traj.V, U, lateral)
    return _zmp_columns(problem, table, traj.Q, traj.V, guess.accelerations, guess.payload)


