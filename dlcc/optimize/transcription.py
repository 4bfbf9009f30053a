"""The discretized dynamics and the sparse LP of one ILP iteration.

Three transcriptions give the defect rows, all with the banded form of eq 14:
- :class:`Transcription` for the one-step rules ``X(j+1) = X(j) + h (w0 F_j + w1 F_{j+1})``:
  explicit Euler (w = 1, 0; the paper's eq 13, torques held over each interval) and the
  trapezoidal rule (w = 1/2, 1/2; torques at every knot, linear in between, second order);
- :class:`Shooting`, multiple shooting with RK4 substeps and their sensitivities (fourth order),
  the default: on an open-loop unstable arm only a small per-interval error re-simulates to the goal.

The paper eliminates the states (eq 20-45). Here they stay LP variables, tied by the banded
linearized defect rows of eq 14, so the LP's nonzeros grow linearly with the knots. Every
variable is a step from the current iterate:

    z = [dX_0 .. dX_m | dtau_0 .. dtau_K | dm_L | e | nu+ | nu-]

with ``dX_j = (dq_j, dqd_j)`` of the planned joints, ``e`` the end-state slack of eq 32-33 and
``nu+ - nu-`` a virtual control on each defect row: it keeps the LP feasible from an infeasible
iterate and is penalized in the objective, so it vanishes once the dynamics can be met. After
them come the diagnosis's relaxations ``sigma``, the prescribed joints' ``s`` (:mod:`.prescribed`)
and the ZMP rows' relaxations (:mod:`.tipover`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.sparse as sp

from ..dynamics import Dynamics
from ..kinematics import set_joint
from .between import MARGIN, WHEEL_SLOTS, InsideVelocities, between_knot_rows, between_speed_rows
from .lp import LP, LazyRows, RowBlocks
from .prescribed import PrescribedLinearization, prescribed_rows
from .tipover import TipOverLinearization, tipover_rows
from ..trajectory import Trajectory

from . import TRANSCRIPTIONS  # noqa: F401  (re-exported: the transcriptions built here)


@dataclass
class Layout:
    """Offsets of each kind of variable in the LP vector."""

    n: int          # planned joints
    m: int          # intervals (the paper's m); knots 0..m
    tau_knots: int  # knots that carry a torque: m (Euler) or m+1 (trapezoidal)
    relax: int = 0  # torque-bound relaxations sigma (one per planned joint) when diagnosing
    slack: int = 0  # relaxations s of the prescribed joints' lines (one per torque knot and joint)
    end_rows: int = 0  # rows of the end conditions (endpoints.EndConditions); 0: the goal state's 2n
    tip: int = 0    # relaxations of the ZMP's rows (one per torque knot and support edge, optimize.tipover)

    @property
    def nx(self):
        return 2 * self.n

    @property
    def X(self):
        return 0

    @property
    def tau(self):
        return (self.m + 1) * self.nx

    @property
    def mass(self):
        return self.tau + self.tau_knots * self.n

    @property
    def e(self):
        return self.mass + 1

    @property
    def n_end(self):
        return self.end_rows or self.nx

    @property
    def nu_pos(self):
        return self.e + self.n_end

    @property
    def nu_neg(self):
        return self.nu_pos + self.m * self.nx

    @property
    def sigma(self):
        return self.nu_neg + self.m * self.nx

    @property
    def rho(self):
        return self.sigma + self.relax

    @property
    def zeta(self):
        return self.rho + self.slack

    @property
    def size(self):
        return self.zeta + self.tip

    def unpack(self, x):
        """Split an LP vector into (dq, dv, dtau, dm, e, nu) with knot-major shapes."""
        n, m, nx = self.n, self.m, self.nx
        dX = x[: self.tau].reshape(m + 1, nx)
        dtau = x[self.tau: self.mass].reshape(self.tau_knots, n)
        nu = (x[self.nu_pos: self.nu_neg] - x[self.nu_neg: self.sigma]).reshape(m, nx)
        return dX[:, :n], dX[:, n:], dtau, float(x[self.mass]), x[self.e: self.nu_pos], nu


def _planned_is_vector(model: pin.Model, vp) -> bool:
    """True when every planned joint's integrate/difference Jacobians are identities."""
    for j in model.joints[1:]:
        if j.idx_v in vp and not (j.nq == j.nv or (j.nq == 2 and j.nv == 1)):
            return False
    return True


