"""``dlcc.solve``: model + task -> endpoints and initial guess -> ILP -> :class:`Result`."""

from __future__ import annotations

import sys
import time
from dataclasses import replace
import numpy as np
import pinocchio as pin

from .optimize.ilp import ILP, record_dict
from .kinematics import joint_values
from .problem import Problem, initial_guess, resolve
from .result import Result
from .robot import load_robot
from .task import Task, load_task
from .trajectory import Trajectory
from .verify import summary, verify


def solve(model, task, log=sys.stdout, knots: int | None = None, transcription: str | None = None,
          check: bool = True, formulation: str = "sparse") -> Result:
    """Largest payload and its trajectory for ``task`` on the robot in ``model``.

    Args:
        model: Path of the robot's ``.urdf`` or ``.xacro`` file.
        task: Path of a task YAML file, or a :class:`dlcc.task.Task`.
        log: Stream for progress lines (None for silence).
        knots: Override the task's number of knots m.
        transcription: Override the task's transcription ("rk4", "trapezoidal" or "euler").
        check: Verify the result (re-simulation and torque check, :mod:`dlcc.verify`).
        formulation: "sparse" (states as LP variables) or "condensed" (the paper's eq 20-45).
    """
    start = time.perf_counter()
    task = task if isinstance(task, Task) else load_task(task)
    if knots is not None:
        task.knots = int(knots)
    if transcription is not None:
        task.transcription = transcription
    robot = load_robot(model, task)
    problem = resolve(robot, task)
    say = (lambda *a: print(*a, file=log, flush=True)) if log else (lambda *a: None)
    capacity = {k: c.kg for k, c in problem.capacity.items()}
    described = {**problem.describe(), "formulation": formulation}

    infeasible = [(k, c) for k, c in problem.capacity.items() if not c.feasible]
    if infeasible:
        where, c = max(infeasible, key=lambda kc: abs(kc[1].needed) - kc[1].K1)
        short = abs(c.needed) - c.K1
        unit = torque_unit(robot, c.joint)
        message = (f'infeasible: at the {where} pose the {c.joint} joint needs {abs(c.needed):.2f} {unit} to hold '
                   f"the robot at rest with no payload, {short:.2f} {unit} more than its K1 = {c.K1:g} {unit}. "
                   "No trajectory can carry a payload between rest states the robot cannot hold. Move that "
                   "end point, change the prescribed joints, or use a stronger actuator.")
        others = [f"{k} needs {abs(v.needed):.2f} of {v.K1:g}" for k, v in problem.capacity.items()
                  if k != where and not v.feasible]
        if others:
            message += f" (The {c.joint} joint at the {', '.join(others)}.)"
        say(message)
        diagnosis = {"kind": "static", "where": where, "joint": c.joint, "needed": abs(c.needed),
                     "K1": c.K1, "short_by": short,
                     "endpoints": {k: {"joint": v.joint, "needed": abs(v.needed), "K1": v.K1,
                                       "feasible": v.feasible} for k, v in problem.capacity.items()}}
        return Result(0.0, 0.0, None, capacity, False, "infeasible", message, [],
                      time.perf_counter() - start, described, diagnosis=diagnosis)

    guess = initial_guess(problem)
    kind = {"joint_quintic": "quintic rest-to-rest in joint space",
            "cartesian_line": "straight Cartesian line, rest-to-rest"}[task.initial_guess]
    if guess.violation:
        v = guess.violation
        say(f"initial guess: {kind} carries no payload: the {v['joint']} joint "
            f"needs {v['torque']:.2f} at t = {v['time_s']:.3f} s against its bound {v['bound']:.2f} "
            f"(over by {v['excess']:.2f}); the ILP starts from it and repairs it")
    else:
        say(f"initial guess: {kind} carries {guess.payload:.4f} kg")
    say(f"static capacity: {capacity['start']:.4f} kg at the start, {capacity['goal']:.4f} kg at the goal")

    ilp = ILP(problem, formulation)
    outcome = ilp.run(guess.trajectory, log=log)
    traj = outcome.trajectory
    wall = time.perf_counter() - start
    diagnosis = None
    if outcome.converged:
        status = "converged"
        message = (f"payload {traj.mass:.4f} kg after {len(outcome.iterations)} iterations "
                   f"({outcome.reason}); initial guess {guess.payload:.4f} kg, static capacity "
                   f"{min(capacity.values()):.4f} kg")
    else:
        diagnosis = shortfall(problem, ilp, traj)
        status = "not_converged"
        needed = torque_needed(problem, formulation, traj)
        if needed:
            diagnosis["torque_needed"] = needed
            status = "infeasible"
        message = f"did not converge after {len(outcome.iterations)} iterations: {outcome.reason}. " + \
            describe_shortfall(robot, diagnosis, problem.task.tolerances.eps1)
    say(message)
    result = Result(
        payload_kg=float(traj.mass) if outcome.converged else 0.0,
        initial_payload_kg=guess.payload, initial_violation=guess.violation,
        static_capacity_kg=capacity, converged=outcome.converged, status=status, message=message,
        iterations=[record_dict(r) for r in outcome.iterations], wall_time_s=wall, problem=described,
        lp={"rows": outcome.lp_size[0], "columns": outcome.lp_size[1], "nonzeros": outcome.lp_nnz},
        diagnosis=diagnosis, trajectory=trajectory_table(problem, traj, ilp),
        initial_trajectory=initial_table(problem, guess))
    if check and outcome.converged:
        result.verification = verify(result, problem)
        say(summary(result.verification))
    return result


