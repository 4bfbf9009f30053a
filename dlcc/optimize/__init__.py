"""The optimizer: the transcription of the dynamics, the subproblem of one step, and the methods.

A method is one file beside its siblings: :mod:`.ilp` (the paper's LP per iteration) and
:mod:`.qp` (the same rows with a torque-rate price and a proximal term), both driven by the
trust-region iteration of :mod:`.method`.
"""

from __future__ import annotations

from ..errors import InputError

METHODS = ("qp", "ilp")
LP_SOLVERS = ("clarabel", "highs", "piqp")


def make_method(problem, method: str = "qp", formulation: str = "sparse", lp_solver: str = "clarabel"):
    """The method a solve asks for: "qp" (the default) or the paper's "ilp", its subproblems solved by
    "clarabel" (the default), "piqp", or "highs" (the LP methods only)."""
    if method == "ilp":
        from .ilp import ILP

        return ILP(problem, formulation, lp_solver=lp_solver)
    if method == "qp":
        if lp_solver == "highs":
            raise InputError("the qp method's subproblems are QPs, which Clarabel or PIQP solve; --lp-solver "
                             "highs serves the LP method: use --method ilp with it.")
        if formulation != "sparse":
            raise InputError(f'formulation "{formulation}" is the paper\'s condensed LP; it goes with '
                             "--method ilp (the qp method keeps the states as variables).")
        from .qp import RegularizedQP

        return RegularizedQP(problem, lp_solver=lp_solver)
    raise InputError(f'method "{method}" is not known; use one of {", ".join(METHODS)}.')
