"""Dynamics of a robot on a differential drive: the rolling constraint held by its multiplier.

With the configuration ``q = (x, y, yaw, arm)``, the wheel torques ``u`` in the torque slots of x
and y (the slot of yaw unused) and the arm's torques in theirs, the planned accelerations ``a_p``
and the multiplier solve the KKT system of the planned rows of the constrained equation of motion,
the prescribed joints' accelerations ``a_r`` given (as in :mod:`dlcc.dynamics`)::

    M_pp a_p - J_c^T lambda = B(yaw) u - rnea(q, qd, [0, a_r])_p,     J_c a_p = gamma

(``J_c = (-sin yaw, cos yaw, x_a, 0 ..)`` of eq 3 on the planned joints, ``gamma = -Jd_c qd =
yawd (cos yaw xd + sin yaw yd)``; prescribed joints are arm joints, so J_c has no column of
theirs). Its Jacobians follow by differentiating both rows, with Pinocchio's analytic RNEA
derivatives at the constrained accelerations; the constraint's own terms depend only on yaw and
the base rates.

The wheels are welded in the model, which carries their mass; their spin is not a coordinate.
A wheel of spin inertia ``I_k`` needs ``I_k phidd_k`` of its torque to spin up, so the base
feels ``B (u - I phidd)``, with ``phidd = B^T a_b + phidd_0`` (the spin is ``B^T qd_b``, ``B``
the input map; ``phidd_0`` :meth:`DiffDrive.spin_rate_change`). Moved to the left, the base's
mass matrix gains ``B I B^T`` (``I_k / r^2`` of forward mass and ``I_k (y_k / r)^2`` of yaw
inertia) and its bias ``B I phidd_0``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .base import DiffDrive
from .dynamics import Dynamics
from .robot import Robot


class WheeledDynamics(Dynamics):
    """:class:`Dynamics` of a :class:`Robot` on a :class:`DiffDrive` (its ``robot.drive``)."""

    def __init__(self, robot: Robot):
        super().__init__(robot)
        self.drive: DiffDrive = robot.drive
        if list(self.vp[:3]) != [0, 1, 2]:
            from .errors import InputError

            raise InputError("a diff_drive base needs base_x, base_y and base_yaw planned.")

    # -- the constraint and the input map, batched over knots -------------------------------

    def _constraint(self, Q, V):
        """J_c (N, nv) on all moving joints and gamma (N,)."""
        yaw = Q[:, 2]
        c, s = np.cos(yaw), np.sin(yaw)
        J = np.zeros((len(Q), self.model.nv))
        J[:, 0], J[:, 1], J[:, 2] = -s, c, self.drive.axle_x
        gamma = V[:, 2] * (c * V[:, 0] + s * V[:, 1])
        return J, gamma

    def generalized_forces(self, Q, U):
        """Generalized forces of the torque slots ``U`` (N, k), the base's first: wheels on x, y, yaw;
        arm as is."""
        F = np.array(U, float, copy=True)
        F[:, :3] = np.einsum("kaw,kw->ka", self.drive.input_map(Q[:, 2]), U[:, :2])
        return F

    def _kkt(self, Q, J):
        """The KKT matrices (N, n+1, n+1) on the planned joints, J the planned columns of J_c; the
        base's block holds the wheels' spin inertia ``B I B^T``."""
        ix = np.ix_(self.vp, self.vp)
        M = np.array([pin.crba(self.model, self.data, q) for q in Q])
        M = (np.triu(M) + np.swapaxes(np.triu(M, 1), 1, 2))[:, ix[0], ix[1]]
        B = self.drive.input_map(Q[:, 2])
        M[:, :3, :3] += np.einsum("naw,w,nbw->nab", B, self.drive.spin_inertia, B)
        N, n = J.shape
        K = np.zeros((N, n + 1, n + 1))
        K[:, :n, :n], K[:, :n, n], K[:, n, :n] = M, -J, J
        return K

    def _spin_torques(self, Q, V, A_b):
        """Generalized forces on (x, y, yaw) that spin the wheels at the base accelerations ``A_b``
        (N, 3): ``B I phidd``, shape (N, 3)."""
        B = self.drive.input_map(Q[:, 2])
        phidd = np.einsum("naw,na->nw", B, A_b) + self.drive.spin_rate_change(Q, V)
        return np.einsum("naw,nw->na", B, self.drive.spin_inertia * phidd)

    def _prescribed(self, Q, A_r):
        """The prescribed accelerations (N, r); None for none."""
        return np.zeros((len(Q), len(self.vr))) if A_r is None else A_r

    def _solve(self, Q, V, tau_p, A_r, m):
        """Planned accelerations (N, n), multiplier (N,), KKT matrices and planned J_c."""
        self.set_payload(m)
        J, gamma = self._constraint(Q, V)
        J = J[:, self.vp]
        A0 = self._full_accelerations(np.zeros((len(Q), len(self.vp))), self._prescribed(Q, A_r))
        bias = np.array([pin.rnea(self.model, self.data, q, v, a) for q, v, a in zip(Q, V, A0)])[:, self.vp]
        K = self._kkt(Q, J)
        bias[:, :3] += self._spin_torques(Q, V, np.zeros((len(Q), 3)))
        rhs = np.hstack([self.generalized_forces(Q, tau_p) - bias, gamma[:, None]])
        x = np.linalg.solve(K, rhs[..., None])[..., 0]
        return x[:, :-1], x[:, -1], K, J

    def accelerations(self, Q, V, tau_p, A_r, m) -> np.ndarray:
        return self._solve(Q, V, tau_p, A_r, m)[0]

    def lateral_force(self, Q, V, tau_p, A_r, m) -> np.ndarray:
        """The floor's lateral force on the axle [N] (the multiplier of eq 3), shape (N,)."""
        return self._solve(Q, V, tau_p, A_r, m)[1]

    def _jacobians(self, Q, V, tau_p, A_r, m, rows=()):
        """``f``, its Jacobians (fq, fv, ftau, fm), and the RNEA derivatives (dq, dv, M, load) of
        the joints at velocity indices ``rows`` on the planned columns."""
        a, lam, K, _ = self._solve(Q, V, tau_p, A_r, m)
        N, n = a.shape
        A = self._full_accelerations(a, self._prescribed(Q, A_r))
        dq, dv, M, load = self._rnea_derivatives(Q, V, A, np.r_[self.vp, np.asarray(rows, dtype=int)])
        yaw = Q[:, 2]
        c, s = np.cos(yaw), np.sin(yaw)
        B = self.drive.input_map(yaw)                          # (N, 3, 2)
        force = (self.drive.sense / self.drive.radius * tau_p[:, :2]).sum(1)   # forward force [N]
        rhs = np.zeros((N, n + 1, 3 * n + 1))
        # q: minus d(rnea - B u - J^T lambda)/dq; B's and J's rows turn with the yaw.
        rhs[:, :n, :n] = -dq[:, :n]
        rhs[:, 0, 2] += -s * force - c * lam
        rhs[:, 1, 2] += c * force - s * lam
        # J a = gamma: d/dyaw of (J a - gamma)
        xd, yd, wd = V[:, 0], V[:, 1], V[:, 2]
        rhs[:, n, 2] = -(-c * a[:, 0] - s * a[:, 1]) + wd * (-s * xd + c * yd)
        # v
        rhs[:, :n, n: 2 * n] = -dv[:, :n]
        rhs[:, n, n + 0], rhs[:, n, n + 1], rhs[:, n, n + 2] = wd * c, wd * s, c * xd + s * yd
        # u
        rhs[:, :3, 2 * n: 2 * n + 2] = B
        rhs[:, 3:n, 2 * n + 3: 3 * n] = np.eye(n - 3)
        # the wheels' spin: B I (B^T a_b + phidd_0), B and phidd_0 turning with the yaw, phidd_0 linear in v
        I, g = self.drive.spin_inertia, self.drive.sense / self.drive.radius
        phidd = np.einsum("naw,na->nw", B, a[:, :3]) + self.drive.spin_rate_change(Q, V)
        dB = np.stack([-s[:, None] * g, c[:, None] * g, np.zeros((N, 2))], 1)      # dB/dyaw
        lat = -s * xd + c * yd
        dphidd_yaw = np.einsum("naw,na->nw", dB, a[:, :3]) + g * (wd * (-c * xd - s * yd))[:, None]
        rhs[:, :3, 2] -= np.einsum("naw,nw->na", dB, I * phidd) + np.einsum("naw,nw->na", B, I * dphidd_yaw)
        dphidd_v = g[None, :, None] * np.stack([-s * wd, c * wd, lat], -1)[:, None, :]   # (N, 2, 3)
        rhs[:, :3, n: n + 3] -= np.einsum("naw,nwb->nab", B, I[:, None] * dphidd_v)
        # m
        rhs[:, :n, -1] = -load[:, :n]
        X = np.linalg.solve(K, rhs)[:, :n]
        return (a, X[:, :, :n], X[:, :, n: 2 * n], X[:, :, 2 * n: 3 * n], X[:, :, -1],
                dq[:, n:], dv[:, n:], M[:, n:], load[:, n:])

    def linearize(self, Q, V, tau_p, A_r, m):
        return self._jacobians(Q, V, tau_p, A_r, m)[:5]

    def _torque_rows(self, Q, V, tau_p, A_r, m, rows):
        """:meth:`Dynamics._torque_rows` on the constraint: the rolling constraint's force has no
        arm component, so ``tau_r = rnea(q, qd, [f, A_r])_r`` as on a fixed base."""
        return self._jacobians(Q, V, tau_p, A_r, m, rows)

    # -- what the lines bound --------------------------------------------------------------

    def inputs(self, Q, V, A, m):
        """Torque slots (N, nv) of all moving joints that produce the motion (Q, V, A) on the
        constraint, and the lateral force (N,): the base rows of ``rnea = B u + J_c^T lambda`` solved
        for (u_right, u_left, lambda); the arm's slots, prescribed joints' too, their inverse dynamics."""
        tau = self.inverse_dynamics(Q, V, A, m)
        tau[:, :3] += self._spin_torques(Q, V, A[:, :3])
        J, _ = self._constraint(Q, V)
        G = np.concatenate([self.drive.input_map(Q[:, 2]), J[:, :3, None]], axis=2)  # (N, 3, 3)
        x = np.linalg.solve(G, tau[:, :3, None])[..., 0]
        U = tau.copy()
        U[:, :2], U[:, 2] = x[:, :2], 0.0
        return U, x[:, 2]

    def slot_speeds(self, Q, V):
        """The speeds of the torque slots' lines (N, n): the wheels' spins in the slots of x and y."""
        out = np.array(V, float, copy=True)
        out[:, :2], out[:, 2] = self.drive.wheel_speeds(Q, V), 0.0
        return out
