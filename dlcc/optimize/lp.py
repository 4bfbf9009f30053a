"""A sparse LP (or QP) in Clarabel's form and its solution.

``min c'x + x'Px/2  s.t.  A x + s = b,  s in {0}^n_eq x R+^n_ineq`` (equality rows first, as
Clarabel's ZeroCone then NonnegativeCone; ``P`` upper triangular, absent for an LP). Rows are
collected in blocks, then assembled once as CSC.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import clarabel
import numpy as np
import scipy.sparse as sp

from ..errors import InputError, SolverError

MAX_ITERATIONS = 400  # Clarabel's interior-point iterations on a subproblem
# ... on a QP solved again equilibrated after its plain solve fell short: TIAGo's are solved so in 23-24, and
# the m = 200 UR5 study task ur5_02's ran the whole 400 (0.43 s each) to end AlmostSolved as the plain one had.
EQUILIBRATED_ITERATIONS = 50


class RowBlocks:
    """Accumulates COO triplets and right-hand sides for one cone (equality or inequality)."""

    def __init__(self):
        self.rows, self.cols, self.vals, self.rhs = [], [], [], []
        self.count = 0

    def add(self, rows, cols, vals, rhs) -> None:
        """Add a block whose row indices are local (0..len(rhs)-1)."""
        rows, cols, vals = (np.asarray(a).ravel() for a in (rows, cols, vals))
        self.rows.append(rows + self.count)
        self.cols.append(cols.astype(np.int64))
        self.vals.append(vals.astype(float))
        rhs = np.asarray(rhs, dtype=float).ravel()
        self.rhs.append(rhs)
        self.count += len(rhs)

    def add_identity(self, cols, sign, rhs) -> None:
        """Add rows ``sign * x[cols] (+ s) = rhs``."""
        cols = np.asarray(cols).ravel()
        self.add(np.arange(len(cols)), cols, np.full(len(cols), float(sign)), rhs)

    def arrays(self):
        cat = lambda parts, dt: np.concatenate(parts).astype(dt) if parts else np.zeros(0, dt)
        return cat(self.rows, np.int64), cat(self.cols, np.int64), cat(self.vals, float), cat(self.rhs, float)


def knot_rows(layout, j, k, dX, dtau, dm, slack0: int):
    """One LP row per (knot ``j``, row ``k``) of a quantity linearized at the torque knots, on the
    knot's state and torques, the payload, and its own relaxation ``s`` at ``slack0 + j*R + k``
    (``R = dX.shape[1]``), coefficient -1.

    Args:
        dX, dtau, dm: The quantity's Jacobians (K, R, 2n), (K, R, n), (K, R).

    Returns:
        (rows, cols, slope): local row indices, columns and the coefficients without the relaxation's,
        which come last in ``cols`` (one per row).
    """
    nx, n, R = dX.shape[2], dtau.shape[2], dX.shape[1]
    count = len(j)
    row = np.arange(count)
    xcols = layout.X + j[:, None] * nx + np.arange(nx)
    tcols = layout.tau + j[:, None] * n + np.arange(n)
    rows = np.concatenate([np.repeat(row, nx), np.repeat(row, n), row, row])
    cols = np.concatenate([xcols.ravel(), tcols.ravel(), np.full(count, layout.mass), slack0 + j * R + k])
    slope = np.concatenate([dX[j, k].ravel(), dtau[j, k].ravel(), dm[j, k]])
    return rows, cols, slope


LAZY_TOL = 1e-7    # a lazy row is broken when its solution passes its bound by this share of it
LAZY_ROUNDS = 8    # solves that take the rows broken so far; then every row at once


@dataclass
class LazyRows:
    """Inequality rows ``A x <= b`` that a program takes only where its solution would break them.

    A cutting-plane loop (:meth:`LP.taking`, ``Method.solve``): the program is solved with the rows
    in ``first`` (those near their bound at the iterate), then again with every row its solution
    broke, until it breaks none. Its last solution then meets all of them, and being optimal for
    fewer rows it is optimal for all: the program's own solution, at the cost of a few smaller solves.

    Attributes:
        A: (r, size) CSR rows.
        b: (r,) right-hand sides.
        bound: (r,) each row's scale (the K1 or speed limit it bounds): ``LAZY_TOL`` is relative to it.
        first: (r,) bool, the rows taken from the start.
    """

    A: sp.csr_matrix
    b: np.ndarray
    bound: np.ndarray
    first: np.ndarray

    @classmethod
    def of(cls, blocks, size: int, margin: float) -> LazyRows | None:
        """The rows of ``(rows, cols, vals, rhs, bound)`` blocks; those whose right-hand side is within
        ``margin`` of their bound come first. None for no rows."""
        rows = RowBlocks()
        for block in blocks:
            rows.add(*block[:4])
        if not rows.count:
            return None
        r, c, v, b = rows.arrays()
        bound = np.concatenate([np.asarray(block[4], float) for block in blocks])
        return cls(sp.csr_matrix((v, (r, c)), shape=(rows.count, size)), b, bound, b < margin * bound)

    def broken(self, x: np.ndarray) -> np.ndarray:
        """(r,) bool: the rows ``x`` breaks."""
        return self.A @ x[: self.A.shape[1]] - self.b > LAZY_TOL * self.bound


@dataclass
class LP:
    """A built LP: objective ``c``, constraint matrix ``A`` (CSC), ``b``, cone sizes; with ``P``
    (upper triangle, CSC) it is a QP."""

    c: np.ndarray
    A: sp.csc_matrix
    b: np.ndarray
    n_eq: int
    n_ineq: int
    P: sp.csc_matrix | None = None
    defect_rows: slice | None = None  # the dynamics' rows among the equalities (their multipliers price them)
    equilibrate: bool = False  # Ruiz equilibration of a QP's KKT matrix too (an LP's always)
    lazy: LazyRows | None = None  # inequality rows taken only where a solution breaks them
    torque_rows: int = 0  # rows of the prescribed and held joints' lines, which curve as the defects do

    @classmethod
    def assemble(cls, c, eq: RowBlocks, ineq: RowBlocks) -> "LP":
        r1, c1, v1, b1 = eq.arrays()
        r2, c2, v2, b2 = ineq.arrays()
        A = sp.csc_matrix((np.concatenate([v1, v2]), (np.concatenate([r1, r2 + eq.count]),
                                                       np.concatenate([c1, c2]))),
                          shape=(eq.count + ineq.count, len(c)))
        return cls(np.asarray(c, float), A, np.concatenate([b1, b2]), eq.count, ineq.count)

    def taking(self, take: np.ndarray) -> LP:
        """This program with its lazy rows ``take`` (bool mask) as inequalities after its own, and no
        lazy rows: its solution indexes like this one's, its multipliers after this one's rows too."""
        lazy, ncols = self.lazy, self.A.shape[1]
        rows = lazy.A[take]  # on the layout's columns; a program may have more after them
        rows = sp.csr_matrix((rows.data, rows.indices, rows.indptr), shape=(rows.shape[0], ncols))
        return replace(self, A=sp.vstack([self.A, rows], format="csc"), b=np.r_[self.b, lazy.b[take]],
                       n_ineq=self.n_ineq + int(take.sum()), lazy=None)

    def without(self, columns: slice):
        """This program with the variables ``columns`` held at zero, and the map of its solution back.

        The columns are removed, and so are the inequality rows they leave empty (their bounds):
        a smaller KKT system. The map puts zeros back at the removed columns and rows, so the
        solution indexes like one of this program.
        """
        keep = np.r_[np.arange(columns.start), np.arange(columns.stop, self.A.shape[1])]
        A = self.A[:, keep]
        used = np.zeros(A.shape[0], bool)
        used[A.indices] = True
        used[: self.n_eq] = True   # an equality row is never dropped, so the multipliers' rows stay put
        rows = np.flatnonzero(used)
        if not np.all(self.b[~used] >= 0.0):
            raise ValueError("a row left empty by the removed columns cannot be met")
        reduced = LP(self.c[keep], A[rows], self.b[rows], self.n_eq, len(rows) - self.n_eq,
                     None if self.P is None else sp.triu(self.P[keep][:, keep], format="csc"),
                     self.defect_rows, self.equilibrate, torque_rows=self.torque_rows)

        def expand(sol: LPSolution) -> LPSolution:
            x = np.zeros(self.A.shape[1])
            x[keep] = sol.x
            duals = None
            if sol.duals is not None:
                duals = np.zeros(self.A.shape[0])
                duals[rows] = sol.duals
            return LPSolution(x, sol.objective, sol.status, sol.solve_time, duals)

        return reduced, expand

    @property
    def shape(self):
        return self.A.shape

    @property
    def nnz(self) -> int:
        return int(self.A.nnz)


@dataclass
class LPSolution:
    """Clarabel's answer: primal ``x``, objective value, status name, solve time [s] and the rows'
    multipliers ``z`` (``P x + c + A'z = 0``; None where a solution was mapped from another form)."""

    x: np.ndarray
    objective: float
    status: str
    solve_time: float
    duals: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.status in ("Solved", "AlmostSolved")


def solve_lp(lp: LP, tol: float = 1e-9, refine: bool = True, max_iter: int = MAX_ITERATIONS) -> LPSolution:
    """Solve ``lp`` (an LP or a QP) with Clarabel, in at most ``max_iter`` interior-point iterations;
    solver failures are raised as :class:`SolverError`.

    ``refine``: Clarabel's iterative refinement of each KKT solve (its default). Off, the
    interior-point iteration corrects the regularized solves' error itself; on the subproblems of
    ``tasks/puma_dynamics.yaml`` it takes as many iterations, to objectives within 1e-9, in half the time.
    """
    return _clarabel(lp, tol, refine, max_iter=max_iter)[0]


def _clarabel(lp: LP, tol: float, refine: bool, solver=None, max_iter: int = MAX_ITERATIONS):
    """:func:`solve_lp`, and the Clarabel solver it used. With ``solver``, one set up for a program
    with the same ``P``, ``A`` and cones, only ``c`` and ``b`` are updated: no new symbolic analysis
    of the KKT system."""
    start = time.perf_counter()
    try:
        if solver is None:
            settings = clarabel.DefaultSettings()
            settings.verbose = False
            settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = tol
            settings.max_iter = max_iter
            settings.iterative_refinement_enable = refine
            settings.presolve_enable = False  # no row has an infinite bound; data updates need it off
            if lp.P is not None:
                # Ruiz equilibration of the KKT matrix mixes the tiny quadratic terms with the rows of
                # weight 1e4 and stalls the QP (270 iterations, AlmostSolved, on the UR5 task); the rows
                # are already scaled as rates, and without it the QP takes about 22. Clarabel.solve
                # asks for it (LP.equilibrate) for a QP that does not solve without.
                settings.equilibrate_enable = lp.equilibrate
            n = lp.A.shape[1]
            cones = [clarabel.ZeroConeT(lp.n_eq), clarabel.NonnegativeConeT(lp.n_ineq)]
            P = lp.P if lp.P is not None else sp.csc_matrix((n, n))
            solver = clarabel.DefaultSolver(P, lp.c, lp.A, lp.b, cones, settings)
        else:
            solver.update(q=lp.c, b=lp.b)
        sol = solver.solve()
    except BaseException as exc:  # a Rust panic surfaces as PanicException (BaseException)
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise SolverError(f"Clarabel failed while setting up or solving the LP: {exc}") from None
    elapsed = time.perf_counter() - start
    return LPSolution(np.asarray(sol.x), float(sol.obj_val), str(sol.status).split(".")[-1], elapsed,
                      np.asarray(sol.z)), solver


def _same_matrices(a: LP, b: LP) -> bool:
    """Whether two programs share ``P``, ``A`` and their cones (so one's solver solves the other)."""
    if ((a.n_eq, a.n_ineq, a.equilibrate) != (b.n_eq, b.n_ineq, b.equilibrate)
            or (a.P is None) != (b.P is None)):
        return False
    pairs = [(a.A, b.A)] + ([] if a.P is None else [(a.P, b.P)])
    return all(x.shape == y.shape and x.nnz == y.nnz and np.array_equal(x.indptr, y.indptr)
               and np.array_equal(x.indices, y.indices) and np.array_equal(x.data, y.data) for x, y in pairs)


class Clarabel:
    """Clarabel's interior-point method, each LP or QP solved afresh (the default); a program that
    differs from the last one only in ``c`` and ``b`` (the second-order correction's) reuses its
    solver's set-up."""

    name = "clarabel"
    solves_qp = True

    def __init__(self):
        self.last = None  # the last program solved without refinement, and its solver
        self.equilibrated = False  # QPs are solved equilibrated first: one was where the plain one failed

    def solve(self, lp: LP) -> LPSolution:
        """Without iterative refinement first (:func:`solve_lp`). Where that neither solves to the full
        tolerance nor proves the program infeasible (a certificate is checked to the same tolerance
        either way), a QP is solved again equilibrated (a moving base's rows, priced by impulse, span
        the whole robot's mass down to a wrist's inertia: TIAGo's QPs that end AlmostSolved after
        124-144 interior-point iterations are solved so in 23-24; in at most 50 here), and then
        with the refinement.

        Once an equilibrated QP has solved where the plain one did not, the next ones are solved
        equilibrated first (the plain solves of TIAGo's QPs that do end Solved take 88-313 iterations),
        until one fails so."""
        first = lp
        if self.equilibrated and lp.P is not None and not lp.equilibrate:
            first = replace(lp, equilibrate=True)
        reuse = self.last[1] if self.last is not None and _same_matrices(self.last[0], first) else None
        sol, solver = _clarabel(first, 1e-9, False, reuse)
        self.last = (first, solver)
        spent = sol.solve_time
        # Every step variable is boxed by the trust region and every other one is nonnegative and
        # priced, so no subproblem is unbounded: a certificate of dual infeasibility is the tolerances'
        # (defect rows priced at 1e5 times a moving base's impulse weights); it is solved again.
        if sol.status == "Solved" or sol.status == "PrimalInfeasible":
            return sol
        if first is not lp:  # equilibrated first and failed: plain again from here on
            self.equilibrated = False
            sol = solve_lp(lp, refine=False)
            spent += sol.solve_time
            if sol.status == "Solved" or sol.status == "PrimalInfeasible":
                sol.solve_time = spent
                return sol
        elif lp.P is not None and not lp.equilibrate:
            sol = solve_lp(replace(lp, equilibrate=True), refine=False, max_iter=EQUILIBRATED_ITERATIONS)
            spent += sol.solve_time
            if sol.status == "Solved":
                self.equilibrated = True
                sol.solve_time = spent
                return sol
        refined = solve_lp(lp)
        refined.solve_time += spent
        return refined


def make_lp_solver(name: str = "clarabel"):
    """The subproblem solver a solve asks for: "clarabel" (the default), "highs" (:mod:`.highs`) or
    "piqp" (:mod:`.piqp`)."""
    if name == "clarabel":
        return Clarabel()
    if name == "highs":
        from .highs import HiGHS

        return HiGHS()
    if name == "piqp":
        from .piqp import PIQP

        return PIQP()
    from . import LP_SOLVERS

    raise InputError(f'LP solver "{name}" is not known; use one of {", ".join(LP_SOLVERS)}.')
