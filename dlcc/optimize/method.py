"""The iteration the methods share (section 5-6): model, subproblem, trial, acceptance, stopping.

Each iteration linearizes the discretized dynamics about the current trajectory (eq 14-19),
solves one convex subproblem for a step (a method's :meth:`Method.subproblem`: the paper's LP, or
a QP with a curvature model), and judges the step on the true nonlinear merit

    phi = -m_L + R(tau) + W * |X(m) - X_f|_1 + sum_i w_i |defect_i|

(eq 46, a method's own torque regularization ``R``, and an exact penalty on the dynamics
defects, each row priced by its multiplier once the dynamics are nearly met: :mod:`.prices`).
The ratio of actual to predicted decrease accepts or rejects the step and grows or shrinks a
trust region scaled per kind of variable; the paper takes every LP step in full, which
diverges on the PUMA (DESIGN.md). Termination is eq 47-49 on a trajectory whose defects vanish.
The best iterate that meets the dynamics is kept, so a run that stops early still reports it,
or its last iterate moved onto the dynamics (:meth:`Method.restored`) where that carries more.
"""

from __future__ import annotations

import sys
import time
from abc import ABC, abstractmethod
from dataclasses import asdict, dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
import scipy.sparse as sp

from .. import interrupt
from ..kinematics import joint_values
from ..problem import Problem
from ..trajectory import Trajectory
from .between import between_excess, speed_excess
from .lp import LAZY_ROUNDS, LPSolution, make_lp_solver
from .prices import DefectPrices
from .endpoints import EndConditions
from .prescribed import PrescribedTorques
from .tipover import TipOver
from .wheels import wheel_rows
from .transcription import Layout, StepBounds, flow_error, linear_defects, make_transcription, rk4_substeps

if TYPE_CHECKING:  # diagnosis imports the methods
    from .diagnosis import Widening

RADIUS_MAX, RADIUS_MIN = 10.0, 1e-6
ACCEPT, POOR, GOOD = 1e-4, 0.1, 0.5      # ratio thresholds: accept a step, shrink, grow
REJECT_FACTOR, POOR_FACTOR, GROW_FACTOR = 0.5, 0.7, 1.5
INFEASIBLE_GROWTH = 4.0   # the trust region's growth after an infeasible subproblem
STALL_WINDOW = 10  # iterations over which the merit must improve by eps3 (eq 49)
# ... or, once each of them meets the dynamics, the payload itself (eq 49 reads one iteration): on the 22
# study tasks at m = 50, 423 iterations in all against 450 over 10, every payload within 1e-4 of its tight
# reference; over 3, 398, two of them 5e-5 to 1e-4 below theirs.
PAYLOAD_WINDOW = 5
# An iterate is near the dynamics within this many defect tolerances: a payload settled there over the window
# is held while Newton steps meet them (a TIAGo Pro's free ends hovered at 3 tolerances for 20 iterations at
# the same payload). Within 100, on the study's puma_07 a dip and its recovery passed for settled, 1.5e-4 short.
NEAR_DEFECT = 10.0
# ... or within this many over STALL_WINDOW iterations: free ends that hold the payload at their static capacity
# trade the torques' smoothness for defects of 10 to 50 tolerances for dozens of iterations (a UR3 on a rail).
HOVER_DEFECT = 100.0
DEFECT_WEIGHT_MAX = 1e5
PRICING_DEFECT = 100.0  # the largest defect, in tolerances, from which the multipliers price the rows
# Second-order corrections of one step, each from the last: at most SOC_MAX, a further one while the
# step is still poor (ratio < POOR), the last at least halved the defects' cost (SOC_CONTRACTION), and
# a correction is one solve (only the defect rows' right-hand side changes, Method._rhs_only).
SOC_MAX = 3
SOC_CONTRACTION = 0.5
SETTLE_AGAIN = 0.1  # at the capacity, Newton steps again after a failure once the misses fall this far
RESTORATION_STEPS = 5      # Newton steps onto the dynamics for a last iterate that misses them
RESTORATION_RADIUS = 1e-2  # the largest trust radius of a restoration step
RELAX_WEIGHT = 1.0  # merit per K1 of torque-bound widening when diagnosing: cheap beside defects
# A diagnosis stops once its widening falls by less than this share of itself over STALL_WINDOW iterations, or
# when none of its iterates has met the dynamics and the goal in DIAGNOSIS_PATIENCE. TIAGo driving 3 m in 2 s:
# from its iterate the search took 176 iterations, falling 0.3% every 10 from the 41st on, and from its quintic
# guess the 300 of the cap, never within 1e3 of the dynamics' tolerance (the study's first come by the 40th);
# stopped at 0.1%, its right wheel's widening is the same 11.06 N*m, at 1% 11.34 (the whole solve 95 s and 54 s,
# against 151 s).
WIDENING_STALL, DIAGNOSIS_PATIENCE = 1e-3, 50
BETWEEN_PRICE = 10.0  # merit per K1 of torque-speed excess inside an interval, per kg of capacity
# Iterations without an iterate that meets the dynamics and the goal before the run asks whether a motion
# with no payload can (the lines relaxed, .diagnosis.least_widening): on the 22 study tasks and the shipped
# ones the first such iterate comes by iteration 40 at most.
FEASIBILITY_PATIENCE = 50
# The RK4 steps per interval are chosen along the initial guess; the flow's error along the iterate is estimated
# every FLOW_CHECK_EVERY iterations and before the run ends on it, and where it is FLOW_CHECK times the
# verification's tolerances (the answer could not verify) the run goes on with the steps chosen along that
# iterate, to 1/FLOW_MARGIN of them (a Z1 on a derated rail reached its static capacity at 2 steps per interval
# with a flow 44 times off).
FLOW_CHECK, FLOW_CHECK_EVERY, FLOW_MARGIN = 3.0, 5, 10.0
KEPT_DEFECT = 0.5    # steering: a step keeps the defects when its virtual controls hold this share of them
REACHABLE = 0.1      # ... while a step that minds only the dynamics would leave at most this share of that


CAP_REACHED = "iteration cap reached"
AT_CAPACITY = ("the payload reached the static capacity of the end points (the final constraint of "
               "section 4) and the dynamics are met")
SETTLED = (f"eq 49: the payload settled over {PAYLOAD_WINDOW} iterations near the dynamics, and Newton steps at "
           "that payload met them")


@dataclass
class IterationRecord:
    """The figures of one iteration (one line of progress, one row of ``iterations``)."""

    iteration: int
    payload_kg: float
    end_error: float
    max_defect: float
    trajectory_change: float
    payload_change: float
    radius: float
    ratio: float
    accepted: bool
    lp_status: str
    lp_time_s: float
    linearize_time_s: float
    build_time_s: float


