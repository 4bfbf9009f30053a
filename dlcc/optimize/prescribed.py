"""Torque-speed lines of the prescribed joints: eq 36-37 on the torque their profile needs.

A prescribed joint has no torque variable. It follows its profile with the torque the motion
needs, ``tau_r = rnea(q, qd, [f(X, tau_p, m_L), qdd_r])_r``: a function of the planned state, the
planned torques (through the planned accelerations ``f`` of eq 11) and the payload. Its line
``-K1 <= tau_r + K2*qd_r <= K1`` (``qd_r`` known from the profile) is linearized at the torque
knots in the LP's step variables::

    -K1 - s_jr <= tau_r + K2 qd_r + T_X dX_j + T_u dtau_j + T_m dm_L <= K1 + s_jr,   s_jr >= 0

with ``T`` from Pinocchio's analytic RNEA derivatives (:meth:`Dynamics.torque_linearize`). The
relaxation ``s`` is priced in the objective like the virtual control (``w_d / K1`` per unit), so
the LP stays feasible from an iterate whose prescribed torques break their lines (a planned
joint's torque is clipped into its line; a prescribed one has nothing to clip); the price is an
exact penalty, so ``s`` vanishes once the lines can be met, and the merit carries the same term
on the true excess.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..trajectory import Trajectory
from .lp import knot_rows

TOLERANCE = 1e-6  # fraction of K1 a prescribed torque may pass its line at a knot and still meet it


@dataclass
class PrescribedLinearization:
    """The prescribed joints' lines at the torque knots, linearized about an iterate.

    Attributes:
        line: ``tau_r + K2*qd_r`` at the iterate, shape (K, r).
        dX: Jacobian on the planned ``dX_j = (dq_j, dqd_j)`` of the same knot, shape (K, r, 2n).
        dtau: Jacobian on the planned ``dtau_j``, shape (K, r, n).
        dm: Jacobian on ``dm_L``, shape (K, r).
        K1: Stall torques (r,).
        weight: Objective per unit of relaxation [merit per N*m or N], shape (r,).
    """

    line: np.ndarray
    dX: np.ndarray
    dtau: np.ndarray
    dm: np.ndarray
    K1: np.ndarray
    weight: np.ndarray


class PrescribedTorques:
    """The bounded prescribed joints of a problem, and its held joints whose motors are bounded
    (:mod:`dlcc.held`, still: ``|tau_h| <= K1``): their torques along an iterate, how far those leave
    the lines, and the LP rows that bound them.

    Args:
        problem: The resolved problem (its dynamics, profiles and bounded prescribed joints).
        tau_knots: Knots that carry a torque (the transcription's).
    """

    def __init__(self, problem, tau_knots: int):
        robot = problem.robot
        self.names = list(problem.bounded_prescribed)
        self.rows = np.array([robot.v_index(n) for n in self.names], dtype=int)
        self.dyn, self.vp = problem.dynamics, robot.vp
        self.held = self.dyn.held  # the held joints, still: their lines are |tau_h| <= K1 (dlcc.held)
        held = self.held.names if self.held is not None else []
        self.K1 = np.r_[robot.K1(self.names), self.held.K1 if held else []]
        self.K2 = np.r_[robot.K2(self.names), np.zeros(len(held))]
        self.names += held
        self.K = int(tau_knots)
        self.A_r = problem.profile_a[: self.K]

    @property
    def size(self) -> int:
        """Relaxation variables of the LP: one per torque knot and joint."""
        return self.K * len(self.names)

    def _knots(self, traj: Trajectory):
        K = self.K
        return traj.Q[:K], traj.V[:K], traj.tau[:K], self.A_r, traj.mass

    def torques(self, traj: Trajectory) -> np.ndarray:
        """Torques [N*m or N] the prescribed joints need at the torque knots, then the held joints', (K, r)."""
        Q, V, tau, A_r, m = self._knots(traj)
        A = self.dyn._full_accelerations(self.dyn.accelerations(Q, V, tau, A_r, m), A_r)
        own = self.dyn.inverse_dynamics(Q, V, A, m)[:, self.rows] if len(self.rows) else np.zeros((len(Q), 0))
        return own if self.held is None else np.hstack([own, self.held.torques(Q, V, A, m)])

    def speeds(self, traj: Trajectory) -> np.ndarray:
        """The speeds in the lines at the torque knots, (K, r): the prescribed joints', the held ones' 0."""
        own = traj.V[: self.K, self.rows]
        return own if self.held is None else np.hstack([own, np.zeros((len(own), len(self.held.names)))])

    def excess(self, traj: Trajectory) -> np.ndarray:
        """How far each prescribed torque passes its line at each torque knot (negative inside), (K, r)."""
        return np.abs(self.torques(traj) + self.K2 * self.speeds(traj)) - self.K1

    def penalty(self, traj: Trajectory, defect_weight: float) -> float:
        """The merit's price of the excess, ``w_d sum max(excess, 0) / K1`` (the LP's on ``s``)."""
        return float(np.sum(defect_weight / self.K1 * np.maximum(self.excess(traj), 0.0)))

    def met(self, traj: Trajectory) -> bool:
        """Every prescribed torque within its line at the knots (to TOLERANCE of K1)."""
        return bool(np.all(self.excess(traj) <= TOLERANCE * self.K1))

    def linearize(self, traj: Trajectory, defect_weight: float) -> PrescribedLinearization:
        """The lines about ``traj`` in the LP's step variables."""
        Q, V, tau, A_r, m = knots = self._knots(traj)
        parts, flow = [], None
        if len(self.rows):
            *own, flow = self.dyn.torque_linearize(*knots, self.rows, flow=True)
            parts.append(own)
        if self.held is not None:  # through the same planned accelerations
            parts.append(self.held.torque_linearize(self.dyn, Q, V, A_r, m, flow or self.dyn.linearize(*knots)))
        tau, Tq, Tv, Tu, Tm = (np.concatenate(p, axis=1) for p in zip(*parts))
        line = tau + self.K2 * self.speeds(traj)
        return PrescribedLinearization(line, np.concatenate([Tq, Tv], axis=2), Tu, Tm, self.K1,
                                       defect_weight / self.K1)

    def corrected(self, lin: PrescribedLinearization, layout, x, candidate: Trajectory) -> PrescribedLinearization:
        """Second-order correction: the lines shifted by what the step ``x`` really leaves (the
        candidate's true lines minus their linear prediction), as the defects are."""
        dq, dv, dtau, dm, _, _ = layout.unpack(x)
        K = self.K
        predicted = lin.line + np.einsum("kri,ki->kr", lin.dX, np.hstack([dq, dv])[:K]) \
            + np.einsum("kri,ki->kr", lin.dtau, dtau[:K]) + lin.dm * dm
        true = self.torques(candidate) + self.K2 * self.speeds(candidate)
        return replace(lin, line=lin.line + (true - predicted))


def prescribed_rows(layout, lin: PrescribedLinearization, reach=None):
    """The LP rows of the linearized lines (inequality cone, ``A z <= b``) and the relaxation's cost.

    Args:
        layout: The LP's :class:`~dlcc.optimize.transcription.Layout`; its relaxation columns
            ``layout.rho ..`` are ``s``, knot-major.
        lin: The lines about the current iterate.
        reach: Largest step of each of the first ``layout.e`` variables (the trust region, radius
            times scale), or None. A row the linearized torque cannot reach from inside the trust
            region is left out: it holds at every step the LP may take, so the optimum is the same.

    Returns:
        ``[(rows, cols, vals, rhs), ...]`` two blocks (upper and lower side, local row indices),
        and ``(cols, cost)`` of the objective on ``s``.
    """
    K, r, nx = lin.dX.shape
    n = lin.dtau.shape[2]
    keep = np.ones((K, r), dtype=bool)
    if reach is not None:
        sX = reach[layout.X: layout.X + K * nx].reshape(K, 1, nx)
        sT = reach[layout.tau: layout.tau + K * n].reshape(K, 1, n)
        span = (np.abs(lin.dX) * sX).sum(2) + (np.abs(lin.dtau) * sT).sum(2) + np.abs(lin.dm) * reach[layout.mass]
        keep = np.abs(lin.line) + span >= (1.0 - 1e-6) * lin.K1
    j, k = np.nonzero(keep)  # knot and joint of each kept row
    rows, cols, slope = knot_rows(layout, j, k, lin.dX, lin.dtau, lin.dm, layout.rho)
    relax = -np.ones(len(j))
    K1, line = lin.K1[k], lin.line[j, k]
    blocks = [(rows, cols, np.r_[slope, relax], K1 - line),      # eq 36
              (rows, cols, np.r_[-slope, relax], K1 + line)]     # eq 37
    every = layout.rho + np.arange(K * r)
    return blocks, (every, np.broadcast_to(lin.weight, (K, r)).ravel())
