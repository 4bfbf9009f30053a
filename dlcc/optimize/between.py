"""The torque-speed lines between the knots, as LP rows at the RK4 substeps inside each interval.

Eq 36-37 bound ``tau + K2 qd`` at the knots. Between two knots the torque is linear and the
velocity is not: on a joint that rides its line (a drive at full force while its back-EMF grows)
the velocity bends away from its chord, so the torque the motion gets between the knots breaks
the line by about ``K1 (a h)^2 / 8`` (``a`` the rate at which the velocity bends, ``h`` the
interval) although every knot meets it, and the verification fails.

The multiple-shooting flow (:class:`~dlcc.optimize.transcription.Shooting`) integrates every
interval in ``s`` substeps. At the ``s - 1`` substep ends inside it, at fraction ``theta``, the
same line is a row, on the velocity the flow reaches there and its sensitivities::

    -K1 <= (1 - theta) tau_j + theta tau_{j+1} + K2 (qd(theta) + S(theta) [dX_j, dtau_j, dtau_{j+1}, dm])
        <= K1

The rows cut the gap between the knots by about ``s^2`` (16 at four substeps). A row couples the
interval's whole state and torques, like a defect row, and a QP with them takes about twice as long,
so a solve adds them only when its result fails the check between the knots (:mod:`dlcc.refine`),
before it refines the grid. (Rows that keep only the knots' chord and hold the bend at its current
value have four nonzeros, but their feasible set is wrong to first order, and on a UR10 whose rail
rides its speed limit the iteration stalled short of the goal.) A side gets a row only within
``MARGIN`` of K1 of its bound, or as near as a step within the trust region can bring it, so a step
cannot cross a point that has no row. Of these rows a subproblem takes at first those within
``MARGIN`` of their bound, and then those its solution breaks, solved again until it breaks none
(:class:`~dlcc.optimize.lp.LazyRows`): most points in reach of a step are never reached, and dense
rows at every one made a QP on TIAGo take seconds. The merit prices how far the points leave their lines
(:func:`between_excess`, at ten times the payload's scale per K1), so a step that pulls an iterate back within
them is judged by what it repairs.

Where the task bounds the speeds by the URDF's velocity limits (``velocity_limits: true``), the same points
bound them too (:func:`between_speed_rows`, :func:`speed_excess`): a light wrist's speed between two knots
that keep their limit ran 83% over it on example-robot-data's Z1 at 40 knots.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MARGIN = 0.1  # a side of a line gets rows within this share of K1 of its bound (and a step's reach)


@dataclass
class InsideVelocities:
    """The planned velocities at the substep ends inside every interval and their sensitivities.

    Attributes:
        theta: (p,) the points' fractions of the interval.
        velocity: (m, p, n) the velocities there.
        sensitivity: (m, p, n, 4n+1) their Jacobians on (X_j, tau_j, tau_{j+1}, m_L), or None.
        spin: (m, p, 2) on a differential drive, the (right, left) wheels' spins there (the speeds of
            the lines of the torque slots of base_x and base_y), else None.
        spin_sensitivity: (m, p, 2, 4n+1) their Jacobians, or None.
    """

    theta: np.ndarray
    velocity: np.ndarray
    sensitivity: np.ndarray | None = None
    spin: np.ndarray | None = None
    spin_sensitivity: np.ndarray | None = None


WHEEL_SLOTS = np.array([0, 1])  # a differential drive's wheels' torques: the slots of base_x and base_y


def _lines(tau: np.ndarray, inside: InsideVelocities, K2: np.ndarray, lined: np.ndarray,
           speeds: np.ndarray | None = None) -> np.ndarray:
    """``tau + K2 qd`` at the points inside the intervals, (m, p, len(lined)), torques linear;
    ``speeds`` (m, p, len(lined)) in place of the slots' own velocities (a wheel's spin)."""
    theta = inside.theta[None, :, None]
    torque = (1 - theta) * tau[:-1, None, lined] + theta * tau[1:, None, lined]
    return torque + K2[lined] * (inside.velocity[:, :, lined] if speeds is None else speeds)


def _line_sets(inside: InsideVelocities, lined: np.ndarray):
    """The lines at the points: ``(slots, speeds or None, sensitivity, index)`` for the joints
    ``lined`` and, on a differential drive, for its wheels (their spins and theirs)."""
    out = [(lined, None, inside.sensitivity, lined)] if len(lined) else []
    if inside.spin is not None:
        out.append((WHEEL_SLOTS, inside.spin, inside.spin_sensitivity, np.arange(2)))
    return out


def between_excess(tau: np.ndarray, inside: InsideVelocities, K1: np.ndarray, K2: np.ndarray,
                   lined: np.ndarray) -> float:
    """How far the points inside the intervals leave the lines of the joints ``lined`` (and a
    differential drive's wheels'), summed in K1."""
    if not inside.theta.size:
        return 0.0
    return float(sum(np.sum(np.maximum(np.abs(_lines(tau, inside, K2, slots, speeds)) - K1[slots], 0.0)
                            / K1[slots]) for slots, speeds, _, _ in _line_sets(inside, np.asarray(lined, int))))


def between_knot_rows(layout, tau: np.ndarray, inside: InsideVelocities, K1: np.ndarray, K2: np.ndarray,
                      lined: np.ndarray, margin):
    """Rows of the lines of the joints ``lined`` (indices into the planned joints) at the points
    inside the intervals, where a side is within ``margin * K1`` of its bound.

    Args:
        layout: The LP's :class:`~dlcc.optimize.transcription.Layout`.
        tau: (m+1, n) the current torques at the knots.
        margin: (n,) or a number: per joint, how near its bound (in K1) a side gets a row; the LP
            passes ``MARGIN`` plus as far as a step within its trust region can move the line.

    Returns:
        A list of ``(rows, cols, vals, rhs, bound)`` blocks of inequality rows (local indices),
        ``bound`` each row's K1: the joints', and on a differential drive its wheels' (their
        torques in the slots of base_x and base_y, their spins for the speeds).
    """
    theta = inside.theta
    if not len(theta):
        return []
    n, out = layout.n, []
    for slots, speeds, sensitivity, index in _line_sets(inside, np.asarray(lined, dtype=int)):
        current = _lines(tau, inside, K2, slots, speeds)                           # (m, p, nl)
        bound, near = K1[slots], np.broadcast_to(margin, K1.shape)[slots] * K1[slots]
        side, j, k, slot = np.nonzero(np.stack([bound - current < near, bound + current < near]))
        if not len(j):
            continue
        i = slots[slot]
        R = len(j)
        sign = np.where(side == 0, 1.0, -1.0)
        coef = K2[i, None] * sensitivity[j, k, index[slot]]                        # (R, 4n+1)
        coef[np.arange(R), 2 * n + i] += 1 - theta[k]
        coef[np.arange(R), 3 * n + i] += theta[k]
        out.append((np.repeat(np.arange(R), coef.shape[1]), _interval_columns(layout, j).ravel(),
                    (sign[:, None] * coef).ravel(),
                    _asked(K1[i] - sign * current[j, k, slot], near[slot], bound[slot]), bound[slot]))
    return out


def _asked(room: np.ndarray, near: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """Each row's right-hand side: the room left to its bound, or, at a point past it, at most half what a
    step can bring (``near`` beyond MARGIN of ``bound``): asked for all of it at once, the program is
    infeasible, and the merit's price brings it the rest."""
    return np.maximum(room, -0.5 * (near - MARGIN * bound))


