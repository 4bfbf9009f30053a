"""The optimizer: the transcription of the dynamics, the subproblem of one step, and the methods.

A method is one file beside its siblings: :mod:`.ilp` (the paper's LP per iteration) and
:mod:`.qp` (the same rows with a torque-rate price and a proximal term), both driven by the
trust-region iteration of :mod:`.method`.
"""

from __future__ import annotations

from ..errors import InputError

METHODS = ("qp", "ilp")


def make_method(problem, method: str = "qp", formulation: str = "sparse"):
    """The method a solve asks for: "qp" (the default) or the paper's "ilp"."""
    if method == "ilp":
        from .ilp import ILP

        return ILP(problem, formulation)
    if method == "qp":
        if formulation != "sparse":
            raise InputError(f'formulation "{formulation}" is the paper\'s condensed LP; it goes with '
                             "--method ilp (the qp method keeps the states as variables).")
        from .qp import RegularizedQP

        return RegularizedQP(problem)
    raise InputError(f'method "{method}" is not known; use one of {", ".join(METHODS)}.')
