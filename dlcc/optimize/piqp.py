"""PIQP's proximal interior-point method for the subproblems, with the trust region as bounds.

Clarabel takes every inequality as a row of its KKT system; most of a subproblem's are bounds on
one variable (the trust region's box, the slacks' and virtual controls' signs), which PIQP keeps
as bounds. Its set-up is reused while the rows keep their pattern: the second-order correction
changes only right-hand sides, and successive iterations only values. On the QPs of
``tasks/puma_dynamics.yaml`` it solves to Clarabel's objectives (within 1e-7) in as many
interior-point iterations; over the study's 22 tasks and four shipped ones
(``scripts/compare_lp_solvers.py``) the subproblems take a median 0.63 times Clarabel's time and a
solve 0.74 times, to the same payloads (within 1.4e-5), but on the Panda's pose ends as long (some of
its QPs do not converge, and go on to Clarabel). A subproblem it neither solves nor proves infeasible is
handed to Clarabel. Needs the ``piqp`` extra.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from .lp import LP, Clarabel, LPSolution

STATUS = {"PIQP_SOLVED": "Solved", "PIQP_PRIMAL_INFEASIBLE": "PrimalInfeasible",
          "PIQP_DUAL_INFEASIBLE": "DualInfeasible", "PIQP_MAX_ITER_REACHED": "MaxIterations",
          "PIQP_NUMERICS": "NumericalError", "PIQP_UNSOLVED": "Unsolved"}
TOLERANCE = 1e-9  # absolute and relative, as Clarabel's
# A subproblem it solves takes 19-22 interior-point iterations (at most 27 on the PUMA's and the UR5's,
# 66 on the Panda's pose ends, where 13 of 64 reach 250): beyond 50 Clarabel is the faster way on.
MAX_ITERATIONS = 50


class Split:
    """An :class:`LP`'s rows in PIQP's form: equalities ``A x = b``, rows ``G x <= h`` of two or more
    variables, and the one-variable rows as bounds ``lo <= x <= hi`` (the tightest row of each side
    of a variable is the one its multiplier goes back to)."""

    def __init__(self, lp: LP):
        n = lp.A.shape[1]
        A = lp.A.tocsr()
        A.eliminate_zeros()
        self.n_eq = lp.n_eq
        self.A, self.b = A[: lp.n_eq].tocsc(), lp.b[: lp.n_eq]
        ineq, h = A[lp.n_eq:], lp.b[lp.n_eq:]
        count = np.diff(ineq.indptr)
        self.rows = np.flatnonzero(count > 1)  # inequality rows kept as rows
        self.G, self.h = ineq[self.rows].tocsc(), h[self.rows]
        single = np.flatnonzero(count == 1)
        self.empty_met = bool(np.all(h[count == 0] >= 0.0))
        col = ineq.indices[ineq.indptr[single]]
        coef = ineq.data[ineq.indptr[single]]
        bound = h[single] / coef
        upper = coef > 0
        self.lo, self.hi = np.full(n, -np.inf), np.full(n, np.inf)
        np.minimum.at(self.hi, col[upper], bound[upper])
        np.maximum.at(self.lo, col[~upper], bound[~upper])
        self.single, self.col, self.coef, self.bound, self.upper = single, col, coef, bound, upper
        self.P = sp.csc_matrix((n, n)) if lp.P is None else sp.triu(lp.P, format="csc")
        self.pattern = tuple((M.shape, M.indptr.tobytes(), M.indices.tobytes())
                             for M in (self.P, self.A, self.G)) + (self.single.tobytes(),)

    def duals(self, result, n_rows: int) -> np.ndarray:
        """The multipliers in the :class:`LP`'s row order and Clarabel's sign (``P x + c + A'z = 0``)."""
        z = np.zeros(n_rows)
        z[: self.n_eq] = result.y
        ineq = z[self.n_eq:]
        ineq[self.rows] = result.z_u
        # a bound's multiplier to the row that sets it: a x_j <= h is x_j <= h/a for a > 0, >= for a < 0
        tight = np.flatnonzero(np.where(self.upper, self.bound <= self.hi[self.col],
                                        self.bound >= self.lo[self.col]))
        _, first = np.unique(self.col[tight] * 2 + self.upper[tight], return_index=True)
        owner = tight[first]  # one row per side of a bound
        bz = np.where(self.upper, np.asarray(result.z_bu)[self.col], np.asarray(result.z_bl)[self.col])
        ineq[self.single[owner]] = (bz / np.abs(self.coef))[owner]
        return z


class PIQP:
    """Solves the subproblems in the form of :class:`~dlcc.optimize.lp.LP` with PIQP, falling back on
    Clarabel for one it neither solves nor proves infeasible."""

    name = "piqp"
    solves_qp = True

    def __init__(self):
        try:
            import piqp
        except ImportError:
            raise InputError("--lp-solver piqp needs the piqp package; install it with "
                             "pip install 'dlcc[piqp]' (or pip install piqp), or use the default "
                             "solver, clarabel.") from None
        self.piqp = piqp
        self.solver, self.pattern = None, None
        self.fallback = Clarabel()

    def solve(self, lp: LP) -> LPSolution:
        start = time.perf_counter()
        split = Split(lp)
        if not split.empty_met:
            elapsed = time.perf_counter() - start
            return LPSolution(np.zeros(lp.A.shape[1]), np.inf, "PrimalInfeasible", elapsed)
        data = {"P": split.P, "c": np.asarray(lp.c, float), "A": split.A, "b": split.b, "G": split.G,
                "h_u": split.h, "x_l": split.lo, "x_u": split.hi}
        if self.solver is not None and split.pattern == self.pattern:
            self.solver.update(**data)
        else:
            self.solver = self.piqp.SparseSolver()
            settings = self.solver.settings
            settings.verbose = False
            settings.eps_abs = settings.eps_rel = TOLERANCE
            settings.max_iter = MAX_ITERATIONS
            self.solver.setup(**data)
            self.pattern = split.pattern
        status = STATUS.get(self.solver.solve().name, "Unsolved")
        elapsed = time.perf_counter() - start
        if status not in ("Solved", "PrimalInfeasible"):
            self.solver, self.pattern = None, None   # a fresh set-up next time
            sol = self.fallback.solve(lp)
            sol.solve_time += elapsed
            return sol
        result = self.solver.result
        x = np.array(result.x)
        Px = split.P @ x
        objective = float(lp.c @ x + x @ Px - 0.5 * np.sum(split.P.diagonal() * x * x))
        return LPSolution(x, objective, status, elapsed, split.duals(result, lp.A.shape[0]))