class Transcription:
    """A one-step transcription ``X(j+1) = X(j) + h (w0 F(X_j, tau_j) + w1 F(X_{j+1}, tau_{j+1}))``.

    Args:
        name: "euler" (eq 13) or "trapezoidal".
        dyn: The payload dynamics.
        h: Interval [s].
        A_r: Prescribed joints' accelerations at the knots, shape (m+1, n_prescribed).
    """

    def __init__(self, name: str, dyn: Dynamics, h: float, A_r: np.ndarray):
        self.name = name
        self.w0, self.w1 = (1.0, 0.0) if name == "euler" else (0.5, 0.5)
        self.dyn, self.h, self.A_r = dyn, h, A_r
        self.model, self.vp = dyn.model, dyn.vp
        self.m = len(A_r) - 1
        self.tau_knots = self.m if name == "euler" else self.m + 1
        n = len(self.vp)
        # Position rows divided by h: both kinds of defect are then rates (rad/s or m/s), the
        # mean-velocity and the velocity-change mismatch of one interval, weighed alike.
        self.row_scale = np.r_[np.full(n, 1.0 / h), np.ones(n)]

    def _knots(self, traj: Trajectory):
        K = self.tau_knots
        return traj.Q[:K], traj.V[:K], traj.tau, self.A_r[:K], traj.mass

    def _pad(self, a):
        """Rows 0..m of a per-knot array (Euler has none at knot m: zeros, weighted by w1 = 0)."""
        return a if len(a) == self.m + 1 else np.concatenate([a, np.zeros((1,) + a.shape[1:])])

    def _mean_velocity(self, V):
        return self.w0 * V[:-1] + self.w1 * V[1:]

    def _position_defects(self, traj: Trajectory) -> np.ndarray:
        Q, h = traj.Q, self.h
        step = h * self._mean_velocity(traj.V)
        if self.model.nq == self.model.nv:  # configuration and tangent indices coincide
            return (Q[1:] - Q[:-1] - step)[:, self.vp]
        out = np.array([pin.difference(self.model, pin.integrate(self.model, Q[j], step[j]), Q[j + 1])
                        for j in range(self.m)])
        return out[:, self.vp]

    def _velocity_defects(self, traj: Trajectory, f) -> np.ndarray:
        f = self._pad(f)
        V = traj.V[:, self.vp]
        return V[1:] - V[:-1] - self.h * (self.w0 * f[:-1] + self.w1 * f[1:])

    def defects(self, traj: Trajectory) -> np.ndarray:
        """Nonlinear defects at each interval, shape (m, 2n): positions (divided by h), velocities."""
        f = self.dyn.accelerations(*self._knots(traj))
        return np.hstack([self._position_defects(traj), self._velocity_defects(traj, f)]) * self.row_scale

    def linearize(self, traj: Trajectory):
        """Defects and their Jacobians (eq 14-19) about ``traj``.

        Returns:
            d (m, 2n); C0, C1 (m, 2n, 2n) on dX_j, dX_{j+1}; Cu0, Cu1 (m, 2n, n) on dtau_j,
            dtau_{j+1} (Cu1 is None for Euler); Cm (m, 2n) on dm_L.
        """
        h, n, m, w0, w1 = self.h, len(self.vp), self.m, self.w0, self.w1
        Q, V = traj.Q, traj.V
        f, fq, fv, ftau, fm = self.dyn.linearize(*self._knots(traj))
        fq, fv, ftau, fm = (self._pad(a) for a in (fq, fv, ftau, fm))
        I = np.broadcast_to(np.eye(n), (m, n, n))
        if _planned_is_vector(self.model, self.vp):
            Pq0, Pv0, Pv1, Pq1 = -I, -h * w0 * I, -h * w1 * I, I
        else:
            Pq0, Pv0, Pv1, Pq1 = (np.empty((m, n, n)) for _ in range(4))
            ix = np.ix_(self.vp, self.vp)
            step = h * self._mean_velocity(V)
            for j in range(m):
                a = pin.integrate(self.model, Q[j], step[j])
                dd0 = pin.dDifference(self.model, a, Q[j + 1], pin.ArgumentPosition.ARG0)
                Pq1[j] = pin.dDifference(self.model, a, Q[j + 1], pin.ArgumentPosition.ARG1)[ix]
                Pq0[j] = (dd0 @ pin.dIntegrate(self.model, Q[j], step[j], pin.ArgumentPosition.ARG0))[ix]
                dv = h * (dd0 @ pin.dIntegrate(self.model, Q[j], step[j], pin.ArgumentPosition.ARG1))[ix]
                Pv0[j], Pv1[j] = w0 * dv, w1 * dv
        C0, C1 = np.zeros((m, 2 * n, 2 * n)), np.zeros((m, 2 * n, 2 * n))
        C0[:, :n, :n], C0[:, :n, n:] = Pq0, Pv0
        C1[:, :n, :n], C1[:, :n, n:] = Pq1, Pv1
        C0[:, n:, :n] = -h * w0 * fq[:-1]
        C0[:, n:, n:] = -I - h * w0 * fv[:-1]
        C1[:, n:, :n] = -h * w1 * fq[1:]
        C1[:, n:, n:] = I - h * w1 * fv[1:]
        Cu0 = np.zeros((m, 2 * n, n))
        Cu0[:, n:] = -h * w0 * ftau[:-1]
        Cu1 = None
        if w1:
            Cu1 = np.zeros((m, 2 * n, n))
            Cu1[:, n:] = -h * w1 * ftau[1:]
        Cm = np.zeros((m, 2 * n))
        Cm[:, n:] = -h * (w0 * fm[:-1] + w1 * fm[1:])
        d = np.hstack([self._position_defects(traj), self._velocity_defects(traj, f)])
        w = self.row_scale
        scale = lambda a: None if a is None else a * w[:, None]
        return d * w, scale(C0), scale(C1), scale(Cu0), scale(Cu1), Cm * w