def _interval_columns(layout, j: np.ndarray) -> np.ndarray:
    """(R, 4n+1) LP columns of (X_j, tau_j, tau_{j+1}, m_L) for the intervals ``j``: a sensitivity's."""
    n, nx = layout.n, layout.nx
    offsets = np.r_[layout.X + np.arange(nx), layout.tau + np.arange(2 * n), layout.mass]
    shift = np.r_[np.full(nx, nx), np.full(2 * n, n), 0]     # per interval: X_j by 2n, tau_j by n
    return offsets + j[:, None] * shift


def speed_excess(inside: InsideVelocities, limited: np.ndarray, top: np.ndarray) -> float:
    """How far the speeds of the joints ``limited`` at the points inside the intervals pass their
    velocity limits ``top``, summed in those limits."""
    if not inside.theta.size or not len(limited):
        return 0.0
    return float(np.sum(np.maximum(np.abs(inside.velocity[:, :, limited]) - top, 0.0) / top))


def between_speed_rows(layout, inside: InsideVelocities, limited: np.ndarray, top: np.ndarray, margin):
    """Rows ``|qd(theta) + S(theta) [dX_j, dtau_j, dtau_{j+1}, dm]| <= top`` of the joints ``limited``
    (indices into the planned joints) at the points inside the intervals, where a side is within
    ``margin`` (per joint, in its limit) of its limit or past it: at most one ``(rows, cols, vals, rhs,
    bound)`` block, as :func:`between_knot_rows` (``bound`` each row's limit)."""
    if not len(inside.theta) or not len(limited):
        return []
    current = inside.velocity[:, :, limited]                                       # (m, p, nl)
    near = np.broadcast_to(margin, top.shape) * top
    side, j, k, slot = np.nonzero(np.stack([top - current < near, top + current < near]))
    if not len(j):
        return []
    i = np.asarray(limited)[slot]
    sign = np.where(side == 0, 1.0, -1.0)
    coef = inside.sensitivity[j, k, i]                                             # (R, 4n+1)
    return [(np.repeat(np.arange(len(j)), coef.shape[1]), _interval_columns(layout, j).ravel(),
             (sign[:, None] * coef).ravel(), _asked(top[slot] - sign * current[j, k, slot], near[slot], top[slot]),
             top[slot])]
