"""Prescribed joints' torque-speed lines: their linearization, the LP rows, and what they cost."""

import csv

import numpy as np
import pytest
import yaml
from conftest import PUMA, ROOT, TASKS, central_difference

from dlcc import solve
from dlcc.errors import InputError
from dlcc.optimize.prescribed import PrescribedTorques
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import load_task, parse_task
from dlcc.trajectory import Trajectory

UR5 = ROOT / "models" / "ur5_track.urdf.xacro"
ELBOW_K1 = 100.0  # below the 110 N*m the UR5 task's elbow needs when it is not bounded


def ur5_raw(**edits):
    raw = yaml.safe_load((TASKS / "ur5_track_prescribed.yaml").read_text())
    raw.update(edits)
    return raw


def with_elbow(raw, **spec):
    raw["actuators"]["elbow_joint"] = {"K1": ELBOW_K1, "K2": 47.62, **spec}
    return raw


@pytest.fixture(scope="module", params=["ur5", "puma"])
def setup(request):
    if request.param == "ur5":
        task, model = parse_task(ur5_raw(knots=8), "ur5"), UR5
    else:  # the paper's elbow, bounded here only to check its derivatives
        raw = yaml.safe_load((TASKS / "puma_shoulder_origin.yaml").read_text())
        raw["actuators"]["elbow"].pop("bounded")
        raw["knots"] = 8
        task, model = parse_task(raw, "puma"), PUMA
    problem = resolve(load_robot(model, task), task)
    guess = quintic_guess(problem).trajectory
    rng = np.random.default_rng(5)
    V = guess.V.copy()  # off the guess, so that velocities, torques and payload are generic
    V[:, problem.robot.vp] += rng.normal(scale=0.3, size=(len(V), problem.robot.n))
    traj = Trajectory(guess.Q, V, guess.tau + rng.normal(scale=2.0, size=guess.tau.shape), 1.3)
    return problem, PrescribedTorques(problem, len(traj.tau)), traj


