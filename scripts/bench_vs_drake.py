"""dlcc against Drake: the same payload problem solved by dlcc and by a collocation NLP in Drake.

Per task, dlcc solves it in-process; then the resolved problem it returns (``result.problem``) is
rebuilt in Drake (pydrake) and solved as one nonlinear program by SNOPT (or IPOPT):

* transcription: Hermite-Simpson collocation in implicit (inverse-dynamics) form. Decision
  variables are the planned joints' positions, velocities and accelerations at the knots and the
  interval midpoints, their torques at the knots (linear between knots, as in dlcc; the midpoint
  torque is the mean of its knots') and the payload m_L;
* dynamics at every knot and midpoint: ``ID(q, qd, qdd; m_L) = tau`` on the planned rows, with
  Drake's inverse dynamics plus gravity (``CalcInverseDynamics - CalcGravityGeneralizedForces``)
  and the payload a massless body welded at the payload frame's origin whose mass is set to m_L
  in the context (the point mass dlcc adds, ``m_L J_L^T (a_L - g)``). Prescribed joints follow
  dlcc's own profile (their rows are left out: their torque is free), locked joints sit at their
  value. Gradients come from Drake's AutoDiffXd plant (a Python constraint per collocation point);
* bounds: ``-K1 <= tau + K2*qd <= K1`` at the knots, joint limits, rest at both ends,
  ``0 <= m_L <= min(static capacity)`` (dlcc's final constraint); objective: maximize m_L.

The initial guess is dlcc's (the quintic rest-to-rest motion of ``dlcc.problem.quintic_guess``),
or with ``--warm-start-from-dlcc`` the trajectory dlcc returned. Drake's answer is then checked
with dlcc's Pinocchio dynamics: torque-speed violation at its knots, and with ``--resimulate``
dlcc's full verification (re-simulation of its torques and the torque check between knots).

Prints one JSON line per task and a final summary line with medians. ``--selfcheck`` compares
the Drake dynamics with dlcc's at random states (to 1e-8) and exits.

Needs the ``bench`` extra (``pip install -e .[bench]``, i.e. drake).

With ``--process`` each side is timed as a whole process instead, as a user runs it: ``dlcc solve``
(verification included, no figures or page) and a fresh Python process that imports pydrake, builds
the plant and the collocation of the problem in dlcc's ``result.json`` and solves it. That process
uses dlcc to read the problem and make the guess; the time it spends so (numpy's import included)
is reported, and the ratio also without it.

Usage: python scripts/bench_vs_drake.py [--tasks MODEL:TASK ...] [--knots M] [--method qp|ilp] [--lp-solver S]
           [--solver snopt|ipopt] [--warm-start-from-dlcc] [--resimulate] [--selfcheck]
           [--study puma|ur5 --count N --seed S] [--process]
"""

import argparse
import importlib.util
import inspect
import json
import re
import statistics
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

_IMPORTS = time.perf_counter()
import numpy as np  # noqa: I001 (timed: the imports dlcc needs, up to DLCC_IMPORT_S)

import dlcc
from dlcc.kinematics import joint_values, set_joint
from dlcc.problem import quintic_guess, resolve, task_from_description
from dlcc.result import Result
from dlcc.robot import load_robot, render_urdf
from dlcc.task import load_task, parse_task
from dlcc.verify import verify
DLCC_IMPORT_S = time.perf_counter() - _IMPORTS  # numpy's import included, which Drake needs too

from pydrake.autodiffutils import AutoDiffXd
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import MultibodyForces, MultibodyForces_, SpatialInertia, UnitInertia
from pydrake.solvers import (CommonSolverOption, IpoptSolver, MathematicalProgram, SnoptSolver,
                             SolverOptions)

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_TASKS = [("models/puma_track.urdf.xacro", "tasks/puma_shoulder_origin.yaml"),
                 ("models/puma_track.urdf.xacro", "tasks/puma_dynamics.yaml"),
                 ("models/ur5_track.urdf.xacro", "tasks/ur5_track_prescribed.yaml")]
#: "Scale option 2" scales the nonlinear constraints too: on puma_dynamics at m = 50 SNOPT then
#: takes 25 major iterations, against 927 with its default (linear constraints only).
SOLVER_OPTIONS = {
    "snopt": {"Major optimality tolerance": 1e-6, "Major feasibility tolerance": 1e-9,
              "Major iterations limit": 5000, "Iterations limit": 10 ** 7, "Scale option": 2},
    "ipopt": {"tol": 1e-8, "constr_viol_tol": 1e-9, "max_iter": 5000},
}
ITERATIONS = {"snopt": r"No\. of major iterations\s+(\d+)", "ipopt": r"Number of Iterations\.+:\s+(\d+)"}


