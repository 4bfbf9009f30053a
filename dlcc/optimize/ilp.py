"""The paper's Iterative Linear Programming (section 5-6): one LP per iteration.

The step is the LP of eq 28-46 about the current trajectory (sparse, states kept as variables, or
the paper's condensed form of eq 20-45), judged by :class:`~dlcc.optimize.method.Method`'s trust
region. A first-order model: fast when the optimum sits at a vertex of the linearized
constraints, linear in its tail when it does not.
"""

from __future__ import annotations

from ..problem import Problem
from ..trajectory import Trajectory
from .method import Method
from .transcription import StepBounds, build_lp


class ILP(Method):
    """The paper's method on one :class:`Problem`.

    Args:
        formulation: "sparse" (states as LP variables) or "condensed" (the paper's eq 20-45).
        relax: Diagnose instead of maximize (see :class:`Method`).
        lp_solver: "clarabel" or "highs" (see :class:`Method`).
    """

    name = "ilp"

    def __init__(self, problem: Problem, formulation: str = "sparse", relax: bool = False,
                 lp_solver: str = "clarabel"):
        if formulation == "condensed" and problem.bounded_prescribed:
            from ..errors import InputError

            names = ", ".join(problem.bounded_prescribed)
            raise InputError(f"formulation condensed bounds only the planned joints, and the task bounds the "
                             f"prescribed joint(s) {names}; use the sparse formulation, or give them "
                             "'bounded: false' under actuators to leave their torque-speed lines unenforced.")
        if formulation == "condensed" and problem.task.velocity_limits:
            from ..errors import InputError

            raise InputError("formulation condensed has no rows for the velocity limits (velocity_limits: true); "
                             "use the sparse formulation (the default).")
        if formulation == "condensed" and problem.support is not None:
            from ..errors import InputError

            raise InputError("formulation condensed has no rows for tip-over (base.tipover); use the sparse "
                             "formulation.")
        super().__init__(problem, relax, lp_solver)
        self.formulation = formulation
        if formulation == "condensed" and self.ends.free:
            from ..errors import InputError

            raise InputError("the condensed formulation (eq 20-45) fixes both end states in joint space; this "
                             "task leaves an end configuration free (a Cartesian pose with redundant joints). "
                             "Use the sparse formulation.")

    def subproblem(self, traj: Trajectory, lin, bounds: StepBounds, radius: float):
        if self.formulation == "condensed":
            from .condensed import build_condensed_lp

            clp = build_condensed_lp(self.layout, traj, lin, bounds, radius)
            return clp.lp, clp.expand
        return build_lp(self.layout, traj, lin, bounds, radius), lambda sol: sol
