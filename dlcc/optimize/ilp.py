"""Iterative Linear Programming (section 5-6) with a trust region and accept/reject.

Each iteration linearizes the discretized dynamics about the current trajectory (eq 14-19),
solves one sparse LP for a step, and judges the step on the true nonlinear merit

    phi = -m_L + W * |X(m) - X_f|_1 + w_d * sum |defects|

(eq 46 plus an exact penalty on the dynamics defects). The ratio of actual to predicted
decrease accepts or rejects the step and grows or shrinks the trust region; the paper takes
every LP step in full, which diverges on the PUMA (DESIGN.md). Termination is eq 47-49 on a
trajectory whose defects vanish.
"""

from __future__ import annotations

import sys
import time
from dataclasses import asdict, dataclass, field

import numpy as np
import pinocchio as pin

from ..kinematics import joint_values
from .lp import solve_lp
from ..problem import Problem
from ..trajectory import Trajectory
from dataclasses import replace

from .transcription import Layout, StepBounds, build_lp, linear_defects, make_transcription

RADIUS_MAX, RADIUS_MIN = 1.0, 1e-6
ACCEPT, POOR, GOOD = 1e-4, 0.1, 0.5      # ratio thresholds: accept a step, shrink, grow
REJECT_FACTOR, POOR_FACTOR, GROW_FACTOR = 0.5, 0.7, 1.5
STALL_WINDOW = 10  # iterations over which the merit must improve by eps3 (eq 49)
DEFECT_WEIGHT_MAX = 1e5
RELAX_WEIGHT = 1.0  # merit per K1 of torque-bound widening when diagnosing: cheap beside defects


@dataclass
class IterationRecord:
    """The figures of one ILP iteration (one line of progress, one row of ``iterations``)."""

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
class ILPOutcome:
    """What the iteration ends with."""

    trajectory: Trajectory
    converged: bool
    reason: str
    iterations: list[IterationRecord] = field(default_factory=list)
    lp_size: tuple = (0, 0)
    lp_nnz: int = 0


HEADER = (" iter  payload[kg]   end err    defect     change   radius    ratio  step     LP status   LP[s]")


def _line(r: IterationRecord) -> str:
    return (f"{r.iteration:5d}  {r.payload_kg:11.5f}  {r.end_error:8.2e}  {r.max_defect:8.2e}  "
            f"{r.trajectory_change:8.2e}  {r.radius:7.1e}  {r.ratio:7.3f}  "
            f"{'accept' if r.accepted else 'reject'}  {r.lp_status:>12s}  {r.lp_time_s:6.3f}")