@dataclass
class Outcome:
    """What the iteration ends with.

    Attributes:
        trajectory: The last accepted iterate (converged) or the best one that meets the dynamics.
        feasible: Whether ``trajectory`` meets the dynamics and the goal (the payload it carries is real).
        interrupted: A stop was requested (:mod:`dlcc.interrupt`) and the iteration ended early.
        widening: Set where the run ended on :meth:`Method.possible`'s answer that no motion with no
            payload meets the lines (:class:`.diagnosis.Widening`).
    """

    trajectory: Trajectory
    converged: bool
    reason: str
    iterations: list[IterationRecord] = field(default_factory=list)
    lp_size: tuple = (0, 0)
    lp_nnz: int = 0
    feasible: bool = False
    last: Trajectory | None = None
    interrupted: bool = False
    widening: Widening | None = None


HEADER = (" iter  payload[kg]   end err    defect     change   radius    ratio  step     LP status   LP[s]")
# a diagnosis carries no payload: its first column is how far the lines are widened, summed over the joints
RELAX_HEADER = HEADER.replace("payload[kg]", "widened[K1]")


def _line(r: IterationRecord, first: float | None = None) -> str:
    """One line of progress; ``first``: the first column in place of the payload."""
    first = r.payload_kg if first is None else first
    return (f"{r.iteration:5d}  {first:11.5f}  {r.end_error:8.2e}  {r.max_defect:8.2e}  "
            f"{r.trajectory_change:8.2e}  {r.radius:7.1e}  {r.ratio:7.3f}  "
            f"{_verdict(r)}  {r.lp_status:>12s}  {r.lp_time_s:6.3f}")


def _verdict(r: IterationRecord) -> str:
    """The step column: a judged step accepted or rejected, or a Newton step onto the dynamics."""
    return "newton" if r.accepted and np.isnan(r.ratio) else "accept" if r.accepted else "reject"


@dataclass
class Step:
    """A solved subproblem and where it leads: the step ``x``, the candidate and its merit."""

    solution: LPSolution
    candidate: Trajectory
    defects: np.ndarray
    merit: float

    @property
    def x(self):
        return self.solution.x


