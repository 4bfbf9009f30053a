"""The optimizer: the transcription of the dynamics, the subproblem of one step, and the methods.

A method is one file beside its siblings: :mod:`.ilp` (the paper's LP per iteration) and
:mod:`.qp` (the same rows with a torque-rate price and a proximal term), both driven by the
trust-region iteration of :mod:`.method`.

The choices the command line offers (methods, subproblem solvers, transcriptions) and the knot
count's check live here, in a module that imports nothing heavy: ``dlcc --help`` reads them.
"""

from __future__ import annotations

from ..errors import InputError

METHODS = ("qp", "ilp")
LP_SOLVERS = ("clarabel", "highs", "piqp")
TRANSCRIPTIONS = ("rk4", "trapezoidal", "euler")
MAX_KNOTS = 10000     # 800 knots resolve the dynamics-limited payload to 0.01%


def check_knots(knots, where: str) -> None:
    """A knot count m: a whole number from 2 to MAX_KNOTS."""
    if isinstance(knots, bool) or not isinstance(knots, int) or knots < 2:
        raise InputError(f"{where}: expected a whole number of at least 2, found {knots!r}.")
    if knots > MAX_KNOTS:
        raise InputError(f"{where}: {knots} knots is more than {MAX_KNOTS}; the LP and its linearization grow "
                         f"with the knots, and 800 already resolve the payload to 0.01%. Use fewer knots.")


def check_method(method: str = "qp", formulation: str = "sparse", lp_solver: str = "clarabel") -> None:
    """Refuse a method, formulation and subproblem solver that do not go together, before any work."""
    if method not in METHODS:
        raise InputError(f'method "{method}" is not known; use one of {", ".join(METHODS)}.')
    if method == "qp" and lp_solver == "highs":
        raise InputError("the qp method's subproblems are QPs, which Clarabel or PIQP solve; --lp-solver "
                         "highs serves the LP method: use --method ilp with it.")
    if method == "qp" and formulation != "sparse":
        raise InputError(f'formulation "{formulation}" is the paper\'s condensed LP; it goes with '
                         "--method ilp (the qp method keeps the states as variables).")


def make_method(problem, method: str = "qp", formulation: str = "sparse", lp_solver: str = "clarabel"):
    """The method a solve asks for: "qp" (the default) or the paper's "ilp", its subproblems solved by
    "clarabel" (the default), "piqp", or "highs" (the LP methods only)."""
    check_method(method, formulation, lp_solver)
    if method == "ilp":
        from .ilp import ILP

        return ILP(problem, formulation, lp_solver=lp_solver)
    from .qp import RegularizedQP

    return RegularizedQP(problem, lp_solver=lp_solver)