class ILP:
    """The iteration on one :class:`Problem`; :meth:`run` from an initial trajectory.

    Args:
        formulation: "sparse" (states as LP variables) or "condensed" (the paper's eq 20-45).
        relax: Diagnose instead of maximize: no payload, and each planned joint's torque bound
            widened by the least ``sigma`` that lets the motion be met (:meth:`torque_excess`).
    """

    def __init__(self, problem: Problem, formulation: str = "sparse", relax: bool = False):
        self.problem = problem
        self.formulation = formulation
        self.relax = relax
        robot, task = problem.robot, problem.task
        self.robot, self.task = robot, task
        self.model = robot.model
        self.n, self.m = robot.n, problem.m
        self.transcription = make_transcription(problem)
        self.layout = Layout(self.n, self.m, self.transcription.tau_knots, self.n if relax else 0)
        self.K1, self.K2 = robot.K1(robot.planned), robot.K2(robot.planned)
        limited = [i for i, n in enumerate(robot.planned) if n in robot.limits]
        self.limited = np.array(limited, dtype=int)
        self.lower = np.array([robot.limits[robot.planned[i]][0] for i in limited])
        self.upper = np.array([robot.limits[robot.planned[i]][1] for i in limited])
        self.scale = self._scales()
        self.defect_weight = task.defect_weight  # raised when the iteration stalls on broken dynamics
        self.end_weight = np.broadcast_to(np.asarray(task.end_weight, float), (2 * self.n,))

    def _scales(self) -> np.ndarray:
        """Trust-region scale of every step variable: joint travel, its rate, K1, the capacity."""
        p = self.problem
        travel = np.abs(pin.difference(self.model, p.q_start, p.q_goal)[self.robot.vp])
        sq = np.maximum(travel, 0.1)
        sv = 2.0 * sq / self.task.time
        sX = np.tile(np.r_[sq, sv], self.m + 1)
        stau = np.tile(self.K1, self.layout.tau_knots)
        bound = p.payload_bound
        sm = max(bound if np.isfinite(bound) else 0.0, 1.0)
        return np.r_[sX, stau, sm]

    def end_error(self, traj: Trajectory) -> np.ndarray:
        """``X(m) - X_f`` of the planned joints (positions in the tangent space, then velocities)."""
        dq = pin.difference(self.model, self.problem.q_goal, traj.Q[-1])[self.robot.vp]
        return np.r_[dq, traj.V[-1, self.robot.vp]]

    def torque_excess(self, traj: Trajectory) -> np.ndarray:
        """How far each planned joint's torque leaves its torque-speed line, at worst [N*m or N]."""
        line = np.abs(traj.tau + self.K2 * traj.V[: len(traj.tau), self.robot.vp]) - self.K1
        return np.maximum(line.max(axis=0), 0.0)

    def merit(self, traj: Trajectory, defects: np.ndarray) -> float:
        phi = (-traj.mass + np.sum(self.end_weight * np.abs(self.end_error(traj)))
               + self.defect_weight * np.abs(defects).sum())
        if self.relax:
            phi += np.sum(RELAX_WEIGHT / self.K1 * self.torque_excess(traj))
        return phi

    def _build(self, traj: Trajectory, lin, bounds: StepBounds, radius: float):
        """The LP of one step and the map of its solution to the sparse layout's variables."""
        if self.formulation == "condensed":
            from .condensed import build_condensed_lp

            clp = build_condensed_lp(self.layout, traj, lin, bounds, radius)
            return clp.lp, clp.expand
        return build_lp(self.layout, traj, lin, bounds, radius), lambda sol: sol

    def _try(self, traj: Trajectory, x: np.ndarray):
        """The trajectory an LP solution leads to, its defects and merit."""
        dq, dv, dtau, dm, _, _ = self.layout.unpack(x)
        candidate = traj.retract(self.model, self.robot.vp, dq, dv, dtau, dm)
        defects = self.transcription.defects(candidate)
        return x, candidate, defects, self.merit(candidate, defects)

    def _feasible(self, traj: Trajectory, defects: np.ndarray) -> bool:
        tol = self.task.tolerances
        return bool(np.abs(defects).max() <= tol.defect and np.abs(self.end_error(traj)).max() <= tol.eps1)

    def bounds(self, traj: Trajectory) -> StepBounds:
        q = np.stack([joint_values(self.robot, traj.Q, self.robot.planned[i]) for i in self.limited], 1) \
            if len(self.limited) else np.zeros((self.m + 1, 0))
        return StepBounds(K1=self.K1, K2=self.K2, limited=self.limited, lower=self.lower,
                          upper=self.upper, position=q, velocity=traj.V[:, self.robot.vp],
                          end_error=self.end_error(traj),
                          capacity=0.0 if self.relax else self.problem.payload_bound,
                          scale=self.scale, end_weight=self.end_weight,
                          defect_weight=self.defect_weight,
                          relax_weight=RELAX_WEIGHT / self.K1 if self.relax else None)

    def run(self, initial: Trajectory, log=sys.stdout) -> ILPOutcome:
        """Iterate from ``initial`` until eq 47-49 hold, the trust region collapses, or the cap."""
        tol, task = self.task.tolerances, self.task
        self.defect_weight = task.defect_weight
        traj = replace(initial, tau=initial.tau[: self.layout.tau_knots])
        t0 = time.perf_counter()
        lin = self.transcription.linearize(traj)
        t_lin = time.perf_counter() - t0
        phi = self.merit(traj, lin[0])
        radius = task.initial_radius
        history = []  # merit after each iteration
        out = ILPOutcome(traj, False, "iteration cap reached")
        if log:
            print(HEADER, file=log, flush=True)
        for it in range(1, task.max_iterations + 1):
            t1 = time.perf_counter()
            bounds = self.bounds(traj)
            lp, expand = self._build(traj, lin, bounds, radius)
            t_build = time.perf_counter() - t1
            out.lp_size, out.lp_nnz = lp.shape, lp.nnz
            sol = expand(solve_lp(lp))
            if not sol.ok:
                rec = IterationRecord(it, traj.mass, np.abs(bounds.end_error).max(), np.abs(lin[0]).max(),
                                      0.0, 0.0, radius, float("nan"), False, sol.status, sol.solve_time,
                                      t_lin, t_build)
                out.iterations.append(rec)
                if log:
                    print(_line(rec), file=log, flush=True)
                radius *= REJECT_FACTOR
                t_lin = 0.0
                if radius < RADIUS_MIN:
                    out.reason = f"the LP solver reported {sol.status} even for tiny steps"
                    break
                continue
            predicted = phi - (sol.objective - traj.mass)
            x, candidate, defects, phi_new = self._try(traj, sol.x)
            if phi - phi_new < GOOD * predicted:
                # Second-order correction: the same LP with the defects the step really leaves
                # (minus their linear part) pulls the step back onto the dynamics.
                soc_lin = (defects - linear_defects(self.layout, lin, sol.x),) + tuple(lin[1:])
                soc_lp, soc_expand = self._build(traj, soc_lin, bounds, radius)
                soc = soc_expand(solve_lp(soc_lp))
                sol.solve_time += soc.solve_time  # the iteration's LP time covers both solves
                if soc.ok:
                    trial = self._try(traj, soc.x)
                    if trial[3] < phi_new:
                        x, candidate, defects, phi_new = trial
            dq, dv, dtau, dm, e, nu = self.layout.unpack(x)
            actual = phi - phi_new
            scale = 1e-12 * max(1.0, abs(phi))
            ratio = actual / predicted if predicted > scale else (1.0 if actual >= -scale else 0.0)
            accepted = ratio > ACCEPT
            change = float(max(np.abs(dq).max(initial=0), np.abs(dv).max(initial=0)))
            step_ratio = np.abs(np.r_[np.c_[dq, dv][1:].ravel(), dtau.ravel(), dm]) / (self.scale[self.layout.nx:] * radius)
            at_boundary = step_ratio.max(initial=0) > 0.99
            end_err = float(np.abs(self.end_error(candidate if accepted else traj)).max())
            max_def = float(np.abs(defects if accepted else lin[0]).max())
            rec = IterationRecord(it, candidate.mass if accepted else traj.mass, end_err, max_def, change,
                                  abs(dm), radius, float(ratio), bool(accepted), sol.status, sol.solve_time,
                                  t_lin, t_build)
            out.iterations.append(rec)
            if log:
                print(_line(rec), file=log, flush=True)
            if not accepted:
                radius *= REJECT_FACTOR
            elif ratio < POOR:
                radius *= POOR_FACTOR
            elif ratio > GOOD and at_boundary:
                radius = min(GROW_FACTOR * radius, RADIUS_MAX)
            t_lin = 0.0
            if accepted:
                traj, phi = candidate, phi_new
                feasible = max_def <= tol.defect and end_err <= tol.eps1
                small = change <= tol.eps2 and abs(dm) <= tol.eps3          # eq 48-49
                if feasible and small and not at_boundary:
                    out.converged, out.reason = True, "eq 47-49 hold and the dynamics are met"
                    break
                if feasible and not self.relax and traj.mass >= self.problem.payload_bound - 1e-9:
                    out.converged = True
                    out.reason = ("the payload reached the static capacity of the end points (the final "
                                  "constraint of section 4) and the dynamics are met")
                    break
                t2 = time.perf_counter()
                lin = self.transcription.linearize(traj)
                t_lin = time.perf_counter() - t2
            elif predicted <= 1e-3 * tol.eps3 and self._feasible(traj, lin[0]):
                out.converged = True
                out.reason = (f"stationary: no step within the trust region improves the payload by more "
                              f"than {1e-3 * tol.eps3:g} kg, and the dynamics are met")
                break
            history.append(phi)
            penalty = phi + traj.mass  # what the end error and the defects cost
            stalled = len(history) > STALL_WINDOW and history[-STALL_WINDOW - 1] - phi < tol.eps3 + 1e-3 * penalty
            if stalled and not self._feasible(traj, lin[0]) and self.defect_weight < DEFECT_WEIGHT_MAX:
                # An exact penalty needs a weight above the defects' multipliers: raise it and go on.
                self.defect_weight *= 10.0
                phi = self.merit(traj, lin[0])
                history = [phi]
                if log:
                    print(f"      defect weight raised to {self.defect_weight:g}", file=log, flush=True)
                continue
            if stalled:
                out.converged = self._feasible(traj, lin[0])
                out.reason = (f"eq 49: the payload improved by less than {tol.eps3:g} kg over the last "
                              f"{STALL_WINDOW} iterations, and the dynamics are met" if out.converged else
                              f"stalled: the merit improved by less than {tol.eps3:g} over the last "
                              f"{STALL_WINDOW} iterations while the goal or the dynamics are still missed")
                break
            if radius < RADIUS_MIN:
                out.converged = self._feasible(traj, lin[0])
                out.reason = ("the trust region shrank below 1e-6 of the variable scales: no step improves "
                              "the merit, so the trajectory is stationary"
                              if out.converged else
                              "the trust region collapsed before the dynamics could be met")
                break
        out.trajectory = traj
        return out


def record_dict(r: IterationRecord) -> dict:
    return asdict(r)