class Method(ABC):
    """The trust-region iteration on one :class:`Problem`; :meth:`run` from an initial trajectory.

    A method provides :meth:`subproblem`, the convex program of one step. ``torque_rate_weight`` prices
    ``sum ((tau_{j+1} - tau_j)/K1)^2`` in the merit and ``torque_variation_weight`` prices
    ``sum |tau_{j+1} - tau_j| / K1``: both zero for the paper's ILP.

    Args:
        relax: Diagnose instead of maximize: no payload, and each planned joint's torque bound
            widened by the least ``sigma`` that lets the motion be met (:meth:`torque_excess`).
        lp_solver: The subproblems' solver, "clarabel" or "highs" (:func:`.lp.make_lp_solver`).
    """

    name = "method"
    torque_rate_weight = 0.0
    torque_variation_weight = 0.0
    lines_between_knots = False  # the lines also at the RK4 substeps inside the intervals (.between)
    strict_near_dynamics = False  # near the dynamics, a subproblem without its virtual controls first
    # The least trust-region scale of a joint's position [rad or m], its travel's where that is more.
    # An LP's step goes to the region's edge along every direction that hardly matters to it, so a small
    # one (the regularized method, whose proximal term damps those directions, takes a larger one).
    least_travel_scale = 0.1

    def __init__(self, problem: Problem, relax: bool = False, lp_solver: str = "clarabel"):
        self.problem = problem
        self.relax = relax
        self.lp_solver = make_lp_solver(lp_solver)
        # the restoration's anchored steps are QPs: Clarabel solves them where the subproblems' solver cannot
        self.qp_solver = self.lp_solver if self.lp_solver.solves_qp else make_lp_solver("clarabel")
        self.strict = False  # this iteration's subproblems first without virtual controls (:meth:`solve`)
        robot, task = problem.robot, problem.task
        self.robot, self.task = robot, task
        self.model = robot.model
        self.n, self.m = robot.n, problem.m
        self.transcription = make_transcription(problem)
        self.ends = EndConditions(problem)
        K = self.transcription.tau_knots
        self.prescribed = PrescribedTorques(problem, K) if problem.bounded_prescribed or problem.dynamics.held \
            else None
        self.tipover = TipOver(problem, K) if problem.support is not None else None
        self.layout = Layout(self.n, self.m, K, self.n if relax else 0,
                             self.prescribed.size if self.prescribed else 0, self.ends.size,
                             self.tipover.size if self.tipover else 0)
        self.K1, self.K2 = robot.K1(robot.planned), robot.K2(robot.planned)
        limited = [i for i, n in enumerate(robot.planned) if n in robot.limits]
        self.limited = np.array(limited, dtype=int)
        self.lower = np.array([robot.limits[robot.planned[i]][0] for i in limited])
        self.upper = np.array([robot.limits[robot.planned[i]][1] for i in limited])
        top = problem.top_speeds
        self.speed_limited = np.array([robot.planned.index(n) for n in top], dtype=int)
        self.top_speed = np.array(list(top.values()))
        self.scale = self._scales()
        # The merit's price of a defect, raised when the iteration stalls on broken dynamics, and
        # each defect row's share of it (self.row_weight).
        self.initial_defect_weight = task.defect_weight
        self.defect_weight = self.initial_defect_weight
        self.row_weight = self._row_weights()
        self.prices = DefectPrices(self._full_prices(), self.m)
        self.end_weight = self.ends.weights(task.end_weight)
        # The final constraint of section 4 bounds m_L by the static capacity at fixed ends; at free
        # ends the holding-torque rows (endpoints.EndConditions.holding_rows) take its place.
        self.capacity = min((problem.capacity[w].kg for w in ("start", "goal") if problem.targets.get(w) is None),
                            default=np.inf)

    # -- the problem's figures -------------------------------------------------------------

    def _scales(self) -> np.ndarray:
        """Trust-region scale of every step variable: joint travel, its rate, K1, the capacity."""
        p = self.problem
        travel = np.abs(pin.difference(self.model, p.q_start, p.q_goal)[self.robot.vp])
        sq = np.maximum(travel, self.least_travel_scale)
        sv = 2.0 * sq / self.task.time
        sX = np.tile(np.r_[sq, sv], self.m + 1)
        stau = np.tile(self.K1, self.layout.tau_knots)
        bound = p.payload_bound
        if not np.isfinite(bound):  # no joint holds the payload against gravity (a bare base): its own mass
            bound = float(pin.computeTotalMass(self.model))
        sm = max(bound, 1.0)
        return np.r_[sX, stau, sm]

    def _row_weights(self) -> np.ndarray | None:
        """Each defect row's factor on the defect price, shape (2n,) (positions, velocities); None: 1.

        A defect frees the motion by an impulse, the joint's inertia times the rate it misses, and
        that impulse is what it is worth to the payload. On a fixed arm the joints' inertias are of
        one order and a single price per m/s or rad/s serves. A moving base spans the whole robot's
        mass on base_x and base_y (a velocity defect there trades for payload at about the robot's
        mass per m/s) down to a wrist's inertia (TIAGo's arm_7: 4e-6 kg*m^2, its acceleration 2.5e5
        rad/s^2 per N*m), so a price per rad/s either undercharges the base or charges the wrist's
        second-order defects, large because its flow is so sensitive, at the robot's mass: every
        payload step then looks bad, and the trust region shrinks until the payload creeps. Its
        rows are priced by impulse: the mass matrix's diagonal at the start, bare, per joint.
        """
        if self.robot.base_kind == "fixed":
            return None
        self.problem.dynamics.set_payload(0.0)
        M = pin.crba(self.model, self.model.createData(), self.problem.q_start)
        inertia = np.diag(M)[self.robot.vp]
        inertia = np.maximum(inertia, 1e-6 * inertia.max())  # a massless joint's rows stay priced
        return np.r_[inertia, inertia]

    def _full_prices(self):
        """The full price of each kind of defect row: ``w_d`` times its impulse weight (2n,), or ``w_d``."""
        return self.defect_weight if self.row_weight is None else self.defect_weight * self.row_weight

    def defect_cost(self, defects: np.ndarray) -> float:
        """``sum_i w_i |defect_i|``, the merit's price of the defects (m, 2n) (:mod:`.prices`)."""
        return self.prices.cost(defects)

    def price_by_multipliers(self, program, solution: LPSolution, traj: Trajectory, defects) -> bool:
        """Price the defect rows by the subproblem's multipliers, once an iterate nearly meets the
        dynamics (:mod:`.prices`); True if the prices changed."""
        rows = program.defect_rows
        if rows is None or solution.duals is None or self.relax:
            return False
        near = PRICING_DEFECT * self.task.tolerances.defect
        if self.prices.by_multiplier is None and not np.abs(defects).max() <= near:
            return False
        self.prices.update(solution.duals[rows].reshape(self.m, self.layout.nx))
        return True

    def steered(self, program, solution: LPSolution, defects: np.ndarray) -> bool:
        """Raise the defect weight when the step buys payload by keeping the defects that a step
        within the same trust region could remove (the steering rule of Byrd, Nocedal and Waltz,
        "Steering exact penalty methods", 2008): the weight is then below the multipliers and the
        penalty is not exact. True if it was raised; the step must then be solved again."""
        tol = self.task.tolerances
        if (self.relax or program.defect_rows is None or self.prices.by_multiplier is not None
                or self.defect_weight >= DEFECT_WEIGHT_MAX or np.abs(defects).max() <= tol.defect):
            return False
        L = self.layout
        virtual = slice(L.nu_pos, L.sigma)
        kept = float(solution.x[virtual].sum())
        if kept <= KEPT_DEFECT * float(np.abs(defects).sum()):
            return False
        c = np.zeros(len(program.c))  # the same rows, minding only the virtual controls
        c[virtual] = 1.0
        least = self.solve(replace(program, c=c, P=None), strict=False)
        solution.solve_time += least.solve_time
        if not least.ok or float(least.x[virtual].sum()) > REACHABLE * kept:
            return False
        self.defect_weight *= 10.0
        self.prices.reset(self._full_prices())
        return True

    def solve(self, program, solver=None, strict: bool | None = None) -> LPSolution:
        """The subproblem's solution (:meth:`_solve_taken`), its lazy rows taken where a solution
        breaks them (:class:`~.lp.LazyRows`); the multipliers of its own rows."""
        lazy = program.lazy
        if lazy is None:
            return self._solve_taken(program, solver, strict)
        take, spent = lazy.first.copy(), 0.0
        for round_ in range(LAZY_ROUNDS + 1):
            sol = self._solve_taken(program.taking(take), solver, strict)
            spent += sol.solve_time
            if not sol.ok or take.all():
                break
            broken = lazy.broken(sol.x) & ~take
            if not broken.any():
                break
            take = take | broken if round_ < LAZY_ROUNDS - 1 else np.ones_like(take)
        sol.solve_time = spent
        if sol.duals is not None:
            sol.duals = sol.duals[: program.A.shape[0]]
        return sol

    def _solve_taken(self, program, solver=None, strict: bool | None = None) -> LPSolution:
        """The subproblem's solution. Once an iterate nearly meets the dynamics (``self.strict``, set
        each iteration) and the method asks for it, first without the virtual controls: the
        linearized dynamics met exactly, as the elastic program meets them wherever its penalty is
        exact, in a KKT system about a third smaller. Elastic again only if that one is infeasible.
        ``solver``: in place of the method's own (:attr:`lp_solver`); ``strict``: in place of
        ``self.strict``."""
        solver = solver or self.lp_solver
        strict = self.strict if strict is None else strict
        if not (strict and program.defect_rows is not None):
            return solver.solve(program)
        reduced, expand = program.without(slice(self.layout.nu_pos, self.layout.sigma))
        sol = solver.solve(reduced)
        if sol.ok:
            return expand(sol)
        elastic = solver.solve(program)
        elastic.solve_time += sol.solve_time
        return elastic

    def end_error(self, traj: Trajectory) -> np.ndarray:
        """Residual of the end conditions: ``X(m) - X_f`` of the planned joints at a fixed goal
        (positions in the tangent space, then velocities), the pose and rest errors at free ends."""
        return self.ends.residual(traj)

    def line_excess(self, traj: Trajectory) -> np.ndarray:
        """``|tau + K2 qd| - K1`` of each torque slot at the torque knots, (K, n) [N*m or N]; on a
        differential drive the wheels' own lines in the slots of base_x and base_y (:mod:`.wheels`)."""
        K = len(traj.tau)
        speed = traj.V[:K, self.robot.vp].copy()
        if self.robot.drive is not None:
            speed[:, :2] = self.robot.drive.wheel_speeds(traj.Q[:K], traj.V[:K])
            speed[:, 2] = 0.0
        return np.abs(traj.tau + self.K2 * speed) - self.K1

    def torque_excess(self, traj: Trajectory) -> np.ndarray:
        """How far each planned joint's torque leaves its torque-speed line, at worst [N*m or N]."""
        return np.maximum(self.line_excess(traj).max(axis=0), 0.0)

    def widened(self, traj: Trajectory) -> float:
        """How far ``traj`` widens the planned joints' lines, summed over them in K1 (a diagnosis's aim)."""
        return float(np.sum(self.torque_excess(traj) / self.K1))

    def torque_rate_cost(self, tau: np.ndarray) -> float:
        """``R(tau) = w/2 * sum ((tau_{j+1} - tau_j) / K1)^2``, the price of a torque's changes."""
        if not self.torque_rate_weight:
            return 0.0
        return 0.5 * self.torque_rate_weight * float(np.sum((np.diff(tau, axis=0) / self.K1) ** 2))

    def torque_variation_cost(self, tau: np.ndarray) -> float:
        """``V(tau) = w_v * sum |tau_{j+1} - tau_j| / K1``, the price of a torque's total variation."""
        if not self.torque_variation_weight:
            return 0.0
        return self.torque_variation_weight * float(np.sum(np.abs(np.diff(tau, axis=0)) / self.K1))

    def regularization(self, tau: np.ndarray) -> float:
        """``R(tau) + V(tau)``, what the merit charges the torques' changes."""
        return self.torque_rate_cost(tau) + self.torque_variation_cost(tau)

    def merit(self, traj: Trajectory, defects: np.ndarray) -> float:
        phi = (-traj.mass + self.regularization(traj.tau)
               + np.sum(self.end_weight * np.abs(self.end_error(traj)))
               + self.defect_cost(defects))
        if self.prescribed:
            phi += self.prescribed.penalty(traj, self.defect_weight)
        if self.tipover:
            phi += self.tipover.penalty(traj, self.defect_weight)
        if self.relax:
            phi += RELAX_WEIGHT * self.widened(traj)
        if self.lines_between_knots:
            phi += BETWEEN_PRICE * self.scale[-1] * self.between_excess(traj)
        return phi

    def between_excess(self, traj: Trajectory) -> float:
        """How far ``traj`` leaves the planned joints' lines inside the intervals, summed in K1, and the
        speed-limited joints' velocity limits there, summed in those limits (:mod:`.between`)."""
        inside = self.transcription.inside_velocities(traj, sensitivities=False)
        return (between_excess(traj.tau, inside, self.K1, self.K2, self.robot.lined)
                + speed_excess(inside, self.speed_limited, self.top_speed))

    def feasible(self, traj: Trajectory, defects: np.ndarray) -> bool:
        """The trajectory meets the dynamics, the goal, the prescribed joints' lines and the ZMP's
        polygon (its payload is real)."""
        tol = self.task.tolerances
        return bool(np.abs(defects).max() <= tol.defect and np.abs(self.end_error(traj)).max() <= tol.eps1
                    and (self.prescribed is None or self.prescribed.met(traj))
                    and (self.tipover is None or self.tipover.met(traj)))

    def bounds(self, traj: Trajectory) -> StepBounds:
        q = np.stack([joint_values(self.robot, traj.Q, self.robot.planned[i]) for i in self.limited], 1) \
            if len(self.limited) else np.zeros((self.m + 1, 0))
        end_error, G0, Gm = self.ends.linearize(traj)
        free = self.ends.free
        # the wheels' lines replace the base slots' own
        rows = wheel_rows(self.layout, traj, self.robot) if self.robot.drive is not None else ((), ())
        inside = self.transcription.inside_velocities(traj) if self.lines_between_knots and not self.relax \
            else None
        drive, scale = self.robot.drive, self.trust_scale()
        spin = None
        if inside is not None and drive is not None:  # |d spin| <= (|dxd| + |dyd| + |y_w| |dyawd|) / r
            sv = scale[self.n: 2 * self.n]
            spin = (sv[0] + sv[1] + np.abs(drive.lateral) * sv[2]) / drive.radius
        return StepBounds(lined=self.robot.lined, rows=rows, inside=inside, spin_scale=spin,
                          K1=self.K1, K2=self.K2,
                          speed_limited=self.speed_limited, top_speed=self.top_speed,
                          limited=self.limited, lower=self.lower, upper=self.upper, position=q,
                          velocity=traj.V[:, self.robot.vp],
                          end_error=end_error, end_jacobian=(G0, Gm) if free else None,
                          start_fixed=self.ends.fixed_start() if free else None,
                          holding=self.ends.holding_rows(traj) if free and not self.relax else (),
                          capacity=0.0 if self.relax else self.capacity,
                          scale=scale, end_weight=self.end_weight,
                          defect_weight=self.defect_weight if self.row_weight is None else
                          self.defect_weight * np.tile(self.row_weight, self.m),
                          relax_weight=RELAX_WEIGHT / self.K1 if self.relax else None,
                          prescribed=self.prescribed.linearize(traj, self.defect_weight)
                          if self.prescribed else None,
                          tipover=self.tipover.linearize(traj, self.defect_weight) if self.tipover else None)

    # -- what a method provides ------------------------------------------------------------

    @abstractmethod
    def subproblem(self, traj: Trajectory, lin, bounds: StepBounds, radius: float):
        """The convex program of one step and the map of its solution to the layout's variables."""

    def judged(self, ratio: float, accepted: bool, at_boundary: bool, x: np.ndarray) -> None:
        """What a method learns from a judged step ``x`` and its ratio (a damping, scales to adapt); none
        by default."""

    def trust_scale(self) -> np.ndarray:
        """Each step variable's trust-region scale this iteration (its own, :attr:`scale`, by default);
        a step reaches the region's boundary, and the region grows, where it reaches its own scale's."""
        return self.scale

    def stationary(self, solution: LPSolution, predicted: float, at_boundary: bool) -> bool:
        """Whether a step shows the iterate first-order stationary: its model promises less than eps3
        anywhere. Never for the paper's LP, whose steps go to the trust region's edge."""
        return False


    # -- one iteration ---------------------------------------------------------------------

    def trial(self, traj: Trajectory, solution: LPSolution) -> Step:
        """The trajectory a subproblem's solution leads to, its defects and merit."""
        dq, dv, dtau, dm, _, _ = self.layout.unpack(solution.x)
        candidate = traj.retract(self.model, self.robot.vp, dq, dv, dtau, dm)
        defects = self.transcription.defects(candidate)
        return Step(solution, candidate, defects, self.merit(candidate, defects))

    def predicted(self, phi: float, traj: Trajectory, solution: LPSolution) -> float:
        """Decrease of the merit the subproblem promises (its objective is the step's model of it; the
        total variation's rows price the new torques' variation itself, not its change)."""
        return phi - (solution.objective - traj.mass + self.torque_rate_cost(traj.tau))

    def corrected(self, traj, lin, bounds, radius, step: Step, phi: float, predicted: float,
                  subproblem=None) -> Step:
        """Second-order correction: when a step disappoints, the same subproblem with the defects
        the step really leaves (minus their linear part) pulls it back onto the dynamics; repeated
        from each better correction while the step stays poor and the corrections converge, up to
        SOC_MAX times where a correction is one solve. ``subproblem``: the step's (program, expand),
        reused where only the defect rows change."""
        best, spent = step, step.solution.solve_time
        reused = subproblem if subproblem is not None and self._rhs_only(subproblem[0]) else None
        for k in range(SOC_MAX if reused else 1):
            if phi - best.merit >= (GOOD if k == 0 else POOR) * predicted:
                break
            better, time_s = self._correction(traj, lin, bounds, radius, best, phi, predicted, reused)
            spent += time_s
            if better is best:
                break
            converging = self.defect_cost(better.defects) <= SOC_CONTRACTION * self.defect_cost(best.defects)
            best = better
            if not converging:
                break
        best.solution.solve_time = spent  # the iteration's LP time covers every solve
        return best

    def _correction(self, traj, lin, bounds, radius, step: Step, phi: float, predicted: float,
                    reused=None):
        """One second-order correction of ``step`` (the step itself where none is better) and the time
        its solves took. ``reused``: the step's (program, expand) where only the defect rows change
        (:meth:`_rhs_only`); else the subproblem is built anew."""
        soc_defects = step.defects - linear_defects(self.layout, lin, step.x)
        if reused is not None:
            program, expand = reused
            b = program.b.copy()
            b[program.defect_rows] = -np.ravel(soc_defects)  # eq 14's right-hand side (build_lp)
            program = replace(program, b=b)
        else:
            program, expand = self._corrected_subproblem(traj, (soc_defects,) + tuple(lin[1:]), bounds,
                                                         radius, step)
        best, spent = step, 0.0
        for anchored in (False, True):
            if anchored:
                # The correction is a second-order step only if it stays within O(|x|^2) of x; where
                # the subproblem's optimal face is flat, its solution wanders along it and leaves new
                # second-order defects. Anchored, it moves from x only as far as the corrected rows
                # need: a price 1/2 |(z - x) / (s r)|^2, large beside the payload one step gains.
                if (self.row_weight is None or getattr(self, "formulation", "sparse") != "sparse"
                        or phi - best.merit >= GOOD * predicted):  # moving bases only
                    break
                program = self._anchored(program, step.x, radius)
            soc = expand(self.solve(program))
            spent += soc.solve_time
            if soc.ok:
                other = self.trial(traj, soc)
                if np.isfinite(other.merit) and other.merit < best.merit:
                    best = other
        return best, spent

    def _rhs_only(self, program) -> bool:
        """Whether a correction of ``program`` changes only its defect rows' right-hand side: no free
        end, row of a bounded prescribed or held joint's line, or ZMP, whose rows curve too."""
        return program.defect_rows is not None and not (self.ends.free or program.torque_rows or self.tipover)

    def _corrected_subproblem(self, traj, soc_lin, bounds, radius, step: Step):
        """A correction's subproblem built anew: the defects, and the rows that curve too (free ends'
        pose and holding rows, the prescribed joints' lines, the ZMP's), as ``step`` leaves them."""
        if self.ends.free:
            bounds = self.ends.corrected_bounds(bounds, step.candidate, step.x, self.layout)
        if self.prescribed:
            bounds = replace(bounds, prescribed=self.prescribed.corrected(bounds.prescribed, self.layout,
                                                                          step.x, step.candidate))
        if self.tipover:
            bounds = replace(bounds, tipover=self.tipover.corrected(bounds.tipover, self.layout, step.x,
                                                                    step.candidate))
        return self.subproblem(traj, soc_lin, bounds, radius)

    def _anchored(self, program, x: np.ndarray, radius: float):
        """``program`` with the price ``1/2 |(z - x)/(s r)|^2`` on the step variables (s the scales)."""
        e = self.layout.e
        w = np.zeros(len(program.c))
        w[:e] = 1.0 / (self.trust_scale() * radius) ** 2
        anchor = sp.diags(w, format="csc")
        P = anchor if program.P is None else sp.triu(program.P + anchor, format="csc")
        return replace(program, c=program.c - w * x, P=P)

    def run(self, initial: Trajectory, log=sys.stdout) -> Outcome:
        """Iterate from ``initial`` until eq 47-49 hold, the trust region collapses, the cap, or a
        stop request (:func:`dlcc.interrupt.requested`, read once per iteration)."""
        tol, task = self.task.tolerances, self.task
        self.defect_weight = self.initial_defect_weight
        self.prices.reset(self._full_prices())
        traj = replace(initial, tau=initial.tau[: self.layout.tau_knots])
        t0 = time.perf_counter()
        lin = self.transcription.linearize(traj)
        t_lin = time.perf_counter() - t0
        phi = self.merit(traj, lin[0])
        radius = task.initial_radius
        history = []  # merit after each iteration
        carried = []  # the payload after each iteration where it meets the dynamics, else nan
        nearly = []   # (payload, largest defect in tolerances) after each iteration (_settled_near)
        out = Outcome(traj, False, CAP_REACHED)
        best = traj if self.feasible(traj, lin[0]) else None
        unsettled = np.inf  # how far the last iterate that failed to settle at the capacity missed
        flow_checked = -FLOW_CHECK_EVERY  # the iteration of the last check of the flow's accuracy
        if log:
            print(RELAX_HEADER if self.relax else HEADER, file=log, flush=True)

        def coarse(at: Trajectory) -> bool:
            """Whether the RK4 flow is too coarse along ``at`` (:meth:`finer_flow`), the iterate or one the
            run would end on; if so the run goes on from it with finer steps, as from a start."""
            nonlocal traj, lin, phi, history, carried, nearly, best, unsettled, flow_checked
            flow_checked = it
            if not self.finer_flow(at, log):
                return False
            traj, lin = at, self.transcription.linearize(at)
            phi, history, carried, nearly, best, unsettled = self.merit(traj, lin[0]), [], [], [], None, np.inf
            return True

        def record(rec, at: Trajectory | None = None):
            """Keep ``rec`` and print it; ``at``: the iterate it ends on (a diagnosis shows its widening)."""
            rec.iteration = len(out.iterations) + 1  # in order, the Newton steps at the capacity included
            out.iterations.append(rec)
            if log:
                widened = self.widened(at) if self.relax and at is not None else None
                print(_line(rec, widened), file=log, flush=True)

        for it in range(1, task.max_iterations + 1):
            if interrupt.requested():
                out.reason, out.interrupted = "interrupted", True
                break
            if it == DIAGNOSIS_PATIENCE + 1 and best is None and self.relax:
                out.reason = (f"no iterate has met the dynamics and the goal in {DIAGNOSIS_PATIENCE} iterations of "
                              "the search for the least widening of the lines")
                break
            if it == FEASIBILITY_PATIENCE + 1 and best is None and not self.relax:
                # an iterate just off the dynamics answers it in a few Newton steps, a diagnosis in dozens
                best = self.restored(traj, lin, radius)
                if best is not None and log:
                    print(f"      no iterate has met the dynamics and the goal in {FEASIBILITY_PATIENCE} iterations; "
                          f"the last one, its defects removed at {best.mass:.5f} kg, does: going on", file=log,
                          flush=True)
                found = self.possible(traj, initial, log) if best is None else None
                if found is not None and found.needed:
                    out.reason, out.widening = ("no motion with no payload meets the torque-speed lines "
                                                f"(checked after {FEASIBILITY_PATIENCE} iterations without one "
                                                "that meets the dynamics and the goal)"), found
                    break
                if found is not None:  # a motion with no payload meets them: the answer so far
                    best = motion = found.motion
                    defects = self.transcription.defects(motion)
                    if self.merit(motion, defects) < phi:  # and the iterate, where the merit prefers it
                        traj, lin = motion, self.transcription.linearize(motion)
                        phi, history, carried, nearly = self.merit(traj, lin[0]), [], [], []
                    if log:
                        print("      going on from " + ("that motion" if traj is motion else
                                                         "the iterate, that motion kept as the answer so far"),
                              file=log, flush=True)
            t1 = time.perf_counter()
            bounds = self.bounds(traj)
            program, expand = self.subproblem(traj, lin, bounds, radius)
            t_build = time.perf_counter() - t1
            out.lp_size, out.lp_nnz = program.shape, program.nnz
            self.strict = (self.strict_near_dynamics and not self.relax
                           and np.abs(lin[0]).max() <= PRICING_DEFECT * tol.defect)
            sol = expand(self.solve(program))
            raised = False
            while sol.ok and self.steered(program, sol, lin[0]):
                raised, spent, bounds = True, sol.solve_time, self.bounds(traj)
                program, expand = self.subproblem(traj, lin, bounds, radius)
                sol = expand(self.solve(program))
                sol.solve_time += spent
            if raised:
                phi, history, carried, nearly = self.merit(traj, lin[0]), [], [], []
                if log:
                    print(f"      defect weight raised to {self.defect_weight:g}: the step kept defects "
                          "that a step minding only the dynamics removes", file=log, flush=True)
            if not sol.ok:
                record(IterationRecord(it, traj.mass, np.abs(bounds.end_error).max(), np.abs(lin[0]).max(),
                                       0.0, 0.0, radius, float("nan"), False, sol.status, sol.solve_time,
                                       t_lin, t_build), traj)
                t_lin = 0.0
                if sol.status == "PrimalInfeasible":
                    # A smaller trust region only shrinks the feasible set: the linear rows (a torque-speed
                    # line the iterate breaks by more than the region lets it move) need a larger one.
                    if radius >= RADIUS_MAX:
                        out.reason = ("the subproblem is infeasible even in the largest trust region: the "
                                      "linearized rows cannot be met from this iterate")
                        break
                    radius = min(INFEASIBLE_GROWTH * radius, RADIUS_MAX)
                    continue
                radius *= REJECT_FACTOR
                if radius < RADIUS_MIN:
                    out.reason = f"the LP solver reported {sol.status} even for tiny steps"
                    break
                continue
            if self.price_by_multipliers(program, sol, traj, lin[0]):
                phi = self.merit(traj, lin[0])
            predicted = self.predicted(phi, traj, sol)
            step = self.corrected(traj, lin, bounds, radius, self.trial(traj, sol), phi, predicted,
                                  (program, expand))
            dm = float(step.x[self.layout.mass])
            ratio = _ratio(phi - step.merit, predicted, phi)
            accepted = ratio > ACCEPT
            change = self.change(step.x)
            step_ratio = np.abs(step.x[: self.layout.e]) / (self.scale * radius)
            at_boundary = step_ratio.max(initial=0) > 0.99
            now = step.candidate if accepted else traj
            end_err = float(np.abs(self.end_error(now)).max())
            max_def = float(np.abs(step.defects if accepted else lin[0]).max())
            record(IterationRecord(it, now.mass, end_err, max_def, change, abs(dm), radius, float(ratio),
                                   bool(accepted), sol.status, step.solution.solve_time, t_lin, t_build), now)
            radius = _new_radius(radius, ratio, accepted, at_boundary)
            self.judged(ratio, accepted, at_boundary, step.x)
            t_lin = 0.0
            if accepted:
                traj, phi = step.candidate, step.merit
                feasible = self.feasible(traj, step.defects)
                if it - flow_checked >= FLOW_CHECK_EVERY and coarse(traj):
                    continue
                if feasible and (best is None or traj.mass >= best.mass):
                    best = traj
                reason = self.converged(traj, feasible, change, dm, at_boundary)
                if not reason and feasible and self.stationary(sol, predicted, at_boundary):
                    reason = (f"stationary: a step inside the trust region whose model promises less than "
                              f"{tol.eps3:g} kg, and the dynamics are met")
                if reason and coarse(traj):
                    continue
                if reason:
                    out.converged, out.reason = True, reason
                    break
                t2 = time.perf_counter()
                lin = self.transcription.linearize(traj)
                t_lin = time.perf_counter() - t2
                capacity = self.at_capacity(traj)
                if not feasible and not self.relax and (capacity or _settled_near(
                        nearly + [self._nearness(traj, lin[0])], tol.eps3)):
                    missed = max(np.abs(lin[0]).max(), float(np.abs(self.end_error(traj)).max()))
                    if missed <= SETTLE_AGAIN * unsettled:  # after a failure, only ten times nearer
                        restored, settled = self.settled(traj, lin, radius, record, at_capacity=capacity)
                        if restored is not None and (best is None or restored.mass >= best.mass):
                            best = restored  # on the dynamics, settled or not
                        if settled and coarse(restored):
                            continue
                        if settled:
                            traj = restored
                            out.converged, out.reason = True, AT_CAPACITY if capacity else SETTLED
                            break
                        unsettled = missed
            elif predicted <= 1e-3 * tol.eps3 and self.feasible(traj, lin[0]):
                if coarse(traj):
                    continue
                out.converged = True
                out.reason = (f"stationary: no step within the trust region improves the payload by more "
                              f"than {1e-3 * tol.eps3:g} kg, and the dynamics are met")
                break
            history.append(phi)
            carried.append(traj.mass if self.feasible(traj, lin[0]) else np.nan)
            nearly.append(self._nearness(traj, lin[0]))
            penalty = phi + traj.mass - self.regularization(traj.tau)  # what the end error and defects cost
            merit_stalled = (len(history) > STALL_WINDOW
                             and history[-STALL_WINDOW - 1] - phi < tol.eps3 + 1e-3 * penalty)
            # a diagnosis minds the lines, not the payload, and the widening to a share of itself
            stalled = merit_stalled or (_widening_stalled(history, carried, RELAX_WEIGHT * self.widened(traj))
                                        if self.relax else _payload_stalled(carried, tol.eps3))
            if stalled and not self.feasible(traj, lin[0]) and self.defect_weight < DEFECT_WEIGHT_MAX:
                # An exact penalty needs a weight above the defects' multipliers: raise it and go on.
                self.defect_weight *= 10.0
                self.prices.reset(self._full_prices())
                phi = self.merit(traj, lin[0])
                history = [phi]
                if log:
                    print(f"      defect weight raised to {self.defect_weight:g}", file=log, flush=True)
                continue
            if stalled and self.feasible(traj, lin[0]) and coarse(traj):
                continue
            if stalled:
                out.converged = self.feasible(traj, lin[0])
                window = STALL_WINDOW if merit_stalled else PAYLOAD_WINDOW
                out.reason = (f"eq 49: the payload improved by less than {tol.eps3:g} kg over the last "
                              f"{window} iterations, and the dynamics are met" if out.converged else
                              f"stalled: the merit improved by less than {tol.eps3:g} over the last "
                              f"{STALL_WINDOW} iterations while the goal or the dynamics are still missed")
                break
            if radius < RADIUS_MIN and self.feasible(traj, lin[0]) and coarse(traj):
                continue
            if radius < RADIUS_MIN:
                out.converged = self.feasible(traj, lin[0])
                out.reason = ("the trust region shrank below 1e-6 of the variable scales: no step improves "
                              "the merit, so the trajectory is stationary"
                              if out.converged else
                              "the trust region collapsed before the dynamics could be met")
                break
        out.last = traj
        if not (out.converged or out.interrupted) and (best is None or traj.mass > best.mass):
            # the last iterate may carry more once it meets the dynamics
            restored = self.restored(traj, lin, radius)
            if restored is not None and (best is None or restored.mass >= best.mass):
                best = restored
                if log:
                    print(f"      the last iterate, its defects removed at {restored.mass:.5f} kg, meets the "
                          "dynamics", file=log, flush=True)
        if (not (out.converged or out.interrupted) and best is not None and not self.relax
                and not self.lines_between_knots and self.at_capacity(best)):
            # the best motion on the dynamics carries the static capacity, which no motion exceeds: the answer
            out.converged, out.reason, traj = True, AT_CAPACITY, best
        # never less than found: the best iterate that meets the dynamics, also where the converged one
        # carries less (the regularization trades its last 1e-5 for smoothness); a diagnosis minds the lines
        if best is None or (out.converged and (self.relax or not self.carries_more(best, traj))):
            out.trajectory, out.feasible = traj, out.converged
        else:
            out.trajectory, out.feasible = best, True
        return out

    def finer_flow(self, traj: Trajectory, log=None) -> bool:
        """Whether the RK4 flow along ``traj`` misses the true one by FLOW_CHECK times the verification's
        tolerances; if so, the transcription takes the steps per interval that resolve it along ``traj``
        (:func:`.transcription.rk4_substeps`, to 1/FLOW_MARGIN of the tolerances)."""
        from ..verify import DRIFT_RATE_TOLERANCE, DRIFT_TOLERANCE

        problem = self.problem
        if problem.task.transcription != "rk4" or self.relax:
            return False
        position, velocity = flow_error(problem, traj, problem.substeps)
        excess = max(position / DRIFT_TOLERANCE, velocity / DRIFT_RATE_TOLERANCE)
        if not excess > FLOW_CHECK:
            return False
        steps, _ = rk4_substeps(problem, traj, margin=FLOW_MARGIN)
        if steps <= problem.substeps:
            return False
        if log:
            print(f"      the flow of {problem.substeps} RK4 steps per interval misses the true one along this iterate "
                  f"by {excess:.3g} times the verification's tolerances: going on with {steps}", file=log, flush=True)
        problem.substeps = steps
        self.transcription = make_transcription(problem)
        return True

    def carries_more(self, best: Trajectory, traj: Trajectory) -> bool:
        """Whether ``best`` carries more payload than ``traj`` and keeps the lines between the knots as
        well, where they are priced (an iterate that meets the dynamics may still break them)."""
        return best.mass > traj.mass and (not self.lines_between_knots
                                          or self.between_excess(best) <= self.between_excess(traj))

    def possible(self, traj: Trajectory, initial: Trajectory, log) -> Widening | None:
        """Whether any motion with no payload meets the dynamics, the goal and the lines, asked of a
        run that has met none in FEASIBILITY_PATIENCE iterations: the least widening of the lines
        found from ``traj`` and from ``initial`` (:func:`.diagnosis.least_widening_from`): its
        :class:`.diagnosis.Widening`, with nothing needed and a motion that meets them if none is
        needed; None if no search converges."""
        from .diagnosis import least_widening_from

        if log:
            print(f"      no iterate has met the dynamics and the goal in {FEASIBILITY_PATIENCE} iterations: "
                  "asking whether a motion with no payload can (the torque-speed lines widened as needed)",
                  file=log, flush=True)
        formulation = getattr(self, "formulation", "sparse")
        start = time.perf_counter()
        # a converged search's motion meets the dynamics and the goal
        starts = {"the iterate": traj, "the initial guess": initial}
        found = least_widening_from(self.problem, formulation, starts, log)
        if log:
            spent = f"({time.perf_counter() - start:.1f} s)"
            print("      " + (f"it cannot {spent}" if found is not None and found.needed else
                              f"it can {spent}" if found is not None else f"no answer {spent}: going on"),
                  file=log, flush=True)
        return found

    def change(self, x: np.ndarray) -> float:
        """The largest change of a position or velocity in the step ``x`` (eq 47's)."""
        dq, dv, *_ = self.layout.unpack(x)
        return float(max(np.abs(dq).max(initial=0), np.abs(dv).max(initial=0)))

    def _nearness(self, traj: Trajectory, defects: np.ndarray) -> tuple[float, float]:
        """An iterate's payload and its largest defect in defect tolerances (:func:`_settled_near`)."""
        return traj.mass, float(np.abs(defects).max()) / self.task.tolerances.defect

    def settled(self, traj: Trajectory, lin, radius: float, record,
                at_capacity: bool = True) -> tuple[Trajectory | None, bool]:
        """``traj`` at the static capacity (or, not ``at_capacity``, at a payload that has settled near the
        dynamics) moved onto the dynamics (None if the Newton steps do not get there), and whether that
        settles the payload (at the capacity, if they keep it). There only the dynamics are left to meet:
        Newton steps on the defects at that payload (:meth:`restored`) meet them in a step or two, where full
        steps would go on trading the torques' smoothness for new defects. Each step is recorded, as rejected
        if they do not settle it."""
        steps = []

        def on_step(step, r):
            steps.append((step, r))

        restored = self.restored(traj, lin, radius, on_step)
        if (at_capacity and restored is not None and not self.at_capacity(restored)
                and self.at_capacity(restored, self.task.tolerances.eps3)):
            # the least steps gave up a little payload; lifted back to the capacity, its defects are tiny
            lifted = replace(restored, mass=self.capacity)
            restored = self.restored(lifted, self.transcription.linearize(lifted), radius, on_step,
                                     pinned=True) or restored
        settled = restored is not None and (not at_capacity or self.at_capacity(restored))
        for step, r in steps:
            end = float(np.abs(self.end_error(step.candidate)).max())
            record(IterationRecord(0, step.candidate.mass, end, float(np.abs(step.defects).max()),
                                   self.change(step.x), 0.0, r, float("nan"), settled, step.solution.status,
                                   step.solution.solve_time, 0.0, 0.0))
        return restored, settled

    def restored(self, traj: Trajectory, lin, radius: float, on_step=None, pinned: bool = False) -> Trajectory | None:
        """``traj`` (linearized as ``lin``) moved onto the dynamics at no more payload, or None: Newton
        steps while the largest defect falls, each the least step (in the trust-region scales) that
        meets the linearized dynamics with the payload's step at or below zero (``pinned``: zero): the
        subproblem anchored at the iterate (:meth:`_anchored`), solved without its virtual controls first.
        ``on_step(step, radius)`` is called with each step taken."""
        radius = max(radius, RADIUS_MIN)
        for _ in range(RESTORATION_STEPS):
            if self.feasible(traj, lin[0]):
                return traj
            program, expand = self.subproblem(traj, lin, self.bounds(traj), radius)
            if program.defect_rows is None:  # a condensed program: its own repair
                return None
            program = self._anchored(_payload_held(program, self.layout.mass, pinned), np.zeros(len(program.c)),
                                     RESTORATION_RADIUS)
            # the linearized dynamics met exactly where they can be
            sol = expand(self.solve(program, self.qp_solver, strict=True))
            if not sol.ok:
                return None
            # held to the bit, not to the solver's tolerance
            sol.x[self.layout.mass] = 0.0 if pinned else min(sol.x[self.layout.mass], 0.0)
            step = self.trial(traj, sol)
            if not np.abs(step.defects).max() < np.abs(lin[0]).max():
                return None
            if on_step is not None:
                on_step(step, radius)
            if self.feasible(step.candidate, step.defects):
                return step.candidate
            traj, lin = step.candidate, self.transcription.linearize(step.candidate)
        return None

    def at_capacity(self, traj: Trajectory, within: float = 1e-9) -> bool:
        """Whether ``traj`` carries the static capacity (the final constraint of section 4), to ``within`` kg."""
        return traj.mass >= self.capacity - within

    def converged(self, traj: Trajectory, feasible: bool, change: float, dm: float, at_boundary: bool) -> str:
        """Why an accepted iterate ends the iteration, or '' to go on."""
        tol = self.task.tolerances
        if feasible and change <= tol.eps2 and abs(dm) <= tol.eps3 and not at_boundary:   # eq 47-49
            return "eq 47-49 hold and the dynamics are met"
        if feasible and not self.relax and self.at_capacity(traj):
            return AT_CAPACITY
        return ""