# ---------------------------------------------------------------------------------------------
# The robot in Drake

def drake_urdf(path, xacro_args) -> str:
    """The model's URDF without visuals and collisions (Drake needs only the inertias), with its
    root link welded to the world as Pinocchio's fixed-base model has it."""
    root = ET.fromstring(render_urdf(path, xacro_args))
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    children = {j.find("child").get("link") for j in root.findall("joint")}  # not a transmission's
    roots = [link.get("name") for link in root.iter("link") if link.get("name") not in children]
    if len(roots) != 1:
        raise ValueError(f"the model has {len(roots)} root links ({roots}); one is needed")
    if roots[0] != "world":  # Drake's URDF parser takes a link named world as the world itself
        weld = ET.SubElement(root, "joint", name="bench_world_weld", type="fixed")
        ET.SubElement(weld, "parent", link="world")
        ET.SubElement(weld, "child", link=roots[0])
        ET.SubElement(root, "link", name="world")
    return ET.tostring(root, encoding="unicode")


class DrakeRobot:
    """The resolved problem's robot as a Drake plant (double and AutoDiffXd), by joint name.

    The payload is an extra body welded to the payload frame, massless in the model and given
    its mass m_L in the context, so the inverse dynamics include the point mass exactly.
    """

    def __init__(self, desc: dict):
        self.plant = MultibodyPlant(time_step=0.0)
        urdf = drake_urdf(desc["model"], desc["xacro_args"])
        model = Parser(self.plant).AddModelsFromString(urdf, "urdf")[0]
        # the payload: a point mass at the payload frame's origin, its mass set per context
        massless = SpatialInertia(0.0, np.zeros(3), UnitInertia(0, 0, 0))
        point = self.plant.AddRigidBody("bench_payload", model, massless)
        self.plant.WeldFrames(self._payload_frame(self.plant, desc["payload_frame"]), point.body_frame())
        self.plant.mutable_gravity_field().set_gravity_vector(np.asarray(desc["gravity"], float))
        self.plant.Finalize()
        self.plant_ad = self.plant.ToAutoDiffXd()
        self.context = self.plant.CreateDefaultContext()
        self.context_ad = self.plant_ad.CreateDefaultContext()
        self.point, self.point_ad = point, self.plant_ad.get_body(point.index())
        self.forces, self.forces_ad = MultibodyForces(self.plant), MultibodyForces_[AutoDiffXd](self.plant_ad)
        self.planned = desc["planned"]
        self.prescribed = list(desc["prescribed"])
        joint = self.plant.GetJointByName
        self.iq = {n: joint(n).position_start() for n in self.moving()}
        self.iv = {n: joint(n).velocity_start() for n in self.moving()}
        self.locked = {n: float(desc["locked"].get(n, 0.0)) for n in self.moving()
                       if n not in self.planned + self.prescribed}

    def moving(self) -> list[str]:
        """Names of the plant's one-degree-of-freedom joints."""
        plant = self.plant
        joints = [plant.get_joint(i) for i in plant.GetJointIndices()]
        return [j.name() for j in joints if j.num_velocities() == 1]

    @staticmethod
    def _payload_frame(plant, name):
        """The Drake frame of a Pinocchio frame name: a link's body frame, or a joint's child frame."""
        if plant.HasBodyNamed(name):
            return plant.GetBodyByName(name).body_frame()
        if plant.HasJointNamed(name):
            return plant.GetJointByName(name).frame_on_child()
        return plant.GetFrameByName(name)

    def states(self, qp, vp, ap, qr, vr, ar):
        """Full Drake (q, v, a) rows from planned and prescribed values (..., n) and locked ones."""
        N = len(qp)
        Q, V, A = (np.zeros((N, self.plant.num_positions())), np.zeros((N, self.plant.num_velocities())),
                   np.zeros((N, self.plant.num_velocities())))
        for n, value in self.locked.items():
            Q[:, self.iq[n]] = value
        for names, (q, v, a) in ((self.planned, (qp, vp, ap)), (self.prescribed, (qr, vr, ar))):
            for k, n in enumerate(names):
                Q[:, self.iq[n]], V[:, self.iv[n]], A[:, self.iv[n]] = q[:, k], v[:, k], a[:, k]
        return Q, V, A

    def generalized_force(self, q, v, a, m):
        """``ID(q, v, a) - tau_gravity`` of all velocities with ``m`` kg at the payload frame
        (float or AutoDiffXd); Drake's inverse dynamics leaves gravity out, so it is added here."""
        ad = np.asarray(q).dtype == object
        plant, context = (self.plant_ad, self.context_ad) if ad else (self.plant, self.context)
        point, forces = (self.point_ad, self.forces_ad) if ad else (self.point, self.forces)
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        point.SetMass(context, m)
        return plant.CalcInverseDynamics(context, a, forces) - plant.CalcGravityGeneralizedForces(context)


