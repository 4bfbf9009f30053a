"""The wheels' torque-speed lines of a differential drive, as LP rows.

The wheel torques ``u_k`` sit in the torque slots of base_x (right) and base_y (left); their
lines are eq 36-37 with the wheel's spin for the speed::

    -K1 <= u_k + K2 phid_k(yaw, xd, yd, yawd) <= K1,    phid_k = s_k (cos yaw xd + sin yaw yd - y_k yawd) / r

linearized at the torque knots (the spin is linear in the rates; its yaw derivative is the
lateral velocity, zero on the constraint, so the rows are exact there). The slot of base_yaw
carries no torque: equality rows hold it at zero.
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
    rows = np.repeat(np.arange(count), 5)
    ineq = [(rows, cols.ravel(), vals.ravel(), (K1[w] - line[j, w])),
            (rows, cols.ravel(), -vals.ravel(), (K1[w] + line[j, w]))]
    unused = layout.tau + np.arange(K) * n + 2
    eq = [(np.arange(K), unused, np.ones(K), -traj.tau[:K, 2])]
    return eq, ineq
