"""The wheels' torque-speed lines of a differential drive, as LP rows.

The wheel torques ``u_k`` sit in the torque slots of base_x (right) and base_y (left); their
lines are eq 36-37 with the wheel's spin for the speed::

    -K1 <= u_k + K2 phid_k(yaw, xd, yd, yawd) <= K1,    phid_k = s_k (cos yaw xd + sin yaw yd - y_k yawd) / r

linearized at the torque knots (the spin is linear in the rates; its yaw derivative is the
lateral velocity, zero on the constraint, so the rows are exact there). The slot of base_yaw
carries no torque: equality rows hold it at zero.

The dynamics keep the rolling constraint along each interval's flow (:mod:`dlcc.wheeled`), but
the defect rows are met only to their tolerance, which would let a knot's velocity slip by as
much. Equality rows put every knot on the constraint, linearized (eq 3)::

    slip_j + (-cos yaw xd - sin yaw yd) dyaw_j - sin yaw dxd_j + cos yaw dyd_j + x_a dyawd_j = 0
"""

from __future__ import annotations

import numpy as np

from ..trajectory import Trajectory


def wheel_rows(layout, traj: Trajectory, robot):
    """The LP rows of the wheels' lines and of the unused slot.

    Args:
        layout: The LP's :class:`~dlcc.optimize.transcription.Layout` (base_x, base_y, base_yaw
            are the first three planned joints).
        traj: The current iterate.
        robot: The :class:`~dlcc.robot.Robot` with its ``drive``.

    Returns:
        ``(eq, ineq)``: lists of ``(rows, cols, vals, rhs)`` blocks, local row indices.
    """
    drive, n, nx, K = robot.drive, layout.n, layout.nx, layout.tau_knots
    Q, V = traj.Q[:K], traj.V[:K]
    speed = drive.wheel_speeds(Q, V)                       # (K, 2)
    D = drive.wheel_speed_jacobian(Q, V)                   # (K, 2, 4) on (yaw, xd, yd, yawd)
    K1, K2 = robot.K1(["base_x", "base_y"]), robot.K2(["base_x", "base_y"])
    line = traj.tau[:K, :2] + K2 * speed                   # (K, 2)
    j, w = np.meshgrid(np.arange(K), np.arange(2), indexing="ij")
    j, w = j.ravel(), w.ravel()
    count = len(j)
    state = layout.X + j[:, None] * nx + np.array([2, n + 0, n + 1, n + 2])[None, :]
    cols = np.hstack([state, (layout.tau + j * n + w)[:, None]])
    vals = np.hstack([K2[w, None] * D[j, w], np.ones((count, 1))])
    widen = []
    if layout.relax:  # diagnosing: each wheel's line widened by the sigma of its slot
        cols = np.hstack([cols, (layout.sigma + w)[:, None]])
        widen = [np.full((count, 1), -1.0)]
    rows = np.repeat(np.arange(count), cols.shape[1])
    ineq = [(rows, cols.ravel(), np.hstack([vals] + widen).ravel(), (K1[w] - line[j, w])),
            (rows, cols.ravel(), np.hstack([-vals] + widen).ravel(), (K1[w] + line[j, w]))]
    unused = layout.tau + np.arange(K) * n + 2
    eq = [(np.arange(K), unused, np.ones(K), -traj.tau[:K, 2])]
    knots = np.arange(1, layout.m + 1)  # knot 0 is the start, at rest
    Qk, Vk = traj.Q[knots], traj.V[knots]
    yaw = Qk[:, 2]
    c, s = np.cos(yaw), np.sin(yaw)
    coef = np.stack([-c * Vk[:, 0] - s * Vk[:, 1], -s, c, np.full(len(knots), drive.axle_x)], 1)
    cols = layout.X + knots[:, None] * nx + np.array([2, n + 0, n + 1, n + 2])[None, :]
    eq.append((np.repeat(np.arange(len(knots)), 4), cols.ravel(), coef.ravel(), -drive.slip(Qk, Vk)))
    return eq, ineq


def velocity_projection(drive, yaw, V):
    """Velocities put back on the rolling constraint: ``v - J_c (J_c v) / |J_c|^2`` at each yaw.

    An integrator keeps the constraint only to its order; the transcription projects the end
    state of each interval's flow (rk4 :class:`~dlcc.optimize.transcription.Shooting`), so the
    knots, held on the constraint by the rows above, can meet the flow to the defect tolerance at
    any interval length.

    Args:
        yaw: Base yaw at each interval's end, shape (N,).
        V: Planned velocities there, shape (N, n) (base_x, base_y, base_yaw first).

    Returns:
        The projected velocities (N, n), their Jacobian on V (N, n, n) and on the yaw (N, n).
    """
    N, n = V.shape
    c, s = np.cos(yaw), np.sin(yaw)
    J = np.zeros((N, n))
    J[:, 0], J[:, 1], J[:, 2] = -s, c, drive.axle_x
    dJ = np.zeros((N, n))
    dJ[:, 0], dJ[:, 1] = -c, -s
    norm = 1.0 + drive.axle_x**2
    slip = np.einsum("ki,ki->k", J, V)
    out = V - J * (slip / norm)[:, None]
    dV = np.eye(n)[None] - np.einsum("ki,kj->kij", J, J) / norm
    dyaw = -(dJ * slip[:, None] + J * np.einsum("ki,ki->k", dJ, V)[:, None]) / norm
    return out, dV, dyaw