# ---------------------------------------------------------------------------------------------
# dlcc's side of the problem (Pinocchio), rebuilt from result.problem

def dlcc_problem(desc: dict):
    """The dlcc Problem that ``result.problem`` describes (joint-space endpoints, no IK)."""
    task = task_from_description(desc)
    return resolve(load_robot(desc["model"], task), task)


def continuous(problem, name) -> bool:
    """A joint whose Pinocchio configuration is (cos, sin): a plain angle in Drake, no limits."""
    robot = problem.robot
    return robot.model.joints[robot.joint_id(name)].nq == 2


def pin_states(problem, qp, vp, ap, qr, vr, ar):
    """Pinocchio (Q, V, A) of all moving joints from planned and prescribed values (N, ...)."""
    robot = problem.robot
    Q = np.tile(problem.q_start, (len(qp), 1))
    V, A = np.zeros((len(qp), robot.model.nv)), np.zeros((len(qp), robot.model.nv))
    for names, values in ((robot.planned, qp), (robot.prescribed, qr)):
        for k, n in enumerate(names):
            set_joint(robot, Q, n, values[:, k])
    V[:, robot.vp], V[:, robot.vr], A[:, robot.vp], A[:, robot.vr] = vp, vr, ap, ar
    return Q, V, A


def pin_states_at(problem, t, qp, vp, ap):
    """:func:`pin_states` at times ``t``, the prescribed joints on their profiles."""
    return pin_states(problem, qp, vp, ap, *problem.prescribed_motion(t))


def planned_angles(problem, Q):
    """Planned joint values along Pinocchio configurations, continuous joints unwrapped."""
    cols = [joint_values(problem.robot, Q, n) for n in problem.robot.planned]
    return np.column_stack([np.unwrap(c) if continuous(problem, n) else c
                            for c, n in zip(cols, problem.robot.planned)])


# ---------------------------------------------------------------------------------------------
# The collocation NLP