def _on_dynamics(carried: list[float], length: int) -> np.ndarray | None:
    """The last ``length`` + 1 entries of ``carried`` (the payload of each iterate on the dynamics, nan where
    one is off them) if there are as many and every one is on the dynamics, else None."""
    window = np.asarray(carried[-length - 1:])
    return window if len(window) > length and bool(np.all(np.isfinite(window))) else None


def _payload_stalled(carried: list[float], eps3: float, length: int = PAYLOAD_WINDOW) -> bool:
    """Eq 49 on the payload itself: every iterate of the last ``length`` met the dynamics, and none
    carries eps3 more than the one before them. The merit alone goes on falling while a step trades
    nothing but the torques' smoothness (free ends sliding along their redundancy)."""
    window = _on_dynamics(carried, length)
    return window is not None and window[1:].max() - window[0] < eps3


def _widening_stalled(history: list[float], carried: list[float], cost: float) -> bool:
    """A diagnosis's eq 49: over the last STALL_WINDOW iterations, every one on the dynamics, the merit fell by
    less than WIDENING_STALL of the widening's own ``cost`` in it. The diagnosis names the widening to a few
    digits; its search (local, like every one) would take a thousand iterations more for each percent."""
    return (_on_dynamics(carried, STALL_WINDOW) is not None
            and history[-STALL_WINDOW - 1] - history[-1] < WIDENING_STALL * cost)


