"""Forward and inverse dynamics with a point-mass payload, and their linearization (eq 11-19).

The state of the LP is ``X = (q_p, qd_p)`` of the planned joints (eq 12). Prescribed joints follow
their profile, so the planned accelerations solve the planned rows of the equation of motion
(eq 10) with the prescribed accelerations given::

    M_pp qdd_p = tau_p - rnea(q, qd, [0, qdd_r])_p          (eq 11 restricted to planned joints)

The payload ``m_L`` is a point mass at the payload frame's origin, added to the inertia of the
frame's parent joint, so every Pinocchio algorithm sees it exactly.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .robot import Robot


def unit_payload_model(model: pin.Model, frame_id: int) -> pin.Model:
    """A copy of ``model`` massless but for a 1 kg point at the origin of frame ``frame_id``: its RNEA
    is the payload's generalized force per kg (the point's share of any model's RNEA is linear in its
    mass)."""
    frame = model.frames[frame_id]
    unit = model.copy()
    for k in range(len(unit.inertias)):
        unit.inertias[k] = pin.Inertia.Zero()
    unit.inertias[frame.parentJoint] = pin.Inertia(1.0, frame.placement.translation, np.zeros((3, 3)))
    return unit


def carrying(bare: pin.Inertia, m: float, lever: np.ndarray) -> pin.Inertia:
    """A body's inertia ``bare`` with a point mass of ``m`` kg at ``lever`` in its frame."""
    return bare + pin.Inertia(float(m), lever, np.zeros((3, 3)))