class Collocation:
    """Implicit Hermite-Simpson collocation of the payload problem in a MathematicalProgram."""

    def __init__(self, desc: dict, problem, drake: DrakeRobot):
        self.desc, self.problem, self.drake = desc, problem, drake
        robot = problem.robot
        n, K, h = robot.n, problem.m, problem.h
        self.n, self.K, self.h = n, K, h
        self.t_knots = problem.t
        self.t_mid = problem.t[:-1] + h / 2
        prog = self.prog = MathematicalProgram()
        new = lambda rows, name: prog.NewContinuousVariables(rows, n, name)
        q, v, a, tau = (new(K + 1, x) for x in ("q", "v", "a", "tau"))      # at the knots
        qc, vc, ac, tauc = (new(K, x) for x in ("qc", "vc", "ac", "tauc"))  # at the midpoints
        self.q, self.v, self.a, self.tau = q, v, a, tau
        self.qc, self.vc, self.ac, self.tauc = qc, vc, ac, tauc
        self.m = prog.NewContinuousVariables(1, "m_L")[0]

        # Hermite-Simpson: midpoint interpolation and Simpson quadrature, torques linear
        zero = lambda e: prog.AddLinearEqualityConstraint(e.ravel(), np.zeros(e.size))
        zero(qc - (q[:-1] + q[1:]) / 2 - h / 8 * (v[:-1] - v[1:]))
        zero(vc - (v[:-1] + v[1:]) / 2 - h / 8 * (a[:-1] - a[1:]))
        zero(q[1:] - q[:-1] - h / 6 * (v[:-1] + 4 * vc + v[1:]))
        zero(v[1:] - v[:-1] - h / 6 * (a[:-1] + 4 * ac + a[1:]))
        zero(tauc - (tau[:-1] + tau[1:]) / 2)

        # torque-speed lines at the knots, joint limits, rest at both ends, the payload's bounds
        K1 = np.array([desc["actuators"][j]["K1"] for j in robot.planned])
        K2 = np.array([desc["actuators"][j]["K2"] for j in robot.planned])
        line = tau + K2 * v
        prog.AddLinearConstraint(line.ravel(), np.tile(-K1, K + 1), np.tile(K1, K + 1))
        for i, j in enumerate(robot.planned):
            if j in desc["limits"] and not continuous(problem, j):
                lo, hi = desc["limits"][j]
                prog.AddBoundingBoxConstraint(lo, hi, np.r_[q[:, i], qc[:, i]])
        self.q_start = np.array([desc["q_start"][j] for j in robot.planned])
        self.q_goal = np.array([desc["q_goal"][j] for j in robot.planned])
        prog.AddBoundingBoxConstraint(self.q_start, self.q_start, q[0])
        prog.AddBoundingBoxConstraint(np.zeros(2 * n), np.zeros(2 * n), np.r_[v[0], v[-1]])
        self.goal = prog.AddBoundingBoxConstraint(self.q_goal, self.q_goal, q[-1])
        self.m_max = min(problem.payload_bound, 1e6)
        prog.AddBoundingBoxConstraint(0.0, self.m_max, self.m)
        prog.AddLinearCost(-self.m)

        # dynamics at the knots and the midpoints; prescribed and locked joints are constants
        t_all = np.r_[self.t_knots, self.t_mid]
        qr, vr, ar = problem.prescribed_motion(t_all)
        zeros = np.zeros((len(t_all), n))
        self.fixed = drake.states(zeros, zeros, zeros, qr, vr, ar)
        self.fixed_ad = tuple(np.vectorize(AutoDiffXd, otypes=[object])(X) for X in self.fixed)
        self.jq = np.array([drake.iq[j] for j in robot.planned])
        self.jv = np.array([drake.iv[j] for j in robot.planned])
        self.evaluations, self.callback_s = 0, 0.0
        points = [(q[k], v[k], a[k], tau[k]) for k in range(K + 1)] + \
                 [(qc[k], vc[k], ac[k], tauc[k]) for k in range(K)]
        for j, (qj, vj, aj, tj) in enumerate(points):
            prog.AddConstraint(lambda z, j=j: self.residual(z, j), np.zeros(n), np.zeros(n),
                               np.r_[qj, vj, aj, tj, self.m], description=f"dynamics[{j}]")

    def residual(self, z, j):
        """Planned rows of ``ID + payload - tau`` at collocation point ``j`` (knots, then midpoints)."""
        start, n = time.perf_counter(), self.n
        Q, V, A = self.fixed_ad if z.dtype == object else self.fixed
        q, v, a = Q[j].copy(), V[j].copy(), A[j].copy()
        q[self.jq], v[self.jv], a[self.jv] = z[:n], z[n:2 * n], z[2 * n:3 * n]
        out = self.drake.generalized_force(q, v, a, z[4 * n])[self.jv] - z[3 * n:4 * n]
        self.evaluations += 1
        self.callback_s += time.perf_counter() - start
        return out

    def goal_near(self, q_end):
        """Continuous joints: the goal angle, shifted by whole turns to lie nearest ``q_end``."""
        goal = self.q_goal.copy()
        for i, j in enumerate(self.problem.robot.planned):
            if continuous(self.problem, j):
                goal[i] += 2 * np.pi * np.round((q_end[i] - goal[i]) / (2 * np.pi))
        self.goal.evaluator().set_bounds(goal, goal)

    def initial_values(self, Qp, Vp, Ap, tau, m) -> np.ndarray:
        """The decision vector of a knot trajectory; midpoints by Hermite interpolation."""
        h = self.h
        x = np.zeros(self.prog.num_vars())
        values = {
            "q": Qp, "v": Vp, "a": Ap, "tau": tau,
            "qc": (Qp[:-1] + Qp[1:]) / 2 + h / 8 * (Vp[:-1] - Vp[1:]),
            "vc": (Vp[:-1] + Vp[1:]) / 2 + h / 8 * (Ap[:-1] - Ap[1:]),
            "ac": (Ap[:-1] + Ap[1:]) / 2, "tauc": (tau[:-1] + tau[1:]) / 2,
        }
        for name, val in values.items():
            x[self.prog.FindDecisionVariableIndices(getattr(self, name).ravel())] = val.ravel()
        x[self.prog.FindDecisionVariableIndex(self.m)] = np.clip(m, 0.0, self.m_max)
        self.goal_near(Qp[-1])
        return x

    def solve(self, solver: str, x0, extra: dict | None = None) -> dict:
        """Solve with SNOPT or IPOPT from ``x0`` (options: SOLVER_OPTIONS, then ``extra``); times
        only ``Solve()``."""
        s = SnoptSolver() if solver == "snopt" else IpoptSolver()
        if not s.available() or not s.enabled():
            raise RuntimeError(f"{solver} is not available in this Drake build")
        options = SolverOptions()
        log = tempfile.NamedTemporaryFile(suffix=".txt", delete=False).name
        options.SetOption(CommonSolverOption.kPrintFileName, log)
        chosen = {**SOLVER_OPTIONS[solver], **(extra or {})}
        for key, value in chosen.items():
            options.SetOption(s.id(), key, value)
        self.evaluations, self.callback_s = 0, 0.0
        start = time.perf_counter()
        result = s.Solve(self.prog, x0, options)
        elapsed = time.perf_counter() - start
        text = Path(log).read_text(errors="replace")
        Path(log).unlink()
        found = re.search(ITERATIONS[solver], text)
        details = result.get_solver_details()
        return {"solver": solver, "options": chosen, "success": bool(result.is_success()),
                "solution_result": result.get_solution_result().name,
                "solver_status": int(details.info if solver == "snopt" else details.status),
                "iterations": int(found.group(1)) if found else None,
                "constraint_evaluations": self.evaluations, "solve_s": elapsed,
                "callback_s": self.callback_s, "result": result}

    def knots(self, result):
        """Planned (q, v, a, tau) at the knots and the payload of a solution."""
        get = result.GetSolution
        return get(self.q), get(self.v), get(self.a), get(self.tau), float(get(self.m))

    def midpoints(self, result):
        """Planned (q, v, a, tau) at the interval midpoints of a solution."""
        get = result.GetSolution
        return get(self.qc), get(self.vc), get(self.ac), get(self.tauc)


