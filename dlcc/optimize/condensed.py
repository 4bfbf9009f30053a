"""The paper's condensed LP of one ILP iteration (eq 20-45): the states eliminated.

The sparse LP of :mod:`dlcc.transcription` keeps every state as a variable. The paper instead
propagates the linearized one-step map (eq 14) from the fixed start state, so that each state is
an affine function of the inputs (eq 20-26), and writes every constraint on the inputs alone
(eq 32-45). This module builds that form from the same linearization, in step form:

    dX_k = X_h(k) + beta_k dm + sum_i alpha_ki u_i,      k = 1..m            (eq 20)

with the inputs ``u`` being the torques, through the change of variable of eq 40 (``Y = b_u - tau``),
and the virtual controls ``nu`` of the sparse LP. The decision vector is

    w = [Y_0 .. Y_{K-1} | dm_L | e | nu+ | nu-]

and every constraint of the sparse LP is kept: the end slack (eq 32-33), the torque-speed lines
(eq 36-41, exact in the propagated velocity rather than at the previous iterate's velocity as
in eq 38-39), the joint limits (eq 42-44), the payload bounds, and the trust region, whose state
part now bounds the propagated states. The optimum is the sparse LP's; the constraint rows on
the states are dense, so the nonzeros grow with the square of the knots.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.linalg import lapack

from .lp import LP, LPSolution
from ..trajectory import Trajectory
from .transcription import Layout, StepBounds


@dataclass
class OneStep:
    """The one-step map of eq 14 in step form, per interval j = 0..m-1.

    ``dX_{j+1} = G_j dX_j + H_j dtau_j + H1_j dtau_{j+1} + B_j dm + N_j nu_j + D_j``.

    Attributes:
        G: (m, 2n, 2n), eq 15.
        H, H1: (m, 2n, n) on the torques at the interval's start and end, eq 16 (H1 zero for Euler).
        B: (m, 2n), eq 17.
        D: (m, 2n), eq 18-19 (the defect of the current iterate, carried through the step).
        N: (m, 2n, 2n) on the virtual control.
    """

    G: np.ndarray
    H: np.ndarray
    H1: np.ndarray
    B: np.ndarray
    D: np.ndarray
    N: np.ndarray


def one_step(lin) -> OneStep:
    """Solve the linearized defect rows for the next state (eq 14-19).

    The rows are ``C0 dX_j + C1 dX_{j+1} + Cu0 dtau_j + Cu1 dtau_{j+1} + Cm dm - nu_j = -d_j``; for
    Euler ``C1`` is the identity, for the trapezoidal rule it is not, so every block is
    ``-C1^-1`` times its own (one batched solve).
    """
    d, C0, C1, Cu0, Cu1, Cm = lin
    m, nx, n = Cu0.shape
    Cu1 = np.zeros_like(Cu0) if Cu1 is None else Cu1
    rhs = np.concatenate([C0, Cu0, Cu1, Cm[:, :, None], d[:, :, None],
                          np.broadcast_to(-np.eye(nx), (m, nx, nx))], axis=2)
    S = -np.linalg.solve(C1, rhs)
    cut = np.cumsum([nx, n, n, 1, 1])
    G, H, H1, B, D, N = np.split(S, cut, axis=2)
    return OneStep(G, H, H1, B[:, :, 0], D[:, :, 0], N)


def propagate(step: OneStep, t0: np.ndarray):
    """The affine map from the inputs to the states of knots 1..m (eq 20-26).

    The inputs are ``[Y | dm | nu]`` with ``dtau = t0 - Y`` (eq 40 in step form). The recursion
    ``dX_{k+1} = G_k dX_k + (inputs of interval k)`` from ``dX_0 = 0`` (eq 21) is forward
    substitution on the block lower-bidiagonal system ``(I - S_G) dX = R``; one banded triangular
    solve runs it for every input column at once, which yields the products ``G_{k-1}..G_{i+1}``
    of eq 25 applied to each input block (alpha_ki, eq 25-26), beta_k (eq 23-24) and X_h (eq 22).

    Args:
        step: The one-step map of eq 14.
        t0: Torque step at Y = 0, ``b_u - tau``, shape (K, n).

    Returns:
        Xh: (m*2n,) the states' constant part, knot-major.
        T: (m*2n, K*n + 1 + m*2n) the states' dependence on ``[Y | dm | nu]``; block-lower-triangular.
    """
    G, H, H1 = step.G, step.H, step.H1
    m, nx, n = H.shape
    K = len(t0)
    nY = K * n
    ncore = nY + 1 + m * nx

    # Right-hand side R of the recursion: interval j's inputs in block row j (the state X_{j+1}).
    R = np.zeros((m, nx, ncore + 1))
    j, a, b = np.ogrid[:m, :nx, :n]
    R[j, a, j * n + b] = -H                                   # Y_j, through dtau_j = t0_j - Y_j
    if K > m:
        R[j, a, (j + 1) * n + b] -= H1                        # Y_{j+1} (trapezoidal)
    R[:, :, nY] = step.B
    j, a, c = np.ogrid[:m, :nx, :nx]
    R[j, a, nY + 1 + j * nx + c] = step.N
    t_next = t0[1:] if K > m else np.zeros((m, n))
    R[:, :, -1] = (np.einsum("jab,jb->ja", H, t0[:m]) + np.einsum("jab,jb->ja", H1, t_next) + step.D)

    # Lower band storage of I - S_G (bandwidth 2*2n - 1): ab[i - j, j] = L[i, j].
    ab = np.zeros((2 * nx, m * nx))
    ab[0] = 1.0
    if m > 1:
        k, a, c = np.ogrid[1:m, :nx, :nx]
        ab[nx + a - c, (k - 1) * nx + c] = -G[1:]                # G_0 acts on dX_0 = 0
    X, info = lapack.dtbtrs(ab, R.reshape(m * nx, ncore + 1), uplo="L", overwrite_b=1)
    if info != 0:
        raise np.linalg.LinAlgError(f"banded forward substitution failed (LAPACK info {info})")
    return X[:, -1].copy(), X[:, :-1]


@dataclass
class CondensedLP:
    """The condensed LP and the map of its solution back to the sparse layout.

    Attributes:
        lp: The LP over ``w = [Y | dm | e | nu+ | nu-]`` (inequality rows only).
        layout: The sparse LP's layout.
        Xh, T: The propagated states, ``dX_{1..m} = Xh + T [Y | dm | nu]`` (eq 20).
        t0: ``b_u - tau`` at the torque knots, shape (K, n): ``dtau = t0 - Y``.
        c: The sparse LP's objective, to value an expanded point.
    """

    lp: LP
    layout: Layout
    Xh: np.ndarray
    T: np.ndarray
    t0: np.ndarray
    c: np.ndarray

    def expand(self, sol: LPSolution) -> LPSolution:
        """The same solution in the sparse layout: states by propagation, ``dtau = t0 - Y``."""
        L = self.layout
        nY = L.tau_knots * L.n
        w = np.asarray(sol.x, float)
        Y, dm = w[:nY], w[nY]
        e = w[nY + 1: nY + 1 + L.nx]
        nu_pos = w[nY + 1 + L.nx: nY + 1 + L.nx + L.m * L.nx]
        nu_neg = w[nY + 1 + L.nx + L.m * L.nx:]
        dX = self.Xh + self.T @ np.r_[Y, dm, nu_pos - nu_neg]
        x = np.concatenate([np.zeros(L.nx), dX, self.t0.ravel() - Y, [dm], e, nu_pos, nu_neg])
        return LPSolution(x, float(self.c @ x), sol.status, sol.solve_time)


def build_condensed_lp(layout: Layout, traj: Trajectory, lin, bounds: StepBounds,
                       radius: float) -> CondensedLP:
    """The condensed LP of one iteration (eq 20-46 in step form), equivalent to ``build_lp``.

    Args:
        layout: The sparse LP's layout (sizes and offsets).
        traj: The current iterate.
        lin: ``(d, C0, C1, Cu0, Cu1, Cm)`` from :meth:`Transcription.linearize`.
        bounds: The bounds of the step.
        radius: Trust-region radius, relative to ``bounds.scale``.
    """
    n, m, nx, K = layout.n, layout.m, layout.nx, layout.tau_knots
    nY = K * n
    n_nu = m * nx
    col_dm, col_e = nY, nY + 1
    col_nu = col_e + nx
    nw = col_nu + 2 * n_nu

    # eq 38-40: b_u = K1 - K2 qd at the current velocities, tau = b_u - Y.
    b_u = bounds.K1 - bounds.K2 * bounds.velocity[:K]
    b_l = -bounds.K1 - bounds.K2 * bounds.velocity[:K]
    t0 = b_u - traj.tau[:K]
    Xh, T = propagate(one_step(lin), t0)
    # States on w: the end slack does not enter them, nu- enters with the opposite sign of nu+.
    core = sp.csr_matrix(T)
    Tw = sp.hstack([core[:, : nY + 1], sp.csr_matrix((m * nx, nx)), core[:, nY + 1:], -core[:, nY + 1:]],
                   format="csr")

    def state_rows(knots, comps):
        """Row indices into Tw/Xh of components ``comps`` at knots ``knots`` (1..m), knot-major."""
        return ((np.asarray(knots)[:, None] - 1) * nx + np.asarray(comps)[None, :]).ravel()

    def select(cols, sign=1.0):
        """Rows ``sign * w[cols]``, one per column."""
        cols = np.asarray(cols).ravel()
        return sp.csr_matrix((np.full(len(cols), float(sign)), (np.arange(len(cols)), cols)),
                             shape=(len(cols), nw))

    blocks, rhs = [], []

    def add(A, b):
        blocks.append(A)
        rhs.append(np.ravel(b))

    # eq 32-33: |X(m) - X_f| <= e, X(m) propagated.
    end = state_rows([m], np.arange(nx))
    e_cols = col_e + np.arange(nx)
    add(Tw[end] - select(e_cols), -bounds.end_error - Xh[end])
    add(-Tw[end] - select(e_cols), bounds.end_error + Xh[end])

    # eq 36-41, exact: -K1 <= (b_u - Y) + K2 (qd + dqd) <= K1, i.e. 0 <= Y - K2 dqd <= b_u - b_l.
    # The start velocity is fixed (dqd_0 = 0): there the rows are eq 40-41 themselves.
    K2 = np.tile(bounds.K2, K)
    Y_cols = np.arange(nY)
    vel = state_rows(np.arange(1, K), n + np.arange(n))
    K2v = sp.diags(K2[n:])
    Vw = sp.vstack([sp.csr_matrix((n, nw)), K2v @ Tw[vel]], format="csr")
    K2Xh = np.r_[np.zeros(n), K2[n:] * Xh[vel]]
    add(Vw - select(Y_cols), -K2Xh)
    add(select(Y_cols) - Vw, (b_u - b_l).ravel() + K2Xh)

    # eq 42-44: joint limits at knots 1..m on the propagated positions.
    if len(bounds.limited):
        q = state_rows(np.arange(1, m + 1), bounds.limited)
        pos = bounds.position[1:].ravel()
        add(Tw[q], np.tile(bounds.upper, m) - pos - Xh[q])
        add(-Tw[q], pos - np.tile(bounds.lower, m) + Xh[q])

    # The final constraint of section 4: 0 <= m_L <= static capacity at both end points.
    if np.isfinite(bounds.capacity):
        add(select([col_dm]), [bounds.capacity - traj.mass])
    add(select([col_dm], -1.0), [traj.mass])

    # Slacks and virtual controls are nonnegative.
    add(select(np.arange(col_e, nw), -1.0), np.zeros(nw - col_e))

    # Trust region: on the propagated states of knots 1..m, on dtau = t0 - Y and on dm.
    sX = bounds.scale[nx: (m + 1) * nx]
    sT = bounds.scale[(m + 1) * nx: (m + 1) * nx + nY]
    sm = bounds.scale[-1]
    add(Tw, radius * sX - Xh)
    add(-Tw, radius * sX + Xh)
    add(select(Y_cols, -1.0), radius * sT - t0.ravel())
    add(select(Y_cols), radius * sT + t0.ravel())
    add(select([col_dm]), [radius * sm])
    add(select([col_dm], -1.0), [radius * sm])

    # eq 46: maximize m_L, penalize end-state slack and virtual control.
    c = np.zeros(nw)
    c[col_dm] = -1.0
    c[col_e: col_nu] = bounds.end_weight
    c[col_nu:] = bounds.defect_weight
    A = sp.vstack(blocks, format="csr").tocsc()  # stacking CSR blocks is a concatenation
    b = np.concatenate(rhs)
    lp = LP(c, A, b, 0, A.shape[0])

    c_sparse = np.zeros(layout.size)
    c_sparse[layout.mass] = -1.0
    c_sparse[layout.e: layout.nu_pos] = bounds.end_weight
    c_sparse[layout.nu_pos:] = bounds.defect_weight
    return CondensedLP(lp, layout, Xh, T, t0, c_sparse)
