"""The regularized step: the paper's LP with a torque-rate price and a proximal term, as a QP.

The LP of one iteration (eq 28-46) picks a vertex; where a joint hardly matters to the payload
its optimal face is flat, and the LP leaves that joint's torque anywhere on it, so the torque
zigzags from knot to knot between its bounds (a drive cannot follow it, and between the knots
the motion breaks the torque-speed line) and every step wanders along the face. Three terms,
solved by Clarabel with the same rows, remove both:

    min  -dm + R'(tau) dtau + 1/2 dtau' R'' dtau + V(tau + dtau) + rho/2 |dz / s|^2 + W e + w_d sum nu

- ``R(tau) = w/2 sum ((tau_{j+1} - tau_j)/K1)^2`` prices each torque's changes between knots; it is
  part of the merit, so it moves the optimum by a measured, small share of the payload;
- ``V(tau) = w_v sum |tau_{j+1} - tau_j| / K1``, the torque's total variation, also in the merit,
  in linear rows (:func:`with_torque_variation`). R alone lets a small zigzag through (its price
  falls with the square of the step between knots, and per knot as the knots grow); V prices every
  change alike, whatever the knots, and a bang-bang switch of 2 K1 at 2 w_v, so a torque changes
  only where that buys payload. On the 22 tasks of ``scripts/convergence_study.py`` it costs a
  median 0.04% of the payload (at most 0.29%), and no joint's changes exceed 8 K1;
- ``rho/2 |dz / s|^2`` (``s`` the trust-region scales) damps the step along flat directions; it
  vanishes at a fixed point, so it changes the path, not the answer. Its weight adapts as a
  Levenberg-Marquardt damping: divided by 3 after a step whose merit fell by more than 3/4 of the
  prediction inside the trust region, doubled after a poor or rejected one. A fixed weight that damps
  the flat directions also shortens the steps along the payload's valley, which then shrink by a
  constant factor per iteration while the ratio exceeds 1.

Near the optimum the steps zigzag across the payload's curved valley, which the step's model, first
order in the dynamics, does not see: on ``puma_05`` of ``scripts/convergence_study.py`` successive
accepted steps point back against each other (cosines of -0.3 to -0.9 from iteration 18 to 45) while
the payload gains 1e-5 kg a step. Each variable's trust region therefore shrinks where its step
reverses the last one's sign and grows back where it keeps it, as Rprop adapts its steps (Riedmiller
and Braun, 1993): the zigzagging variables settle and the others go on along the valley. On the 22
study tasks (m = 50) the iterations fall from a median of 26.5 to 22.5 and those to within 1e-4 of
the answer from 18 (at most 36) to 16 (24); to tight tolerances from 1778 in all to 1080.
"""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from ..problem import Problem
from ..trajectory import Trajectory
from .method import Method
from .transcription import StepBounds, build_lp

TORQUE_RATE_WEIGHT = 1e-4   # w per (K1)^2 of torque change between neighbouring knots, per kg of capacity
TORQUE_VARIATION_WEIGHT = 3e-4  # w_v per K1 of torque change between neighbouring knots, per kg of capacity
PROXIMAL_WEIGHT = 1e-4      # rho, per squared trust-region scale of each step variable, at the start
DAMPING_RANGE = (1e-4, 1e6)  # the factor on rho that the steps' ratios adapt, least and largest
DAMPING_DOWN, DAMPING_UP = 1.0 / 3.0, 2.0   # after a good step (ratio > 3/4) and a poor one (< 1/4)
# Each variable's trust-region scale after an accepted step: times SCALE_DOWN where its step reverses the
# last one's sign, SCALE_UP where it keeps it, between SCALE_LEAST and 1 of its own (Method._scales).
SCALE_DOWN, SCALE_UP, SCALE_LEAST = 0.7, 1.1, 0.1
MOVED = 1e-3  # a variable's step counts for its sign from this share of the step's largest (in scales)