# ---------------------------------------------------------------------------------------------
# Checks with dlcc's Pinocchio dynamics

def knot_check(problem, sol, mid) -> dict:
    """Torque-speed violation at the knots of Drake's solution, its torque from Pinocchio's inverse
    dynamics; and how far that torque is from Drake's torque variables at knots and midpoints."""
    qp, vp, ap, tau, m = sol
    robot, dyn = problem.robot, problem.dynamics
    Q, V, A = pin_states_at(problem, problem.t, qp, vp, ap)
    tau_pin = dyn.inverse_dynamics(Q, V, A, m)[:, robot.vp]
    Qc, Vc, Ac = pin_states_at(problem, problem.t[:-1] + problem.h / 2, *mid[:3])
    mid_gap = np.abs(dyn.inverse_dynamics(Qc, Vc, Ac, m)[:, robot.vp] - mid[3]).max()
    K1, K2 = robot.K1(robot.planned), robot.K2(robot.planned)
    excess = np.maximum(np.abs(tau_pin + K2 * vp) - K1, 0.0)
    k, i = np.unravel_index(np.argmax(excess / K1), excess.shape)
    return {"max_torque_speed_violation": float(excess[k, i]),
            "percent_of_K1": float(excess[k, i] / K1[i] * 100), "joint": robot.planned[i],
            "time_s": float(problem.t[k]), "pinocchio_vs_drake_torque": float(np.abs(tau_pin - tau).max()),
            "pinocchio_vs_drake_torque_midpoints": float(mid_gap)}


def resimulate(problem, desc, sol) -> dict:
    """dlcc's own verification (re-simulation, torque check between knots) of Drake's solution."""
    qp, vp, ap, tau, m = sol
    table = {"time": problem.t}
    for i, n in enumerate(problem.robot.planned):
        table[f"q_{n}"], table[f"qd_{n}"], table[f"tau_{n}"] = qp[:, i], vp[:, i], tau[:, i]
    result = Result(m, 0.0, None, {}, True, "converged", "", [], 0.0,
                    {**desc, "transcription": "hermite_simpson"}, trajectory=table)
    v = verify(result, problem)
    keys = ("max_position_error", "max_velocity_error", "payload_position_error_m", "interval_position_error",
            "interval_velocity_error", "torque_violation", "joint_limit_violation",
            "interpolated_torque_violation")
    return {k: v[k] for k in keys}