class Dynamics:
    """Dynamics of a :class:`Robot` carrying a payload; loops over knots call Pinocchio only."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.model = robot.model.copy()
        self.data = self.model.createData()
        frame = self.model.frames[robot.payload_frame_id]
        self.payload_joint = frame.parentJoint
        self.payload_lever = frame.placement.translation.copy()
        self.bare_inertia = self.model.inertias[self.payload_joint].copy()
        self.gravity = self.model.gravity.linear.copy()
        self.vp, self.vr = robot.vp, robot.vr
        self.mass = 0.0
        self.unit_model = unit_payload_model(self.model, robot.payload_frame_id)
        self.unit_data = self.unit_model.createData()
        # the torques the held joints' motors give to keep them still (dlcc.held), where any is bounded
        from .held import HeldLoads

        self.held = HeldLoads(robot) if robot.held_lines else None

    def set_payload(self, m: float) -> None:
        """Carry a payload of ``m`` kg (m may be 0 or, for finite differences, slightly negative)."""
        if m != self.mass:
            self.model.inertias[self.payload_joint] = carrying(self.bare_inertia, m, self.payload_lever)
            self.mass = float(m)

    def payload_torque(self, q, v, a) -> np.ndarray:
        """Generalized force of a unit payload, ``J_L^T (a_L - g)`` with a_L its classical acceleration:
        the RNEA of the robot massless but for the unit payload."""
        return pin.rnea(self.unit_model, self.unit_data, q, v, a).copy()

    def _full_accelerations(self, a_p, A_r):
        """Accelerations of all moving joints, planned ones ``a_p`` (N, n), prescribed ``A_r``."""
        A = np.zeros((len(A_r), self.model.nv))
        A[:, self.vp], A[:, self.vr] = a_p, A_r
        return A

    def accelerations(self, Q, V, tau_p, A_r, m) -> np.ndarray:
        """Planned accelerations ``f(X, tau, m_L)`` of eq 11 at each knot, shape (N, n)."""
        self.set_payload(m)
        model, data, (rows, cols) = self.model, self.data, np.ix_(self.vp, self.vp)
        A0 = self._full_accelerations(np.zeros((len(Q), len(self.vp))), A_r)
        M = np.array([pin.crba(model, data, q) for q in Q])[:, rows, cols]
        bias = np.array([pin.rnea(model, data, q, v, a) for q, v, a in zip(Q, V, A0)])[:, self.vp]
        return np.linalg.solve(M, (tau_p - bias)[..., None])[..., 0]

    def _rnea_derivatives(self, Q, V, A, rows):
        """Rows ``rows`` of Pinocchio's RNEA derivatives at each knot, on the planned columns.

        Returns:
            dtau_dq, dtau_dv (N, r, n); M (N, r, n), the mass matrix, both triangles; the payload's
            generalized force per kg (N, r) (:meth:`payload_torque`).
        """
        N, nv = len(Q), self.model.nv
        dq, dv, M = (np.empty((N, nv, nv)) for _ in range(3))
        load = np.empty((N, nv))
        for k in range(N):  # Pinocchio per knot; the linear algebra is batched below
            dq[k], dv[k], M[k] = pin.computeRNEADerivatives(self.model, self.data, Q[k], V[k], A[k])
            load[k] = self.payload_torque(Q[k], V[k], A[k])
        M = np.triu(M) + np.swapaxes(np.triu(M, 1), 1, 2)  # Pinocchio may fill only the upper triangle
        ix = np.ix_(np.arange(N), rows, self.vp)
        return dq[ix], dv[ix], M[ix], load[:, rows]

    def linearize(self, Q, V, tau_p, A_r, m):
        """``f`` and its Jacobians at each knot, from Pinocchio's analytic RNEA derivatives.

        Differentiating ``rnea(q, qd, qdd)_p = tau_p`` at fixed prescribed motion gives
        ``df/dx = -M_pp^-1 d rnea_p/dx`` for x in (q_p, qd_p), ``df/dtau = M_pp^-1`` and
        ``df/dm_L = -M_pp^-1 (J_L^T (a_L - g))_p`` (the blocks of eq 15-17 divided by h).

        Returns:
            f (N, n), df_dq (N, n, n), df_dv (N, n, n), df_dtau (N, n, n), df_dm (N, n).
        """
        f = self.accelerations(Q, V, tau_p, A_r, m)
        return (f,) + self._acceleration_jacobians(Q, V, f, A_r, self.vp)[:4]

    def _acceleration_jacobians(self, Q, V, f, A_r, rows):
        """The planned accelerations' Jacobians (fq, fv, ftau, fm) and the RNEA derivatives of
        ``rows`` at the motion with planned accelerations ``f``."""
        N, n = f.shape
        A = self._full_accelerations(f, A_r)
        planned = np.array_equal(rows, self.vp)
        dq, dv, M, load = self._rnea_derivatives(Q, V, A, self.vp if planned else np.r_[self.vp, rows])
        rhs = np.empty((N, n, 3 * n + 1))
        rhs[:, :, :n], rhs[:, :, n: 2 * n] = -dq[:, :n], -dv[:, :n]
        rhs[:, :, 2 * n: 3 * n] = np.eye(n)
        rhs[:, :, -1] = -load[:, :n]
        X = np.linalg.solve(M[:, :n], rhs)
        rest = (dq, dv, M, load) if planned else (dq[:, n:], dv[:, n:], M[:, n:], load[:, n:])
        return (X[:, :, :n], X[:, :, n: 2 * n], X[:, :, 2 * n: 3 * n], X[:, :, -1]) + rest

    def torque_linearize(self, Q, V, tau_p, A_r, m, rows, flow: bool = False):
        """Torques of the joints at velocity indices ``rows`` along the motion the planned torques
        produce (planned accelerations ``f``, prescribed ``A_r``), and their Jacobians.

        ``tau_r = rnea(q, qd, [f, A_r])_r``, so by the chain rule through ``f``:
        ``dtau_r/dx = d rnea_r/dx + M_rp df/dx`` for x in (q_p, qd_p), ``dtau_r/dtau_p = M_rp df/dtau``
        and ``dtau_r/dm_L = (J_L^T (a_L - g))_r + M_rp df/dm_L``.

        Returns:
            tau_r (N, r), dtau_dq (N, r, n), dtau_dv (N, r, n), dtau_dtau (N, r, n), dtau_dm (N, r); with
            ``flow``, then the planned accelerations and their Jacobians (f, fq, fv, ftau, fm) too.
        """
        rows = np.asarray(rows, dtype=int)
        f, fq, fv, ftau, fm, dq, dv, M, load = self._torque_rows(Q, V, tau_p, A_r, m, rows)
        tau = self.inverse_dynamics(Q, V, self._full_accelerations(f, A_r), m)[:, rows]
        out = (tau, dq + M @ fq, dv + M @ fv, M @ ftau, load + np.einsum("kri,ki->kr", M, fm))
        return out + ((f, fq, fv, ftau, fm),) if flow else out

    def _torque_rows(self, Q, V, tau_p, A_r, m, rows):
        """The planned accelerations ``f``, their Jacobians (fq, fv, ftau, fm), and the RNEA
        derivatives (dq, dv, M, load) of the joints at velocity indices ``rows``."""
        f = self.accelerations(Q, V, tau_p, A_r, m)
        return (f,) + self._acceleration_jacobians(Q, V, f, A_r, rows)

    def inverse_dynamics(self, Q, V, A, m) -> np.ndarray:
        """Joint torques of all moving joints along a motion, shape (N, nv)."""
        self.set_payload(m)
        return np.array([pin.rnea(self.model, self.data, Q[k], V[k], A[k]) for k in range(len(Q))])

    def inputs(self, Q, V, A, m):
        """Torque slots (N, nv) that produce a motion: the joint torques (a wheeled base's differ);
        and the base's lateral force (None without a wheeled base)."""
        return self.inverse_dynamics(Q, V, A, m), None

    def slot_speeds(self, Q, V):
        """The speeds (N, nv) in each torque slot's line ``|tau + K2*qd| <= K1``: the joint rates."""
        return np.asarray(V)

    def static_torques(self, q):
        """Torque to hold configuration ``q`` at rest: ``tau = g0 + m_L * gL``; returns (g0, gL)."""
        self.set_payload(0.0)
        zero = np.zeros(self.model.nv)
        g0 = pin.rnea(self.model, self.data, q, zero, zero)
        return g0, self.payload_torque(q, zero, zero)
