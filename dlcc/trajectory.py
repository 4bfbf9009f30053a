"""The discretized trajectory an ILP iteration works on, and the closed-form payload of a motion."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin


@dataclass
class Trajectory:
    """States at knots ``0..m``, planned torques, and the payload.

    Attributes:
        Q: Configurations of all moving joints, shape (m+1, nq); prescribed joints on their profile.
        V: Velocities of all moving joints, shape (m+1, nv).
        tau: Torques of the planned joints, shape (m, n) (held over each interval, eq 13).
        mass: Payload m_L [kg].
    """

    Q: np.ndarray
    V: np.ndarray
    tau: np.ndarray
    mass: float

    def retract(self, model: pin.Model, vp: np.ndarray, dq, dv, dtau, dm) -> "Trajectory":
        """The trajectory moved by an LP step: ``q ⊕ dq`` on the manifold, the rest added."""
        step = np.zeros((len(self.Q), model.nv))
        step[:, vp] = dq
        if model.nq == model.nv:
            Q = self.Q + step
        else:
            Q = np.array([pin.integrate(model, q, s) for q, s in zip(self.Q, step)])
        V = self.V.copy()
        V[:, vp] += dv
        return replace(self, Q=Q, V=V, tau=self.tau + dtau, mass=self.mass + float(dm))


def payload_interval(tau0, tauL, lower, upper):
    """Range of payloads that keep ``tau0 + m*tauL`` within ``[lower, upper]`` everywhere.

    The torque of a fixed motion is affine in the payload (eq 10), so each knot and joint bounds
    m_L from one side; the answer is the intersection, clipped to m_L >= 0.

    Args:
        tau0, tauL, lower, upper: Arrays of one shape (knots, joints): torque without payload,
            torque per kg of payload, and the torque bounds.

    Returns:
        (lo, hi): the feasible interval; ``lo > hi`` when no payload works.
    """
    tau0, tauL = np.asarray(tau0, float), np.asarray(tauL, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = (lower - tau0) / tauL, (upper - tau0) / tauL
    pos, neg, flat = tauL > 1e-12, tauL < -1e-12, np.abs(tauL) <= 1e-12
    hi = np.min(np.where(pos, b, np.where(neg, a, np.inf)), initial=np.inf)
    lo = np.max(np.where(pos, a, np.where(neg, b, -np.inf)), initial=0.0)
    if np.any(flat & ((tau0 > upper) | (tau0 < lower))):
        lo, hi = np.inf, -np.inf
    return float(lo), float(hi)


def bound_violation(tau, lower, upper):
    """Largest excess of ``tau`` over ``[lower, upper]`` and where: (excess, knot, joint)."""
    excess = np.maximum(tau - upper, lower - tau)
    k, i = np.unravel_index(np.argmax(excess), excess.shape)
    return float(excess[k, i]), int(k), int(i)