def selfcheck(desc: dict, problem, drake: DrakeRobot, count: int = 20, seed: int = 0) -> dict:
    """Drake's generalized force against dlcc's Pinocchio dynamics at random states (the loaded
    model, and the bare model plus ``m_L * payload_torque``), and the collocation residual's
    AutoDiff Jacobian against central differences."""
    rng = np.random.default_rng(seed)
    robot, dyn = problem.robot, problem.dynamics
    n, nr = robot.n, len(robot.prescribed)
    qp, qr = rng.uniform(-np.pi, np.pi, (count, n)), rng.uniform(-np.pi, np.pi, (count, nr))
    vp, ap, vr, ar = (rng.normal(size=(count, k)) for k in (n, n, nr, nr))
    masses = rng.uniform(0.0, 20.0, count)
    Qd, Vd, Ad = drake.states(qp, vp, ap, qr, vr, ar)
    Q, V, A = pin_states(problem, qp, vp, ap, qr, vr, ar)
    drake_rows = [drake.iv[j] for j in robot.planned + robot.prescribed]
    pin_rows = [robot.v_index(j) for j in robot.planned + robot.prescribed]
    worst = scale = 0.0
    for k, m in enumerate(masses):  # one state at a time: a plant context holds one
        tau_drake = drake.generalized_force(Qd[k], Vd[k], Ad[k], m)[drake_rows]
        loaded = dyn.inverse_dynamics(Q[k:k + 1], V[k:k + 1], A[k:k + 1], m)[0, pin_rows]
        split = dyn.inverse_dynamics(Q[k:k + 1], V[k:k + 1], A[k:k + 1], 0.0)[0, pin_rows] + \
            m * dyn.payload_torque(Q[k], V[k], A[k])[pin_rows]
        worst = max(worst, np.abs(tau_drake - loaded).max(), np.abs(tau_drake - split).max())
        scale = max(scale, np.abs(loaded).max())

    col, j = Collocation(desc, problem, drake), problem.m // 2
    z = np.r_[rng.uniform(-1, 1, 3 * n), 10 * rng.normal(size=n), 5.0]
    out = col.residual(np.array([AutoDiffXd(x, d) for x, d in zip(z, np.eye(len(z)))], dtype=object), j)
    value_gap = float(np.abs(np.array([o.value() for o in out]) - col.residual(z, j)).max())
    J_ad = np.array([o.derivatives() for o in out])
    eps = 1e-6
    J_fd = np.column_stack([(col.residual(z + eps * e, j) - col.residual(z - eps * e, j)) / (2 * eps)
                            for e in np.eye(len(z))])
    jac_gap = float(np.abs(J_ad - J_fd).max() / max(1.0, np.abs(J_fd).max()))
    ok = worst < 1e-8 and value_gap < 1e-10 and jac_gap < 1e-6
    return {"states": count, "max_torque_difference": float(worst), "largest_torque": float(scale),
            "autodiff_value_difference": value_gap, "autodiff_vs_central_difference": jac_gap, "ok": bool(ok)}


# ---------------------------------------------------------------------------------------------
# The benchmark

def run_dlcc(model, task, args):
    """dlcc.solve in-process, timed."""
    kw = {}
    if args.knots is not None:
        kw["knots"] = args.knots
    if args.method is not None:
        kw["method"] = args.method
    if args.lp_solver is not None:
        kw["lp_solver"] = args.lp_solver
    start = time.perf_counter()
    r = dlcc.solve(model, task, log=None, check=False, **kw)
    return r, time.perf_counter() - start


def guess(col: Collocation, problem, r, warm: bool):
    """Drake's starting point: dlcc's quintic guess, or dlcc's returned trajectory."""
    robot = problem.robot
    if not warm or not r.trajectory:
        g = quintic_guess(problem)
        Q = g.trajectory.Q
        return col.initial_values(planned_angles(problem, Q), g.trajectory.V[:, robot.vp],
                                  g.accelerations[:, robot.vp], g.trajectory.tau, g.payload)
    tr = r.trajectory
    qp = np.column_stack([tr[f"q_{n}"] for n in robot.planned])
    qp = np.column_stack([np.unwrap(qp[:, i]) if continuous(problem, n) else qp[:, i]
                          for i, n in enumerate(robot.planned)])
    vp = np.column_stack([tr[f"qd_{n}"] for n in robot.planned])
    tau = np.column_stack([tr[f"tau_{n}"] for n in robot.planned])
    Q, V, A = pin_states_at(problem, problem.t, qp, vp, np.zeros_like(vp))
    ap = problem.dynamics.accelerations(Q, V, tau, problem.profile_a, r.payload_kg)
    return col.initial_values(qp, vp, ap, tau, r.payload_kg)


def bench(name, model, task, args) -> dict:
    """One task: dlcc, then Drake on dlcc's resolved problem, then Drake checked by Pinocchio."""
    r, dlcc_s = run_dlcc(model, task, args)
    desc = r.problem
    row = {"task": name, "knots": desc["knots"],
           "dlcc": {"payload": r.payload_kg, "converged": r.converged, "status": r.status,
                    "iterations": len(r.iterations), "solve_s": dlcc_s,
                    "method": desc.get("method", args.method or "default"),
                    "static_capacity_kg": r.static_capacity_kg}}
    if min(r.static_capacity_kg.values()) < 0:
        row["drake"] = {"skipped": "an end point cannot be held at rest (static capacity < 0)"}
        return row
    start = time.perf_counter()
    problem = dlcc_problem(desc)
    drake = DrakeRobot(desc)
    col = Collocation(desc, problem, drake)
    x0 = guess(col, problem, r, args.warm_start_from_dlcc)
    setup = time.perf_counter() - start
    out = col.solve(args.solver, x0, dict(args.solver_option))
    result = out.pop("result")
    sol = col.knots(result)
    warm = args.warm_start_from_dlcc and bool(r.trajectory)
    row["drake"] = {**out, "payload": sol[-1], "setup_s": setup, "transcription": "hermite-simpson",
                    "guess": "dlcc trajectory" if warm else "quintic (dlcc's)",
                    "check": knot_check(problem, sol, col.midpoints(result))}
    if args.resimulate:
        row["drake"]["resimulation"] = resimulate(problem, desc, sol)
    if r.payload_kg > 0:
        row["payload_rel_diff"] = (sol[-1] - r.payload_kg) / r.payload_kg
    row["time_ratio"] = out["solve_s"] / dlcc_s
    return row