@pytest.mark.parametrize("kind", ["q", "v", "tau", "mass"])
def test_prescribed_torque_linearization_matches_finite_differences(setup, kind):
    """d tau_r / d(q_p, qd_p, tau_p, m_L) from the RNEA derivatives chained through the planned
    accelerations matches central differences of the prescribed torques, stepped with retract."""
    problem, pres, traj = setup
    model, vp, n = problem.robot.model, problem.robot.vp, problem.robot.n
    lin = pres.linearize(traj, 1.0)
    K = len(traj.tau)
    assert lin.line.shape == (K, len(pres.names)) and len(pres.names) == len(problem.robot.prescribed)
    eps = 1e-6
    for j in (0, K // 2, K - 1):
        for i in range(n):
            dq, dv, dtau, dm = np.zeros((K, n)), np.zeros((K, n)), np.zeros((K, n)), 0.0
            if kind == "q":
                dq[j, i], expect = eps, lin.dX[j, :, i]
            elif kind == "v":
                dv[j, i], expect = eps, lin.dX[j, :, n + i]
            elif kind == "tau":
                dtau[j, i], expect = eps, lin.dtau[j, :, i]
            else:
                dm, expect = eps, lin.dm[j]
            numeric = central_difference(pres.torques, traj, model, vp, dq, dv, dtau, dm, eps)[j]
            assert np.allclose(numeric, expect, atol=1e-5, rtol=1e-5), (kind, j, i)
            if kind == "mass":
                break
    # The line at the iterate is the exact torque plus K2 qd.
    exact = pres.torques(traj) + pres.K2 * traj.V[:K, pres.rows]
    assert np.allclose(lin.line, exact)


@pytest.mark.parametrize("radius", [0.02, 0.3])
def test_lp_rows_carry_the_linearized_lines(radius, monkeypatch):
    """The LP prices one relaxation per torque knot and bounded prescribed joint, and leaving out the
    rows the trust region cannot reach changes nothing: the same optimum as with every row."""
    from dlcc.optimize import transcription
    from dlcc.optimize.ilp import ILP
    from dlcc.optimize.lp import solve_lp
    from dlcc.optimize.prescribed import prescribed_rows

    raw = with_elbow(ur5_raw(knots=6))
    task = parse_task(raw, "ur5")
    problem = resolve(load_robot(UR5, task), task)
    method = ILP(problem)
    traj = quintic_guess(problem).trajectory
    K, r = method.layout.tau_knots, len(problem.bounded_prescribed)
    assert method.layout.slack == K * r and method.layout.size == method.layout.rho + K * r
    lin, bounds = method.transcription.linearize(traj), method.bounds(traj)
    lp, _ = method.subproblem(traj, lin, bounds, radius)
    cols = method.layout.rho + np.arange(K * r)
    assert np.allclose(lp.c[cols], np.tile(method.defect_weight / problem.robot.K1(problem.bounded_prescribed), K))
    monkeypatch.setattr(transcription, "prescribed_rows", lambda layout, lin, reach: prescribed_rows(layout, lin))
    every, _ = method.subproblem(traj, lin, bounds, radius)
    assert every.A.shape[0] > lp.A.shape[0]
    a, b = solve_lp(lp), solve_lp(every)
    assert a.ok and b.ok and a.objective == pytest.approx(b.objective, rel=1e-6, abs=1e-7)


def test_bounded_false_is_validated():
    """bounded: false is for prescribed joints only, and must be a boolean."""
    raw = ur5_raw()
    raw["actuators"]["track"]["bounded"] = False
    with pytest.raises(InputError, match="only a prescribed joint"):
        parse_task(raw, "t")
    raw = ur5_raw()
    raw["actuators"]["elbow_joint"]["bounded"] = "no"
    with pytest.raises(InputError, match="true or false"):
        parse_task(raw, "t")
    raw = ur5_raw()
    raw["actuators"]["elbow_joint"] = {"bounded": False}  # the URDF's constants, not enforced
    assert parse_task(raw, "t").unbounded == ["elbow_joint"]


def test_paper_tasks_leave_the_elbow_unbounded():
    """The paper's tasks keep its reading: the elbow's line is not enforced, the statics count the
    planned joints only; bounded, the elbow cannot hold the arm at the goal."""
    task = load_task(TASKS / "puma_shoulder_origin.yaml")
    problem = resolve(load_robot(PUMA, task), task)
    assert task.unbounded == ["elbow"] and problem.bounded_prescribed == []
    assert problem.describe()["actuators"]["elbow"]["bounded"] is False
    task.unbounded = []
    bounded = resolve(load_robot(PUMA, task), task)
    assert bounded.capacity["goal"].joint == "elbow" and not bounded.capacity["goal"].feasible


def test_condensed_formulation_refuses_bounded_prescribed_joints():
    """The paper's condensed LP bounds only planned joints: it says so instead of ignoring them."""
    task = parse_task(ur5_raw(knots=6), "ur5")
    problem = resolve(load_robot(UR5, task), task)
    from dlcc.optimize import make_method

    with pytest.raises(InputError, match="bounded: false"):
        make_method(problem, "ilp", "condensed")


@pytest.fixture(scope="module")
def elbow_runs(tmp_path_factory):
    """The UR5 task with the elbow's K1 below what it needs, bounded and not, solved to convergence
    (the bounded run is refined once: at 50 knots its motion breaks a line between the knots)."""
    out = {}
    for name, spec in (("bounded", {}), ("unbounded", {"bounded": False})):
        task = parse_task(with_elbow(ur5_raw(), **spec), name)
        result = solve(str(UR5), task, log=None)
        out[name] = (result, result.save(tmp_path_factory.mktemp(name) / "result"))
    return out


def read_csv(folder):
    with open(folder / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def line_excess(table, joint, K1):
    """Largest excess of a joint's torque over its torque-speed line at the knots, % of K1."""
    tau = table[f"tau_{joint}"]
    return float(np.max(np.maximum(tau - table[f"tau_max_{joint}"], table[f"tau_min_{joint}"] - tau)) / K1 * 100)


def test_bounded_prescribed_joint_lowers_the_payload_and_verifies(elbow_runs):
    """Bounding the overloaded elbow carries less, keeps its torque on its line, and verifies;
    left unbounded the same elbow needs more than its line allows."""
    bounded, b_dir = elbow_runs["bounded"]
    free, f_dir = elbow_runs["unbounded"]
    assert free.converged and free.payload_kg == pytest.approx(19.1476, abs=1e-3)  # the statics decide
    assert bounded.converged and 0 < bounded.payload_kg < free.payload_kg - 1.0
    assert bounded.verified, bounded.failed_checks
    assert bounded.verification["torque_violation_by_joint"]["elbow_joint"] < 0.5
    assert line_excess(read_csv(b_dir), "elbow_joint", ELBOW_K1) < 0.5
    assert line_excess(read_csv(f_dir), "elbow_joint", ELBOW_K1) > 5.0
    assert "elbow_joint" not in free.verification["torque_violation_by_joint"]


def test_every_bounded_joint_stays_on_its_line(elbow_runs):
    """trajectory.csv: every joint the LP bounds, planned or prescribed, within 0.5% of K1 of its line
    at the knots; the verification's between-knot check covers and passes the same joints."""
    result, folder = elbow_runs["bounded"]
    table = read_csv(folder)
    actuators = result.problem["actuators"]
    joints = result.problem["planned"] + [n for n in result.problem["prescribed"]
                                          if actuators[n].get("bounded", True)]
    assert len(joints) == 7
    for n in joints:
        assert line_excess(table, n, actuators[n]["K1"]) < 0.5, n
    by_joint = result.verification["torque_violation_by_joint"]
    assert sorted(by_joint) == sorted(joints)
    assert max(by_joint.values()) < 0.5 and result.verification["torque_violation"]["percent_of_K1"] < 0.5