RK4_NODES = np.array([0.0, 0.5, 0.5, 1.0])
RK4_WEIGHTS = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0


class Shooting:
    """Multiple shooting: each interval integrated by ``substeps`` RK4 steps (torques linear
    between knots, prescribed joints on their exact profile), with its sensitivities.

    The defect of interval j is ``X(j+1) - Phi_j(X(j), tau(j), tau(j+1), m_L)``; its Jacobians are
    the RK4 sensitivities, so one sparse LP per iteration keeps the banded form of eq 14 while the
    flow is accurate to the integrator's order 4 in h / substeps.

    Args:
        problem: The resolved problem (its dynamics, knots and prescribed motion).
        substeps: RK4 steps per interval.
    """

    name = "rk4"

    def __init__(self, problem, substeps: int | None = None):
        self.dyn, self.h, self.t = problem.dynamics, problem.h, problem.t
        self.model, self.vp = self.dyn.model, self.dyn.vp
        self.robot = problem.robot
        if not _planned_is_vector(self.model, self.vp):
            from ..errors import InputError

            raise InputError("transcription rk4 needs planned joints whose configuration adds like a vector "
                             "(prismatic, revolute or continuous); use trapezoidal for this robot.")
        self.m, self.s = len(self.t) - 1, int(substeps or problem.substeps)
        self.tau_knots = self.m + 1
        n = len(self.vp)
        self.row_scale = np.r_[np.full(n, 1.0 / self.h), np.ones(n)]
        # Stage times (m, s, 4), the fraction of the interval each sits at, and the prescribed motion there.
        frac = (np.arange(self.s)[:, None] + RK4_NODES[None, :]) / self.s
        self.theta = frac
        times = self.t[:-1, None, None] + self.h * frac[None]
        qr, vr, ar = problem.prescribed_motion(times.ravel())
        shape = times.shape + (len(self.robot.prescribed),)
        self.stage_qr, self.stage_vr, self.stage_ar = (a.reshape(shape) for a in (qr, vr, ar))
        self.inside = {True: (None, None), False: (None, None)}  # the last trajectory linearized, and flown

    def _configurations(self, Q0, delta, qr):
        """Configurations at planned displacements ``delta`` (m, n) from ``Q0``, prescribed at ``qr``."""
        step = np.zeros((len(Q0), self.model.nv))
        step[:, self.vp] = delta
        if self.model.nq == self.model.nv:
            Q = Q0 + step
        else:
            Q = np.array([pin.integrate(self.model, q, d) for q, d in zip(Q0, step)])
        for k, name in enumerate(self.robot.prescribed):
            set_joint(self.robot, Q, name, qr[:, k])
        return Q

    def _flow(self, traj: Trajectory, sensitivities: bool):
        """End states (m, 2n) of every interval and, if asked, their sensitivities (m, 2n, 4n+1)
        to (X_j, tau_j, tau_{j+1}, m_L)."""
        n, m, dt = len(self.vp), self.m, self.h / self.s
        Q0 = traj.Q[:-1]
        x = np.hstack([np.zeros((m, n)), traj.V[:-1, self.vp]])
        u0, u1 = traj.tau[:-1], traj.tau[1:]
        P = 4 * n + 1
        S = np.zeros((m, 2 * n, P))
        S[:, :, : 2 * n] = np.eye(2 * n)
        inside = []  # the velocities and their sensitivities at the substep ends inside the interval
        stride = -(-self.s // BETWEEN_POINTS)  # every stride-th of them (.between's points)
        for k in range(self.s):
            xk, Sk = x.copy(), S.copy()
            K = np.zeros_like(x)
            dK = np.zeros_like(S)
            for i, c in enumerate(RK4_NODES):
                xs = xk + c * dt * K
                theta = self.theta[k, i]
                us = (1 - theta) * u0 + theta * u1
                Q = self._configurations(Q0, xs[:, :n], self.stage_qr[:, k, i])
                V = np.zeros((m, self.model.nv))
                V[:, self.vp], V[:, self.robot.vr] = xs[:, n:], self.stage_vr[:, k, i]
                ar = self.stage_ar[:, k, i]
                if sensitivities:
                    Ss = Sk + c * dt * dK
                    f, fq, fv, ftau, fm = self.dyn.linearize(Q, V, us, ar, traj.mass)
                    du = np.zeros((n, P))
                    du[:, 2 * n: 3 * n] = (1 - theta) * np.eye(n)
                    du[:, 3 * n: 4 * n] = theta * np.eye(n)
                    dK = np.concatenate([Ss[:, n:], np.einsum("kab,kbp->kap", fq, Ss[:, :n])
                                         + np.einsum("kab,kbp->kap", fv, Ss[:, n:])
                                         + np.einsum("kab,bp->kap", ftau, du)], axis=1)
                    dK[:, n:, -1] += fm
                    S = S + dt * RK4_WEIGHTS[i] * dK
                else:
                    f = self.dyn.accelerations(Q, V, us, ar, traj.mass)
                K = np.hstack([xs[:, n:], f])
                x = x + dt * RK4_WEIGHTS[i] * K
            if k < self.s - 1 and (k + 1) % stride == 0:
                yaw = (Q0[:, 2] + x[:, 2], S[:, 2]) if self.robot.drive is not None else (None, None)
                inside.append((x[:, n:], S[:, n:]) + yaw)
        velocity = np.stack([v for v, *_ in inside], 1) if inside else np.zeros((m, 0, n))
        sensitivity = (np.stack([d for _, d, *_ in inside], 1) if inside else np.zeros((m, 0, n, P))) \
            if sensitivities else None
        theta = np.arange(stride, self.s, stride) / self.s
        points = InsideVelocities(theta, velocity, sensitivity)
        if self.robot.drive is not None:  # the wheels' spins there, and theirs through the base's yaw and rates
            points.spin, points.spin_sensitivity = self._spins(inside, velocity, sensitivity, P)
        self.inside[sensitivities] = (traj, points)
        if self.robot.drive is not None:  # back onto the rolling constraint (optimize.wheels)
            from .wheels import velocity_projection

            v, Pv, Py = velocity_projection(self.robot.drive, Q0[:, 2] + x[:, 2], x[:, n:])
            x = np.hstack([x[:, :n], v])
            if sensitivities:
                S = np.concatenate([S[:, :n], np.einsum("kab,kbp->kap", Pv, S[:, n:])
                                    + Py[:, :, None] * S[:, 2:3, :]], axis=1)
        return x, (S if sensitivities else None)

    def _spins(self, inside: list, velocity: np.ndarray, sensitivity: np.ndarray | None, P: int):
        """The wheels' spins (m, p, 2) at the points inside the intervals and, with the velocities'
        ``sensitivity``, theirs (m, p, 2, P) through the yaw and the base rates (``inside``: per point,
        the velocities, their sensitivities, the yaw and its sensitivity)."""
        m, p = velocity.shape[:2]
        if not p:
            return np.zeros((m, 0, 2)), (None if sensitivity is None else np.zeros((m, 0, 2, P)))
        Q = np.zeros((m, p, 3))
        Q[..., 2] = np.stack([yaw for *_, yaw, _ in inside], 1)
        drive = self.robot.drive
        spin = drive.wheel_speeds(Q, velocity)
        if sensitivity is None:
            return spin, None
        D = drive.wheel_speed_jacobian(Q, velocity)                      # (m, p, 2, 4): yaw, xd, yd, yawd
        dyaw = np.stack([d for *_, d in inside], 1)                      # (m, p, P)
        return spin, D[..., :1] * dyaw[:, :, None, :] + np.einsum("mpwa,mpaq->mpwq", D[..., 1:],
                                                                   sensitivity[:, :, :3])

    def inside_velocities(self, traj: Trajectory, sensitivities: bool = True) -> InsideVelocities:
        """The planned velocities at the substep ends inside every interval of ``traj`` and, if
        asked, their sensitivities (:mod:`.between`), kept from its last flow."""
        for linearized in (True,) if sensitivities else (True, False):
            kept, inside = self.inside[linearized]
            if kept is traj:
                return inside
        self._flow(traj, sensitivities)
        return self.inside[sensitivities][1]

    def _defects(self, traj: Trajectory, end) -> np.ndarray:
        if self.model.nq == self.model.nv:
            travel = (traj.Q[1:] - traj.Q[:-1])[:, self.vp]
        else:
            travel = np.array([pin.difference(self.model, a, b) for a, b in zip(traj.Q[:-1], traj.Q[1:])])[:, self.vp]
        n = len(self.vp)
        return np.hstack([travel - end[:, :n], traj.V[1:, self.vp] - end[:, n:]])

    def defects(self, traj: Trajectory) -> np.ndarray:
        """Nonlinear defects at each interval, shape (m, 2n): positions (divided by h), velocities."""
        return self._defects(traj, self._flow(traj, False)[0]) * self.row_scale

    def linearize(self, traj: Trajectory):
        """Defects and their Jacobians, in the form of :meth:`Transcription.linearize`."""
        n, m = len(self.vp), self.m
        end, S = self._flow(traj, True)
        w = self.row_scale[:, None]
        C0 = -S[:, :, : 2 * n] * w
        C1 = np.broadcast_to(np.diag(self.row_scale), (m, 2 * n, 2 * n)).copy()
        Cu0, Cu1 = -S[:, :, 2 * n: 3 * n] * w, -S[:, :, 3 * n: 4 * n] * w
        Cm = -S[:, :, -1] * self.row_scale
        return self._defects(traj, end) * self.row_scale, C0, C1, Cu0, Cu1, Cm


RK4_SUBSTEPS = 4       # RK4 steps per interval where the lines are rows between the knots: three points inside
RK4_SUBSTEPS_MAX = 64
# The points inside an interval where the lines between the knots are rows: every substep end, or every few
# where the substeps are many. A Kinova arm's wrist (its mode at 71 1/s) took 40 substeps per interval, and
# rows at all 39 points made each QP take 0.42 s; its period spans 26 points at 13 per interval.
BETWEEN_POINTS = 16
RK4_RESOLUTION = 0.3   # |lambda| * dt per RK4 step at most: the flow's local error ~ (|lambda| dt)^5 / 120
# The guess's flow error is held this far below the verification's drift tolerances. Along the answer
# it differs: on the shipped tasks and the study from 0.03 (Kinova on a rail) to 70 times the guess's
# (puma_dynamics) and, on the Z1, thousands; a result whose flow then misses its knots is solved again
# with the steps chosen along itself (refine), so the margin is small.
GUESS_MARGIN = 3.0


def flow_error(problem, traj: Trajectory, substeps: int) -> tuple[float, float]:
    """The estimated error of ``substeps`` RK4 steps per interval along ``traj``: the difference from
    twice the steps (Richardson; the error falls 16-fold), summed as the verification's drift
    (:func:`dlcc.verify.interval_drift`: positions, velocities)."""
    from ..verify import interval_drift

    coarse, fine = (Shooting(problem, s)._flow(traj, False)[0] for s in (substeps, 2 * substeps))
    return interval_drift(coarse - fine, len(problem.robot.vp))


def fastest_mode(problem, traj: Trajectory) -> float:
    """The fastest mode's rate [1/s] of the linearized dynamics along ``traj``: the largest
    |eigenvalue| of ``[[0, I], [df/dq, df/dqd]]`` at its knots."""
    n, K = len(problem.robot.vp), len(traj.tau)
    _, fq, fv, _, _ = problem.dynamics.linearize(traj.Q[:K], traj.V[:K], traj.tau, problem.profile_a[:K],
                                                 traj.mass)
    A = np.zeros((K, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n], A[:, n:, n:] = fq, fv
    return float(np.abs(np.linalg.eigvals(A)).max())


def rk4_substeps(problem, traj: Trajectory, margin: float = GUESS_MARGIN,
                 rate: float | None = None) -> tuple[int, float]:
    """The least RK4 steps per interval that resolve the fastest mode along ``traj``
    (:func:`fastest_mode`, RK4_RESOLUTION per step) and whose flow error (:func:`flow_error`), times
    ``margin``, is within the verification's drift tolerances; and that mode's rate [1/s] (``rate``
    where it is known).

    A light wrist on a heavy arm has modes far faster than the motion; RK4 steps as long as the
    PUMA's then leave each interval's flow far from the true one, and no verification passes. A slow
    arm (the PUMA on 50 knots) needs one step per interval.
    """
    from ..verify import DRIFT_RATE_TOLERANCE, DRIFT_TOLERANCE

    rate = fastest_mode(problem, traj) if rate is None else rate
    steps = int(np.clip(np.ceil(rate * problem.h / RK4_RESOLUTION), 1, RK4_SUBSTEPS_MAX))
    while steps < RK4_SUBSTEPS_MAX:
        position, velocity = flow_error(problem, traj, steps)
        excess = margin * max(position / DRIFT_TOLERANCE, velocity / DRIFT_RATE_TOLERANCE)
        if excess <= 1.0:
            break
        grow = np.ceil(steps * 1.1 * excess**0.25) if np.isfinite(excess) else 2 * steps  # error ~ steps^-4
        steps = int(min(max(grow, steps + 1), RK4_SUBSTEPS_MAX))
    return steps, rate


def make_transcription(problem):
    """The transcription a problem's task names."""
    name = problem.task.transcription
    if name == "rk4":
        return Shooting(problem)
    return Transcription(name, problem.dynamics, problem.h, problem.profile_a)


def _block_triplets(blocks, row0, col0):
    """COO triplets of a stack of dense blocks ``blocks[j]`` placed at (row0[j], col0[j])."""
    k, r, c = blocks.shape
    rows = np.broadcast_to(row0[:, None, None] + np.arange(r)[None, :, None], blocks.shape)
    cols = np.broadcast_to(col0[:, None, None] + np.arange(c)[None, None, :], blocks.shape)
    keep = blocks != 0
    return rows[keep], cols[keep], blocks[keep]


@dataclass
class StepBounds:
    """What the LP of one iteration needs besides the linearization."""

    K1: np.ndarray            # (n,) stall torques of the planned joints
    K2: np.ndarray            # (n,) torque-speed slopes
    limited: np.ndarray       # indices (into planned) of joints with position limits
    lower: np.ndarray         # their lower limits (tangent coordinate = scalar value)
    upper: np.ndarray
    position: np.ndarray      # (m+1, n_limited) current values of the limited joints
    velocity: np.ndarray      # (m+1, n) current planned velocities
    end_error: np.ndarray     # (rows,) residual of the end conditions (X(m) - X_f for a fixed goal)
    capacity: float           # static capacity: m_L upper bound (inf when the ends are free)
    scale: np.ndarray         # (size of dX, dtau, dm) trust-region scale per variable
    end_weight: np.ndarray    # (2n,) W of eq 46
    defect_weight: float | np.ndarray  # price of each defect row's virtual control: one, or (m*2n,) per row
    relax_weight: np.ndarray | None = None  # (n,) cost of widening each joint's torque bound
    end_jacobian: tuple | None = None  # (G0, Gm) of the end residual on dX_0, dX_m; None: X(m) - X_f
    start_fixed: np.ndarray | None = None  # indices of dX_0 held at zero; None: all (eq 28)
    holding: list = ()        # (knot, g, dg_dq, gL, K1) static torques at free ends (endpoints.holding_rows)
    prescribed: PrescribedLinearization | None = None  # the bounded prescribed joints' lines
    lined: np.ndarray | None = None  # planned slots bounded by their own joint's line; None: all
    rows: tuple = ((), ())    # further (eq, ineq) row blocks (rows, cols, vals, rhs), e.g. optimize.wheels
    tipover: TipOverLinearization | None = None  # the ZMP's rows in the support polygon
    inside: InsideVelocities | None = None  # the velocities inside the intervals: their lines as rows too
    spin_scale: np.ndarray | None = None  # a differential drive's wheels: the most a spin moves per scale
    speed_limited: np.ndarray | None = None  # indices (into planned) of joints whose speed is bounded too
    top_speed: np.ndarray | None = None      # their velocity limits [rad/s or m/s]


def build_lp(layout: Layout, traj: Trajectory, lin, bounds: StepBounds, radius: float) -> LP:
    """The sparse LP of one iteration (eq 28-46 in step form, states kept as variables)."""
    n, m, nx = layout.n, layout.m, layout.nx
    d, C0, C1, Cu0, Cu1, Cm = lin
    K = layout.tau_knots
    eq, ineq = RowBlocks(), RowBlocks()

    # eq 28: the start state is fixed (at a free start, only its velocity).
    fixed = np.arange(nx) if bounds.start_fixed is None else bounds.start_fixed
    eq.add_identity(layout.X + fixed, 1.0, np.zeros(len(fixed)))

    # eq 14: linearized dynamics, one block row per interval, with the virtual control.
    j = np.arange(m)
    row0 = j * nx
    parts = [_block_triplets(C0, row0, layout.X + j * nx),
             _block_triplets(C1, row0, layout.X + (j + 1) * nx),
             _block_triplets(Cu0, row0, layout.tau + j * n),
             _block_triplets(Cm[:, :, None], row0, np.full(m, layout.mass))]
    if Cu1 is not None:
        parts.append(_block_triplets(Cu1, row0, layout.tau + (j + 1) * n))
    diag = np.arange(m * nx)
    rows = np.concatenate([p[0] for p in parts] + [diag, diag])
    cols = np.concatenate([p[1] for p in parts] + [layout.nu_pos + diag, layout.nu_neg + diag])
    vals = np.concatenate([p[2] for p in parts] + [-np.ones(m * nx), np.ones(m * nx)])
    defect_rows = slice(eq.count, eq.count + m * nx)
    eq.add(rows, cols, vals, -np.ravel(d))

    # eq 32-33: |X(m) - X_f| <= e; at a free end |r + G dX| <= e, the pose linearized.
    ne = layout.n_end
    ev = layout.e + np.arange(ne)
    if bounds.end_jacobian is None:
        G = sp.coo_matrix((np.ones(nx), (np.arange(nx), layout.X + m * nx + np.arange(nx))), (ne, layout.size))
    else:
        G0, Gm = bounds.end_jacobian
        G = sp.hstack([sp.coo_matrix(G0), sp.coo_matrix((ne, (m - 1) * nx)), sp.coo_matrix(Gm),
                       sp.coo_matrix((ne, layout.size - (m + 1) * nx))]).tocoo()
    r = np.arange(ne)
    for sign in (1.0, -1.0):
        ineq.add(np.r_[G.row, r], np.r_[G.col, ev], np.r_[sign * G.data, -np.ones(ne)],
                 -sign * bounds.end_error)

    # The final constraint of section 4 at a free end: the configuration chosen holds the payload.
    for knot, g, dg, gL, K1 in bounds.holding:
        rows, cols = np.nonzero(np.ones((len(g), n + 1)))
        block = np.hstack([dg, gL[:, None]])
        cols = np.where(cols < n, layout.X + knot * nx + cols, layout.mass)
        for sign in (1.0, -1.0):
            ineq.add(rows, cols, sign * block.ravel(), K1 - sign * g)

    # eq 36-37, exact in the velocity variables: -K1 <= tau + K2*qd <= K1 at the torque knots.
    lined = np.arange(n) if bounds.lined is None else np.asarray(bounds.lined, dtype=int)
    nl = len(lined)
    jj, ii = np.meshgrid(np.arange(K), lined, indexing="ij")
    tcol = (layout.tau + jj * n + ii).ravel()
    vcol = (layout.X + jj * nx + n + ii).ravel()
    rr = np.arange(K * nl)
    K2 = np.broadcast_to(bounds.K2[lined], (K, nl)).ravel()
    K1 = np.broadcast_to(bounds.K1[lined], (K, nl)).ravel()
    current = (traj.tau + bounds.K2 * bounds.velocity[:K])[:, lined].ravel()
    if layout.relax:  # diagnosis: each joint's bound widened by its sigma (an absolute variable)
        scol = layout.sigma + np.tile(lined, K)
        rows, cols = np.r_[rr, rr, rr], np.r_[tcol, vcol, scol]
        ineq.add(rows, cols, np.r_[np.ones(K * nl), K2, -np.ones(K * nl)], K1 - current)
        ineq.add(rows, cols, np.r_[-np.ones(K * nl), -K2, -np.ones(K * nl)], K1 + current)
    else:
        ineq.add(np.r_[rr, rr], np.r_[tcol, vcol], np.r_[np.ones(K * nl), K2], K1 - current)
        ineq.add(np.r_[rr, rr], np.r_[tcol, vcol], np.r_[-np.ones(K * nl), -K2], K1 + current)
    lazy = None
    if bounds.inside is not None:  # the same lines between the knots, where a step may reach them
        sv = bounds.scale[n: nx]
        moved = sv.copy()
        if bounds.spin_scale is not None:  # a wheel's spin moves with the base's rates, over its radius
            moved[WHEEL_SLOTS] = bounds.spin_scale
        reach = MARGIN + radius * (1.0 + bounds.K2 * moved / bounds.K1)
        blocks = between_knot_rows(layout, traj.tau, bounds.inside, bounds.K1, bounds.K2, lined, reach)
        if bounds.speed_limited is not None:
            fast = bounds.speed_limited
            reach = MARGIN + radius * sv[fast] / bounds.top_speed  # as far as a step can move a speed
            blocks += between_speed_rows(layout, bounds.inside, fast, bounds.top_speed, reach)
        lazy = LazyRows.of(blocks, layout.size, MARGIN)
    extra_eq, extra_ineq = bounds.rows
    for block in extra_eq:
        eq.add(*block)
    for block in extra_ineq:
        ineq.add(*block)

    # eq 29: joint limits at knots 1..m (and at a free start).
    if len(bounds.limited):
        first = 0 if bounds.start_fixed is not None and len(bounds.start_fixed) < nx else 1
        jj, ll = np.meshgrid(np.arange(first, m + 1), np.arange(len(bounds.limited)), indexing="ij")
        qcol = (layout.X + jj * nx + bounds.limited[ll]).ravel()
        pos = bounds.position[first:]
        ineq.add_identity(qcol, 1.0, (bounds.upper - pos).ravel())
        ineq.add_identity(qcol, -1.0, (pos - bounds.lower).ravel())

    # The planned joints' velocity limits where the task asks for them: |qd| <= top speed at knots 1..m.
    if bounds.speed_limited is not None and len(bounds.speed_limited):
        jj, ll = np.meshgrid(np.arange(1, m + 1), np.arange(len(bounds.speed_limited)), indexing="ij")
        vcol = (layout.X + jj * nx + n + bounds.speed_limited[ll]).ravel()
        v = bounds.velocity[1:, bounds.speed_limited]
        ineq.add_identity(vcol, 1.0, (bounds.top_speed - v).ravel())
        ineq.add_identity(vcol, -1.0, (v + bounds.top_speed).ravel())

    # The final constraint of section 4: 0 <= m_L <= static capacity at both end points.
    if np.isfinite(bounds.capacity):  # a joint that gravity does not load bounds nothing
        ineq.add_identity([layout.mass], 1.0, [bounds.capacity - traj.mass])
    ineq.add_identity([layout.mass], -1.0, [traj.mass])

    # Slacks and virtual controls are nonnegative.
    ineq.add_identity(np.arange(layout.e, layout.size), -1.0, np.zeros(layout.size - layout.e))

    # Trust region on the step (the fixed part of the start state excluded).
    tr = np.setdiff1d(np.arange(layout.e), layout.X + fixed)
    ineq.add_identity(tr, 1.0, radius * bounds.scale[tr])
    ineq.add_identity(tr, -1.0, radius * bounds.scale[tr])

    # eq 46: maximize m_L, penalize end-state slack and virtual control.
    c = np.zeros(layout.size)
    c[layout.mass] = -1.0
    c[layout.e: layout.nu_pos] = bounds.end_weight
    c[layout.nu_pos: layout.sigma] = np.tile(bounds.defect_weight, 2) if np.ndim(bounds.defect_weight) \
        else bounds.defect_weight
    if layout.relax:
        c[layout.sigma: layout.rho] = bounds.relax_weight

    # eq 36-37 on the torques the prescribed joints need, each with its priced relaxation.
    torque_rows = 0
    if bounds.prescribed is not None:
        blocks, (cols, cost) = prescribed_rows(layout, bounds.prescribed, radius * bounds.scale)
        for block in blocks:
            ineq.add(*block)
            torque_rows += len(block[3])
        c[cols] = cost

    # The ZMP in the support polygon shrunk by the margin, each row with its priced relaxation.
    if bounds.tipover is not None:
        block, (cols, cost) = tipover_rows(layout, bounds.tipover)
        ineq.add(*block)
        c[cols] = cost
    lp = LP.assemble(c, eq, ineq)
    lp.defect_rows = defect_rows
    lp.lazy = lazy
    lp.torque_rows = torque_rows
    return lp



def linear_defects(layout: Layout, lin, x: np.ndarray) -> np.ndarray:
    """The linear part ``C0 dX_j + C1 dX_{j+1} + Cu dtau + Cm dm`` of the defect rows at step ``x``."""
    _, C0, C1, Cu0, Cu1, Cm = lin
    dq, dv, dtau, dm, _, _ = layout.unpack(x)
    dX = np.hstack([dq, dv])
    out = np.einsum("kij,kj->ki", C0, dX[:-1]) + np.einsum("kij,kj->ki", C1, dX[1:]) + Cm * dm
    out += np.einsum("kij,kj->ki", Cu0, dtau[: layout.m])
    if Cu1 is not None:
        out += np.einsum("kij,kj->ki", Cu1, dtau[1:])
    return out