def drake_process(path: str, args) -> int:
    """The Drake side of ``--process``: the problem of a dlcc ``result.json`` solved from dlcc's quintic
    guess; prints one JSON line, with the time this process spent importing and running dlcc."""
    start = time.perf_counter()
    desc = json.loads(Path(path).read_text())["problem"]
    problem = dlcc_problem(desc)
    dlcc_s = time.perf_counter() - start
    col = Collocation(desc, problem, DrakeRobot(desc))
    start = time.perf_counter()
    x0 = guess(col, problem, None, False)
    dlcc_s += time.perf_counter() - start
    out = col.solve(args.solver, x0, dict(args.solver_option))
    result = out.pop("result")
    print(json.dumps({**out, "payload": col.knots(result)[-1], "dlcc_share_s": DLCC_IMPORT_S + dlcc_s}))
    return 0


def bench_process(name, model, task, args) -> dict:
    """One task, each side as a user runs it, in a fresh process timed from outside: ``dlcc solve``
    (its verification included, no figures or page), then a Drake process on the problem of its
    ``result.json`` (:func:`drake_process`)."""
    here = Path(sys.executable).parent / "dlcc"
    solve = [str(here)] if here.exists() else [sys.executable, "-m", "dlcc.cli"]
    extra = ["--knots", str(args.knots)] if args.knots is not None else []
    extra += ["--method", args.method] if args.method is not None else []
    extra += ["--lp-solver", args.lp_solver] if args.lp_solver is not None else []
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "out"
        start = time.perf_counter()
        ran = subprocess.run(solve + ["solve", str(model), str(task), "--out", str(out), "--no-plots",
                                      "--no-html"] + extra, capture_output=True, text=True, check=False)
        dlcc_s = time.perf_counter() - start
        if not (out / "result.json").exists():
            return {"task": name, "dlcc": {"exit": ran.returncode, "error": ran.stderr.strip()[-500:]}}
        r = json.loads((out / "result.json").read_text())
        options = [a for k, v in args.solver_option for a in ("--solver-option", k, str(v))]
        start = time.perf_counter()
        other = subprocess.run([sys.executable, __file__, "--drake-process", str(out / "result.json"),
                                "--solver", args.solver] + options, capture_output=True, text=True, check=False)
        drake_s = time.perf_counter() - start
    if other.returncode != 0:
        return {"task": name, "drake": {"exit": other.returncode, "error": other.stderr.strip()[-500:]}}
    drake = json.loads(other.stdout.strip().splitlines()[-1])
    drake.pop("options", None)
    row = {"task": name, "knots": r["problem"]["knots"],
           "dlcc": {"exit": ran.returncode, "status": r["status"], "payload": r["payload_kg"],
                    "iterations": len(r["iterations"]), "verified": r["verified"], "process_s": dlcc_s,
                    "solve_s": r["wall_time_s"]},
           "drake": {**drake, "process_s": drake_s},
           "process_ratio": drake_s / dlcc_s,
           "process_ratio_without_dlcc_share": (drake_s - drake["dlcc_share_s"]) / dlcc_s}
    if r["payload_kg"] > 0:
        row["payload_rel_diff"] = (drake["payload"] - r["payload_kg"]) / r["payload_kg"]
    return row