def torque_unit(robot, joint: str) -> str:
    """N for a prismatic joint, N*m for a revolute one."""
    return "N" if robot.model.joints[robot.joint_id(joint)].shortname().startswith("JointModelP") else "N*m"


def shortfall(problem: Problem, ilp: ILP, traj: Trajectory) -> dict:
    """Where the returned trajectory falls short: its end-state error, and its dynamics defects
    as the torque [N*m or N] that would close them (velocity defect times M / h)."""
    robot = problem.robot
    d = ilp.transcription.defects(traj)
    n = robot.n
    M = np.array([pin.crba(problem.dynamics.model, problem.dynamics.data, q) for q in traj.Q[:-1]])
    M = np.triu(M) + np.transpose(np.triu(M, 1), (0, 2, 1))
    vp = robot.vp
    torque = np.einsum("kij,kj->ki", M[:, vp][:, :, vp], d[:, n:]) / problem.h
    k, i = np.unravel_index(np.argmax(np.abs(torque)), torque.shape)
    end = ilp.end_error(traj)
    e = int(np.argmax(np.abs(end)))
    return {"kind": "dynamics", "joint": robot.planned[i], "time_s": float(problem.t[k]),
            "short_by": float(abs(torque[k, i])), "max_defect": float(np.abs(d).max()),
            "end_error": float(abs(end[e])), "end_joint": robot.planned[e % n],
            "end_error_kind": "position" if e < n else "velocity"}


def torque_needed(problem: Problem, formulation: str, traj: Trajectory) -> dict:
    """The least widening of each joint's torque-speed line that makes the motion possible with no
    payload (an ILP with the bounds relaxed, from the failed trajectory); empty if none is found."""
    repair = ILP(problem, formulation, relax=True)
    fixed = repair.run(replace(traj, mass=0.0), log=None)
    if not fixed.converged:
        return {}
    excess = repair.torque_excess(fixed.trajectory)
    return {n: float(x) for n, x in zip(problem.robot.planned, excess) if x > 1e-6}


def describe_shortfall(robot, d: dict, eps1: float) -> str:
    """One or two sentences on a :func:`shortfall` for the user."""
    if d.get("torque_needed"):
        short = " and ".join(f"the {n} joint gets {x:.3g} {torque_unit(robot, n)} more than its torque-speed "
                             f"line allows (K1 {robot.actuators[n].K1:g} -> {robot.actuators[n].K1 + x:.4g})"
                             for n, x in d["torque_needed"].items())
        return (f"Even with no payload the motion is possible only if {short}. A longer motion time or "
                "other end points may make the task feasible.")
    parts = []
    if d["end_error"] > eps1:
        unit = ("m" if torque_unit(robot, d["end_joint"]) == "N" else "rad") + \
            ("/s" if d["end_error_kind"] == "velocity" else "")
        parts.append(f"The closest motion found ends with the {d['end_joint']} joint {d['end_error']:.3g} {unit} "
                     f"off its goal {d['end_error_kind']}.")
    if d["short_by"] > 1e-3:
        parts.append(f"It breaks the dynamics most at the {d['joint']} joint at t = {d['time_s']:.3f} s, which "
                     f"would need {d['short_by']:.3g} {torque_unit(robot, d['joint'])} more than its "
                     "torque-speed line allows.")
    parts.append("A longer motion time or other end points may make the task feasible.")
    return " ".join(parts)


def _table(problem: Problem, Q, V, tau_full, mass) -> dict:
    robot = problem.robot
    table = {"time": problem.t}
    names = robot.planned + robot.prescribed
    for n in names:
        table[f"q_{n}"] = joint_values(robot, Q, n)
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
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        ee[k] = data.oMf[robot.payload_frame_id].translation
        base[k] = data.oMi[base_joint].translation
    for a, axis in enumerate("xyz"):
        table[f"payload_{axis}"] = ee[:, a]
    for a, axis in enumerate("xyz"):
        table[f"base_{axis}"] = base[:, a]
    return table


def trajectory_table(problem: Problem, traj: Trajectory, ilp: ILP) -> dict:
    """Columns of trajectory.csv: time, joint positions, velocities, torques and bounds, paths."""
    robot, dyn = problem.robot, problem.dynamics
    K = len(traj.tau)
    f = dyn.accelerations(traj.Q[:K], traj.V[:K], traj.tau, problem.profile_a[:K], traj.mass)
    A = np.zeros_like(traj.V)
    A[:K, robot.vp] = f
    A[:, robot.vr] = problem.profile_a
    tau = dyn.inverse_dynamics(traj.Q, traj.V, A, traj.mass)
    tau[:K, robot.vp] = traj.tau  # the LP's torques (Euler: held over each interval, eq 13)
    return _table(problem, traj.Q, traj.V, tau, traj.mass)


def initial_table(problem: Problem, guess) -> dict:
    """The initial guess with its exact inverse-dynamics torques at its own payload."""
    traj = guess.trajectory
    tau = problem.dynamics.inverse_dynamics(traj.Q, traj.V, guess.accelerations, guess.payload)
    return _table(problem, traj.Q, traj.V, tau, guess.payload)


