"""Tip-over as LP rows: the ZMP in the support polygon, shrunk by the margin, at the torque knots.

The ZMP ``p_j`` of torque knot j (:func:`dlcc.tipover.zmp`, in the root frame) depends on the
planned state, on the torques through the accelerations ``f(X, tau, m_L)`` and on the payload.
Each edge ``a_k . p <= b_k`` of the polygon gives a row, linearized about the iterate::

    a_k . (p_j + P_X dX_j + P_u dtau_j + P_m dm_L) - s_jk <= b_k - margin,     s_jk >= 0

``P`` chains the ZMP's own derivatives in ``(q, qd, qdd, m_L)`` (central differences of the
ZMP function: it is a ratio of RNEA's floor wrench, smooth and cheap) with the analytic
Jacobians of the accelerations (:meth:`Dynamics.linearize`). The relaxation ``s`` is priced like
the prescribed joints' (:mod:`.prescribed`): an exact penalty, so an initial guess that tips is
repaired, and the merit carries the same term on the true violation.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from ..tipover import zmp
from ..trajectory import Trajectory
from .lp import knot_rows

TOLERANCE = 1e-5   # m: how far the ZMP may pass the shrunk polygon at a knot and still meet it
STEP = 1e-6        # central-difference step on q, qd, qdd (rad, m, per s, per s^2) and m_L (kg)
PRICE_LENGTH = 0.01  # m: a violation of this much is priced like the robot's mass times the defect weight


@dataclass
class TipOverLinearization:
    """The edges' rows at the torque knots about an iterate.

    Attributes:
        value: ``A p_j - (b - margin)`` at the iterate (K, E): positive where violated.
        dX: Jacobian of ``A p_j`` on ``dX_j`` (K, E, 2n).
        dtau: on ``dtau_j`` (K, E, n).
        dm: on ``dm_L`` (K, E).
        weight: Objective per metre of relaxation.
    """

    value: np.ndarray
    dX: np.ndarray
    dtau: np.ndarray
    dm: np.ndarray
    weight: float


class TipOver:
    """The ZMP of a problem along an iterate, its violations, and the LP rows that bound it.

    Args:
        problem: The resolved problem with its ``support`` polygon.
        tau_knots: Knots that carry a torque (the transcription's).
    """

    def __init__(self, problem, tau_knots: int):
        self.support = problem.support
        self.dyn, self.robot = problem.dynamics, problem.robot
        self.vp = self.robot.vp
        self.K = int(tau_knots)
        self.A_r = problem.profile_a[: self.K]
        self.edges = len(self.support.b)
        self.robot_mass = float(pin.computeTotalMass(self.robot.model))

    @property
    def size(self) -> int:
        """Relaxation variables of the LP: one per torque knot and edge."""
        return self.K * self.edges

    def _full(self, f, A_r):
        A = np.zeros((len(f), self.robot.model.nv))
        A[:, self.vp], A[:, self.robot.vr] = f, A_r
        return A

    def points(self, traj: Trajectory) -> np.ndarray:
        """The ZMP (K, 2) in the root frame at the torque knots."""
        K = self.K
        Q, V, tau, m = traj.Q[:K], traj.V[:K], traj.tau[:K], traj.mass
        f = self.dyn.accelerations(Q, V, tau, self.A_r, m)
        return zmp(self.dyn, Q, V, self._full(f, self.A_r), m, self.support.z)

    def margins(self, traj: Trajectory) -> np.ndarray:
        """The ZMP's distance inside the polygon at the torque knots (K,) [m]."""
        return self.support.margins(self.points(traj))

    def violation(self, traj: Trajectory) -> np.ndarray:
        """``A p - (b - margin)`` at the torque knots (K, E), positive where the ZMP passes an edge."""
        s = self.support
        return self.points(traj) @ s.A.T - (s.b - s.margin)

    def penalty(self, traj: Trajectory, defect_weight: float) -> float:
        """The merit's price of the violation (the LP's on ``s``)."""
        return float(self._weight(defect_weight) * np.maximum(self.violation(traj), 0.0).sum())

    def met(self, traj: Trajectory) -> bool:
        return bool(np.all(self.violation(traj) <= TOLERANCE))

    def _weight(self, defect_weight: float) -> float:
        """Merit per metre of violation: the defect weight times the robot's mass per PRICE_LENGTH."""
        return defect_weight * self.robot_mass / PRICE_LENGTH

    def jacobians(self, Q, V, A, m):
        """Central differences of the ZMP (N, 2) on the planned q, qd, qdd (N, 2, n each) and m (N, 2)."""
        model, dyn, z, vp = self.robot.model, self.dyn, self.support.z, self.vp
        N, n = len(Q), len(vp)
        Pq, Pv, Pa = (np.empty((N, 2, n)) for _ in range(3))
        for i, col in enumerate(vp):
            e = np.zeros(model.nv)
            e[col] = STEP
            Qp = np.array([pin.integrate(model, q, e) for q in Q])
            Qm = np.array([pin.integrate(model, q, -e) for q in Q])
            Pq[:, :, i] = (zmp(dyn, Qp, V, A, m, z) - zmp(dyn, Qm, V, A, m, z)) / (2 * STEP)
            Pv[:, :, i] = (zmp(dyn, Q, V + e, A, m, z) - zmp(dyn, Q, V - e, A, m, z)) / (2 * STEP)
            Pa[:, :, i] = (zmp(dyn, Q, V, A + e, m, z) - zmp(dyn, Q, V, A - e, m, z)) / (2 * STEP)
        Pm = (zmp(dyn, Q, V, A, m + STEP, z) - zmp(dyn, Q, V, A, m - STEP, z)) / (2 * STEP)
        return Pq, Pv, Pa, Pm

    def linearize(self, traj: Trajectory, defect_weight: float) -> TipOverLinearization:
        """The rows about ``traj`` in the LP's step variables."""
        K, s = self.K, self.support
        Q, V, tau, m = traj.Q[:K], traj.V[:K], traj.tau[:K], traj.mass
        f, fq, fv, fu, fm = self.dyn.linearize(Q, V, tau, self.A_r, m)
        A = self._full(f, self.A_r)
        p = zmp(self.dyn, Q, V, A, m, s.z)
        Pq, Pv, Pa, Pm = self.jacobians(Q, V, A, m)
        dq = Pq + np.einsum("kan,knj->kaj", Pa, fq)
        dv = Pv + np.einsum("kan,knj->kaj", Pa, fv)
        du = np.einsum("kan,knj->kaj", Pa, fu)
        dm = Pm + np.einsum("kan,kn->ka", Pa, fm)
        E = s.A
        return TipOverLinearization(p @ E.T - (s.b - s.margin),
                                    np.einsum("ea,kaj->kej", E, np.concatenate([dq, dv], 2)),
                                    np.einsum("ea,kaj->kej", E, du), dm @ E.T, self._weight(defect_weight))

    def corrected(self, lin: TipOverLinearization, layout, x, candidate: Trajectory) -> TipOverLinearization:
        """Second-order correction: the rows shifted by what the step ``x`` really leaves."""
        dq, dv, dtau, dm, _, _ = layout.unpack(x)
        K = self.K
        predicted = lin.value + np.einsum("kei,ki->ke", lin.dX, np.hstack([dq, dv])[:K]) \
            + np.einsum("kei,ki->ke", lin.dtau, dtau[:K]) + lin.dm * dm
        return replace(lin, value=lin.value + (self.violation(candidate) - predicted))


def tipover_rows(layout, lin: TipOverLinearization):
    """The LP rows (inequality cone, ``A z <= b``) and the relaxation's cost.

    Returns:
        ``(rows, cols, vals, rhs)`` with local row indices, and ``(cols, cost)`` of the objective on ``s``.
    """
    K, E = lin.dX.shape[:2]
    j, k = np.meshgrid(np.arange(K), np.arange(E), indexing="ij")
    j, k = j.ravel(), k.ravel()
    rows, cols, slope = knot_rows(layout, j, k, lin.dX, lin.dtau, lin.dm, layout.zeta)
    block = (rows, cols, np.r_[slope, -np.ones(len(j))], -lin.value[j, k])
    every = layout.zeta + np.arange(K * E)
    return block, (every, np.full(K * E, lin.weight))