def study(robot: str, count: int, seed: int):
    """Tasks of scripts/convergence_study.py's ``study_tasks`` as (name, model, Task)."""
    path = ROOT / "scripts" / "convergence_study.py"
    spec = importlib.util.spec_from_file_location("convergence_study", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    if not hasattr(module, "study_tasks"):
        sys.exit("scripts/convergence_study.py has no study_tasks(robot, count, seed) yet; use --tasks")
    return [(t["name"], t["model"], parse_task(t["task"])) for t in module.study_tasks(robot, count, seed)]


def repo_path(name: str) -> str:
    """A path as given, or relative to the repository when it is there."""
    return name if Path(name).exists() or not (ROOT / name).exists() else str(ROOT / name)


def number(text: str):
    """A solver option's value: int, float or string."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", nargs="+", metavar="MODEL:TASK", help="default: the shipped tasks")
    ap.add_argument("--knots", type=int, help="override the tasks' knots m")
    ap.add_argument("--method", choices=["qp", "ilp"], help="dlcc.solve's method (if it has one)")
    ap.add_argument("--lp-solver", help="dlcc.solve's subproblem solver (clarabel, piqp)")
    ap.add_argument("--solver", choices=["snopt", "ipopt"], default="snopt")
    ap.add_argument("--solver-option", nargs=2, action="append", default=[], metavar=("KEY", "VALUE"),
                    type=str, help="an extra SNOPT/IPOPT option, e.g. 'Scale option' 0")
    ap.add_argument("--warm-start-from-dlcc", action="store_true", help="start Drake from dlcc's answer")
    ap.add_argument("--resimulate", action="store_true", help="dlcc's full verification of Drake's answer")
    ap.add_argument("--selfcheck", action="store_true", help="check Drake's dynamics against dlcc's and exit")
    ap.add_argument("--study", choices=["puma", "ur5"], help="tasks from scripts/convergence_study.py")
    ap.add_argument("--process", action="store_true",
                    help="time each side as a whole process (dlcc solve; a Drake process on its result.json)")
    ap.add_argument("--drake-process", metavar="RESULT_JSON", help=argparse.SUPPRESS)
    ap.add_argument("--count", type=int, default=4)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    args.solver_option = [(k, number(v)) for k, v in args.solver_option]
    if args.method and "method" not in inspect.signature(dlcc.solve).parameters:
        sys.exit(f"this dlcc.solve takes no method= keyword; run without --method {args.method}")

    if args.drake_process:
        return drake_process(args.drake_process, args)
    if args.study:
        tasks = study(args.study, args.count, args.seed)
        if args.process:  # the study's tasks as their files (tasks/study/)
            tasks = [(name, model, ROOT / "tasks" / "study" / f"{name}.yaml") for name, model, _ in tasks]
    else:
        pairs = [t.split(":", 1) for t in args.tasks] if args.tasks else DEFAULT_TASKS
        tasks = [(Path(t).stem, repo_path(m), repo_path(t)) for m, t in pairs]

    if args.selfcheck:
        ok = True
        for name, model, task in tasks:
            task = load_task(task) if isinstance(task, str) else task
            problem = resolve(load_robot(model, task), task)
            desc = problem.describe()
            check = selfcheck(desc, problem, DrakeRobot(desc))
            ok &= check["ok"]
            print(json.dumps({"task": name, "selfcheck": check}), flush=True)
        return 0 if ok else 1

    rows = []
    for name, model, task in tasks:
        rows.append((bench_process if args.process else bench)(name, model, task, args))
        print(json.dumps(rows[-1]), flush=True)
    print(json.dumps({"summary": summary(rows, args)}), flush=True)
    return 0


def summary(rows: list[dict], args) -> dict:
    """Medians over the tasks (of those that have the figure)."""
    def median(values):
        values = [v for v in values if v is not None]
        return statistics.median(values) if values else None

    diffs = [r.get("payload_rel_diff") for r in rows]
    if args.process:
        return {"tasks": len(rows), "solver": args.solver, "mode": "whole processes",
                "median_payload_rel_diff": median(diffs),
                "median_dlcc_process_s": median([r.get("dlcc", {}).get("process_s") for r in rows]),
                "median_drake_process_s": median([r.get("drake", {}).get("process_s") for r in rows]),
                "median_process_ratio": median([r.get("process_ratio") for r in rows]),
                "median_process_ratio_without_dlcc_share": median(
                    [r.get("process_ratio_without_dlcc_share") for r in rows])}
    return {"tasks": len(rows), "solver": args.solver, "method": args.method or "default",
            "median_payload_rel_diff": median(diffs),
            "median_abs_payload_rel_diff": median([abs(d) for d in diffs if d is not None]),
            "median_dlcc_solve_s": median([r["dlcc"]["solve_s"] for r in rows]),
            "median_drake_solve_s": median([r["drake"].get("solve_s") for r in rows]),
            "median_drake_setup_s": median([r["drake"].get("setup_s") for r in rows]),
            "median_time_ratio": median([r.get("time_ratio") for r in rows]),
            "dlcc_converged": sum(r["dlcc"]["converged"] for r in rows),
            "drake_success": sum(bool(r["drake"].get("success")) for r in rows)}


if __name__ == "__main__":
    sys.exit(main())