def _settled_near(nearly: list[tuple[float, float]], eps3: float) -> bool:
    """Whether the payload has stalled (:func:`_payload_stalled`) near the dynamics: over PAYLOAD_WINDOW
    iterations within NEAR_DEFECT defect tolerances, or over STALL_WINDOW within HOVER_DEFECT."""
    return any(_payload_stalled([m if misses <= within else np.nan for m, misses in nearly[-length - 1:]],
                                eps3, length)
               for length, within in ((PAYLOAD_WINDOW, NEAR_DEFECT), (STALL_WINDOW, HOVER_DEFECT)))


def _payload_held(program, mass_column: int, pinned: bool = False):
    """``program`` with the row ``dm_L <= 0`` (``pinned``: and ``-dm_L <= 0``)."""
    signs = [1.0, -1.0] if pinned else [1.0]
    rows = sp.csc_matrix((signs, (range(len(signs)), [mass_column] * len(signs))),
                         shape=(len(signs), program.A.shape[1]))
    return replace(program, A=sp.vstack([program.A, rows], format="csc"), b=np.r_[program.b, np.zeros(len(signs))],
                   n_ineq=program.n_ineq + len(signs))


def _ratio(actual: float, predicted: float, phi: float) -> float:
    """Actual over predicted decrease of the merit, guarded where both vanish."""
    scale = 1e-12 * max(1.0, abs(phi))
    return actual / predicted if predicted > scale else (1.0 if actual >= -scale else 0.0)


def _new_radius(radius: float, ratio: float, accepted: bool, at_boundary: bool) -> float:
    """The trust region after a step: shrunk on a rejected or poor step, grown on a good one
    that reached its boundary."""
    if not accepted:
        return radius * REJECT_FACTOR
    if ratio < POOR:
        return radius * POOR_FACTOR
    if ratio > GOOD and at_boundary:
        return min(GROW_FACTOR * radius, RADIUS_MAX)
    return radius


def record_dict(r: IterationRecord) -> dict:
    return asdict(r)
