"""A neighbour's solution as the initial trajectory of a related task (sweeps, minimum time).

The neighbour's motion (positions, rates and the accelerations its torques produce, from forward
dynamics) is read against normalized time ``s = t / T`` and played over this task's motion time and
knots through a quintic Hermite interpolant; its end displacements are blended onto this task's
endpoints with the quintic rest-to-rest profile, so the seed starts and ends where this task does,
at rest. Its torques and payload then come from inverse dynamics in closed form
(:func:`~dlcc.problem.guess_from_motion`): the seed meets the dynamics at the knots and carries
what its motion allows, as the quintic guess does.
"""

from __future__ import annotations

import numpy as np

from .kinematics import joint_values, rest_to_rest, set_joint
from .problem import InitialGuess, Problem, guess_from_motion, quintic_guess


def seed_guess(problem: Problem, trajectory: dict, payload: float) -> InitialGuess | None:
    """The initial guess for ``problem`` from a neighbour's trajectory table (``Result.trajectory``)
    and payload, or None when the table does not plan the same joints one coordinate each, or the
    base rolls (a blend would break the rolling constraint)."""
    robot, model = problem.robot, problem.robot.model
    names, moving = robot.planned, robot.planned + robot.prescribed
    if robot.drive is not None or any(model.joints[robot.joint_id(n)].nv != 1 for n in names):
        return None
    columns = [f"{c}_{n}" for n in moving for c in ("q", "qd")] + [f"tau_{n}" for n in names] + ["time"]
    if not trajectory or any(c not in trajectory for c in columns):
        return None
    table = {c: np.asarray(trajectory[c], float) for c in columns}
    t_old = table["time"]
    if len(t_old) < 3 or not np.all(np.diff(t_old) > 0) or not all(np.all(np.isfinite(v)) for v in table.values()):
        return None
    T_old, T = float(t_old[-1]), problem.task.time
    base = quintic_guess(problem)  # locked joints at their values, prescribed on their profiles
    # The neighbour's own motion and the planned accelerations its torques produce.
    Q_old = np.repeat(base.trajectory.Q[:1], len(t_old), axis=0)
    V_old = np.zeros((len(t_old), model.nv))
    for n in moving:
        set_joint(robot, Q_old, n, table[f"q_{n}"])
        V_old[:, robot.v_index(n)] = table[f"qd_{n}"]
    A_r = np.column_stack([np.gradient(table[f"qd_{n}"], t_old) for n in robot.prescribed]) \
        if robot.prescribed else np.zeros((len(t_old), 0))
    tau_old = np.column_stack([table[f"tau_{n}"] for n in names])
    a_old = problem.dynamics.accelerations(Q_old, V_old, tau_old, A_r, float(payload))
    q_old = np.column_stack([table[f"q_{n}"] for n in names])
    v_old = V_old[:, robot.vp]
    s_old, s = t_old / T_old, problem.t / T
    q, qs, qss = _quintic_hermite(s_old, q_old, v_old * T_old, a_old * T_old**2, s)
    d0 = _values(robot, problem.q_start, q[0]) - q[0]
    d1 = _values(robot, problem.q_goal, q[-1]) - q[-1]
    b, bs, bss = rest_to_rest(s, "quintic")
    q = q + np.outer(1 - b, d0) + np.outer(b, d1)
    qs, qss = qs + np.outer(bs, d1 - d0), qss + np.outer(bss, d1 - d0)
    Q, V, A = base.trajectory.Q.copy(), base.trajectory.V.copy(), base.accelerations.copy()
    for k, n in enumerate(names):
        set_joint(robot, Q, n, q[:, k])
    V[:, robot.vp], A[:, robot.vp] = qs / T, qss / T**2
    V[0, robot.vp] = V[-1, robot.vp] = 0.0
    return guess_from_motion(problem, Q, V, A)


def _quintic_hermite(x, y, dy, ddy, at):
    """Values and first two derivatives at ``at`` of the piecewise quintic through ``y``, ``dy`` and
    ``ddy`` at the breakpoints ``x`` (one column per joint)."""
    from scipy.interpolate import BPoly  # here: slow to import, used only here

    out = np.empty((3, len(at), y.shape[1]))
    for k in range(y.shape[1]):
        p = BPoly.from_derivatives(x, np.column_stack([y[:, k], dy[:, k], ddy[:, k]]))
        at_ = np.clip(at, x[0], x[-1])
        out[0, :, k], out[1, :, k], out[2, :, k] = p(at_), p.derivative(1)(at_), p.derivative(2)(at_)
    return out


def _values(robot, q: np.ndarray, near: np.ndarray) -> np.ndarray:
    """The planned joints' values in configuration ``q``; a continuous joint's angle on the turn
    nearest ``near``."""
    values = np.array([joint_values(robot, q[None], n)[0] for n in robot.planned])
    wrap = np.array([robot.model.joints[robot.joint_id(n)].nq == 2 for n in robot.planned])
    return np.where(wrap, near + np.angle(np.exp(1j * (values - near))), values)