def torque_rate_terms(tau: np.ndarray, K1: np.ndarray, weight: float, column0: int, size: int):
    """Gradient and Hessian of ``R(tau) = w/2 sum ((tau_{j+1} - tau_j)/K1)^2`` over the layout's
    torque columns (knot-major from ``column0``).

    Returns:
        (size,) gradient and (size x size) CSC Hessian (tridiagonal per joint).
    """
    K, n = tau.shape
    w = weight / K1**2
    d = np.diff(tau, axis=0) * w
    g = np.zeros_like(tau)
    g[:-1] -= d
    g[1:] += d
    grad = np.zeros(size)
    grad[column0: column0 + K * n] = g.ravel()
    col = column0 + np.arange(K * n).reshape(K, n)
    ends = np.full(K, 2.0)
    ends[[0, -1]] = 1.0
    diag = (ends[:, None] * w).ravel()
    off = np.broadcast_to(-w, (K - 1, n)).ravel()
    rows = np.r_[col.ravel(), col[:-1].ravel(), col[1:].ravel()]
    cols = np.r_[col.ravel(), col[1:].ravel(), col[:-1].ravel()]
    H = sp.csc_matrix((np.r_[diag, off, off], (rows, cols)), shape=(size, size))
    return grad, H


def with_torque_variation(lp, tau: np.ndarray, K1: np.ndarray, weight: float, column0: int):
    """``lp`` with ``w_v sum_ij t_ij`` and ``K1_i t_ij >= |(tau + dtau)_{j+1,i} - (tau + dtau)_{j,i}|``,
    one new variable ``t`` per pair of neighbouring torque knots and joint, after the others.

    At the QP's optimum ``t`` is the new torques' variation, so the objective holds ``V`` of the new
    torques (not its change); its rows come after every other, so no row's multiplier moves.
    """
    K, n = tau.shape
    size, count = len(lp.c), (K - 1) * n
    col = column0 + np.arange(K * n).reshape(K, n)
    t = size + np.arange(count)
    r = np.arange(count)
    variation = np.diff(tau, axis=0).ravel()
    scale = np.broadcast_to(K1, (K - 1, n)).ravel()
    A, m0 = lp.A.tocoo(), lp.A.shape[0]
    rows, cols, vals = [A.row], [A.col], [A.data]
    for k, sign in enumerate((1.0, -1.0)):   # sign * (variation + d_next - d_this) - K1 t <= 0
        rows.append(m0 + k * count + np.r_[r, r, r])
        cols.append(np.r_[col[1:].ravel(), col[:-1].ravel(), t])
        vals.append(np.r_[np.full(count, sign), np.full(count, -sign), -scale])
    A = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(m0 + 2 * count, size + count))
    b = np.r_[lp.b, -variation, variation]
    P = None if lp.P is None else sp.csc_matrix(  # the new columns empty
        (lp.P.data, lp.P.indices, np.r_[lp.P.indptr, np.full(count, lp.P.indptr[-1])]),
        shape=(size + count, size + count))
    return replace(lp, c=np.r_[lp.c, np.full(count, weight)], A=A, b=b, P=P, n_ineq=lp.n_ineq + 2 * count)


