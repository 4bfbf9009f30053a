"""HiGHS's simplex for the paper's LP, each subproblem warm-started from the previous one's basis.

An interior-point method such as Clarabel starts every LP afresh; the subproblems of successive
iterations differ only in their coefficients, so the basis of the last one is a few pivots from
the next one's. On ``tasks/puma_dynamics.yaml`` (m = 50, ``--method ilp``) HiGHS solves the
iteration's LPs in a median of 5.8 ms from the previous basis (43 ms cold) against Clarabel's
20 ms. HiGHS's QP solver is an active-set method that takes far longer on the regularized
method's QPs, so it serves the LP methods only. Needs the ``highs`` extra (``highspy``).
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from ..errors import InputError
from .lp import LP, LPSolution

STATUS = {"kOptimal": "Solved", "kInfeasible": "PrimalInfeasible", "kUnbounded": "DualInfeasible",
          "kUnboundedOrInfeasible": "DualInfeasible", "kIterationLimit": "MaxIterations",
          "kTimeLimit": "MaxTime"}


def _quiet(make):
    """``make()`` with the process's standard output closed: HiGHS's constructor prints its banner
    from C++, before any option can silence it."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            return make()
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class HiGHS:
    """Solves a sequence of LPs in the form of :class:`~dlcc.optimize.lp.LP`, each from the basis of
    the last one of the same shape."""

    name = "highs"
    solves_qp = False

    def __init__(self):
        try:
            import highspy
        except ImportError:
            raise InputError("--lp-solver highs needs the highspy package; install it with "
                             "pip install 'dlcc[highs]' (or pip install highspy), or use the default "
                             "solver, clarabel.") from None
        self.highspy = highspy
        self.highs = _quiet(highspy.Highs)
        self.highs.setOptionValue("output_flag", False)
        self.basis, self.shape = None, None

    def solve(self, lp: LP) -> LPSolution:
        if lp.P is not None:
            raise InputError("HiGHS solves the LP methods' subproblems only; the qp method's are QPs. "
                             "Use --method ilp with --lp-solver highs, or the default solver, clarabel.")
        h = self.highs
        h.clearModel()
        h.passModel(self._model(lp))
        if self.basis is not None and self.shape == lp.A.shape:
            h.setBasis(self.basis)
        start = time.perf_counter()
        h.run()
        elapsed = time.perf_counter() - start
        status = STATUS.get(h.getModelStatus().name, h.getModelStatus().name)
        sol = h.getSolution()
        if status == "Solved":
            self.basis, self.shape = h.getBasis(), lp.A.shape
        # Clarabel's sign: P x + c + A'z = 0; HiGHS's row duals y satisfy c - A'y = reduced costs.
        return LPSolution(np.asarray(sol.col_value), float(h.getInfo().objective_function_value), status,
                          elapsed, -np.asarray(sol.row_dual))

    def _model(self, lp: LP):
        """``lp`` as a HiGHS model: equality rows ``b <= Ax <= b``, inequality rows ``Ax <= b``."""
        hs = self.highspy
        n, inf = lp.A.shape[1], hs.kHighsInf
        A = lp.A.tocsc()
        model = hs.HighsLp()
        model.num_col_, model.num_row_ = n, A.shape[0]
        model.col_cost_ = np.asarray(lp.c, float)
        model.col_lower_, model.col_upper_ = np.full(n, -inf), np.full(n, inf)
        model.row_lower_ = np.r_[lp.b[: lp.n_eq], np.full(lp.n_ineq, -inf)]
        model.row_upper_ = np.asarray(lp.b, float)
        model.a_matrix_.format_ = hs.MatrixFormat.kColwise
        model.a_matrix_.start_, model.a_matrix_.index_, model.a_matrix_.value_ = A.indptr, A.indices, A.data
        return model