class RegularizedQP(Method):
    """The regularized method on one :class:`Problem` (the default, ``--method qp``).

    Args:
        torque_rate_weight: ``w`` of ``R`` per (K1)^2 and kg of capacity; None for the default.
        proximal_weight: ``rho``; None for the default.
        lp_solver: The subproblems' solver, "clarabel" or "piqp" (:func:`.lp.make_lp_solver`).
    """

    name = "qp"
    strict_near_dynamics = True
    # A joint whose ends (nearly) coincide still swings out and back, and its dynamics bend over about
    # a radian. At 0.1 rad its rates' scale, 2 * 0.1 / T, held such a swing to a few hundredths of a
    # rad/s per step until the trust region had grown fourfold: 808 iterations on the study's 22 tasks
    # at m = 50, against 644 at 1.
    least_travel_scale = 1.0

    def __init__(self, problem: Problem, torque_rate_weight: float | None = None,
                 proximal_weight: float | None = None, relax: bool = False, lp_solver: str = "clarabel"):
        super().__init__(problem, relax=relax, lp_solver=lp_solver)
        weight = TORQUE_RATE_WEIGHT if torque_rate_weight is None else torque_rate_weight
        # the least widening of the lines is the diagnosis's answer: no price on the torques moves it
        priced = 0.0 if relax else self.scale[-1]
        self.torque_rate_weight = weight * priced
        self.torque_variation_weight = TORQUE_VARIATION_WEIGHT * priced
        rho = PROXIMAL_WEIGHT if proximal_weight is None else proximal_weight
        step_scale = np.ones(self.layout.size)
        step_scale[: self.layout.e] = self.scale
        self.proximal = sp.diags(np.where(np.arange(self.layout.size) < self.layout.e,
                                          rho / step_scale**2, 0.0), format="csc")
        self.damping = 1.0
        self.shares = np.ones(self.layout.e)  # each trust-region scale as a share of its own (:meth:`judged`)
        self.last_step = None  # the last accepted step in the own scales

    def run(self, initial: Trajectory, log=sys.stdout):
        self.damping = 1.0
        self.shares, self.last_step = np.ones(self.layout.e), None
        return super().run(initial, log)

    def judged(self, ratio: float, accepted: bool, at_boundary: bool, x: np.ndarray) -> None:
        lo, hi = DAMPING_RANGE
        if not accepted or ratio < 0.25:
            self.damping = min(self.damping * DAMPING_UP, hi)
        elif ratio > 0.75 and not at_boundary:
            self.damping = max(self.damping * DAMPING_DOWN, lo)
        if accepted and not self.relax:
            self.follow_signs(x[: self.layout.e] / self.scale)

    def trust_scale(self) -> np.ndarray:
        return self.scale * self.shares

    def follow_signs(self, step: np.ndarray) -> None:
        """Each trust-region share after the accepted ``step`` (in the own scales): shrunk where the step
        reverses the last one's sign, grown back where it keeps it, for the variables that both steps
        move (Rprop's rule). A variable whose share has shrunk reaches its bound by design: the region
        grows only where a step reaches its own scale's (:meth:`Method.trust_scale`)."""
        last, self.last_step = self.last_step, step
        if last is None:
            return
        moved = (np.abs(step) > MOVED * np.abs(step).max()) & (np.abs(last) > MOVED * np.abs(last).max())
        sign = np.sign(step * last) * moved
        shares = self.shares * np.where(sign < 0, SCALE_DOWN, np.where(sign > 0, SCALE_UP, 1.0))
        self.shares = np.clip(shares, SCALE_LEAST, 1.0)

    def stationary(self, solution, predicted: float, at_boundary: bool) -> bool:
        """An interior step, its damping at most the start's, that promises less than eps3 with the
        proximal term's price added back (the term vanishes at a fixed point): the step's model has its
        optimum inside the trust region, and it improves the merit by less than eps3."""
        if at_boundary or self.damping > 1.0 or self.relax:
            return False
        x = solution.x[: self.layout.size]
        proximal = 0.5 * self.damping * float(x @ (self.proximal @ x))
        return predicted + proximal <= self.task.tolerances.eps3

    def subproblem(self, traj: Trajectory, lin, bounds: StepBounds, radius: float):
        lp = build_lp(self.layout, traj, lin, bounds, radius)
        grad, H = torque_rate_terms(traj.tau, self.K1, self.torque_rate_weight, self.layout.tau,
                                    self.layout.size)
        lp.c = lp.c + grad
        lp.P = sp.triu(H + self.damping * self.proximal, format="csc")
        if self.torque_variation_weight:
            lp = with_torque_variation(lp, traj.tau, self.K1, self.torque_variation_weight, self.layout.tau)
        return lp, lambda sol: sol
