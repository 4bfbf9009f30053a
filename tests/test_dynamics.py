"""Linearization of the discrete dynamics (eq 14-19) against finite differences."""

import numpy as np
import pinocchio as pin
import pytest

from dlcc.dynamics import Dynamics
from dlcc.optimize.ilp import ILP
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import load_task
from dlcc.trajectory import Trajectory

from conftest import PUMA, TASKS, central_difference


@pytest.fixture(scope="module", params=["euler", "trapezoidal", "rk4"])
def setup(request):
    task = load_task(TASKS / "puma_shoulder_origin.yaml")
    task.knots = 8
    task.transcription = request.param
    problem = resolve(load_robot(PUMA, task), task)
    guess = quintic_guess(problem).trajectory
    rng = np.random.default_rng(11)
    # Move off the rest-to-rest guess so that velocities, torques and payload are all generic.
    V = guess.V.copy()
    V[:, problem.robot.vp] += rng.normal(scale=0.3, size=(len(V), problem.robot.n))
    ilp = ILP(problem)
    tau = guess.tau[: ilp.layout.tau_knots]
    traj = Trajectory(guess.Q, V, tau + rng.normal(scale=2.0, size=tau.shape), 1.7)
    return problem, ilp, traj


def test_payload_torque_matches_rnea_difference(setup):
    """J_L^T (a_L - g) equals rnea(m+1) - rnea(m): the payload enters eq 10 exactly affinely."""
    problem, _, traj = setup
    dyn = Dynamics(problem.robot)
    rng = np.random.default_rng(2)
    for k in range(3):
        q, v, a = traj.Q[k + 2], rng.normal(size=dyn.model.nv), rng.normal(size=dyn.model.nv)
        dyn.set_payload(2.0)
        t2 = pin.rnea(dyn.model, dyn.data, q, v, a).copy()
        dyn.set_payload(3.0)
        t3 = pin.rnea(dyn.model, dyn.data, q, v, a).copy()
        assert np.allclose(t3 - t2, dyn.payload_torque(q, v, a), atol=1e-10)


@pytest.mark.parametrize("kind", ["q", "v", "tau", "mass"])
def test_linearization_matches_finite_differences(setup, kind):
    """Each block of eq 14 (G, H, B of eq 15-17) matches central differences of the defects."""
    problem, ilp, traj = setup
    tr, model, vp, n = ilp.transcription, problem.robot.model, problem.robot.vp, problem.robot.n
    d0, C0, C1, Cu, Cu1, Cm = tr.linearize(traj)
    m = len(d0)
    eps = 1e-6
    for j in (0, m // 2, m - 1):
        for i in range(n):
            dq, dv = np.zeros((m + 1, n)), np.zeros((m + 1, n))
            dtau, dm = np.zeros((len(traj.tau), n)), 0.0
            if kind == "q":
                dq[j, i] = eps
                expect = C0[j][:, i]
            elif kind == "v":
                dv[j, i] = eps
                expect = C0[j][:, n + i]
            elif kind == "tau":
                dtau[j, i] = eps
                expect = Cu[j][:, i]
            else:
                dm = eps
                expect = Cm[j]
            numeric = central_difference(tr.defects, traj, model, vp, dq, dv, dtau, dm, eps)[j]
            assert np.allclose(numeric, expect, atol=1e-6, rtol=1e-5), (kind, j, i)
            if kind == "mass":
                break


def test_next_knot_block_matches_finite_differences(setup):
    """The dX_{j+1} (and trapezoidal dtau_{j+1}) blocks match differences at the next knot."""
    problem, ilp, traj = setup
    tr, model, vp, n = ilp.transcription, problem.robot.model, problem.robot.vp, problem.robot.n
    d0, C0, C1, Cu, Cu1, Cm = tr.linearize(traj)
    m, eps = len(d0), 1e-6
    K = len(traj.tau)
    for i in range(2 * n):
        dX = np.zeros((m + 1, 2 * n))
        dX[3, i] = eps
        plus = tr.defects(traj.retract(model, vp, dX[:, :n], dX[:, n:], np.zeros((K, n)), 0.0))[2]
        minus = tr.defects(traj.retract(model, vp, -dX[:, :n], -dX[:, n:], np.zeros((K, n)), 0.0))[2]
        assert np.allclose((plus - minus) / (2 * eps), C1[2][:, i], atol=1e-6)
    if Cu1 is None:
        assert tr.name == "euler" and K == m
        return
    for i in range(n):  # trapezoidal: the torque at the interval's far end enters too
        dtau = np.zeros((K, n))
        dtau[3, i] = eps
        zero = np.zeros((m + 1, n))
        plus = tr.defects(traj.retract(model, vp, zero, zero, dtau, 0.0))[2]
        minus = tr.defects(traj.retract(model, vp, zero, zero, -dtau, 0.0))[2]
        assert np.allclose((plus - minus) / (2 * eps), Cu1[2][:, i], atol=1e-6)


def test_accelerations_of_a_fully_planned_arm_invert_its_rnea():
    """The Panda on its rail with every joint planned:
    the RNEA of the accelerations found gives back the torques, with a payload aboard, and their
    Jacobians from the RNEA derivatives match central differences of them."""
    from conftest import ROOT

    task = load_task(ROOT / "tests" / "tasks" / "panda_rail_joints.yaml")
    problem = resolve(load_robot(ROOT / "models" / "panda_rail.urdf", task), task)
    dyn, vp = problem.dynamics, problem.robot.vp
    assert len(vp) == dyn.model.nv and not len(problem.robot.vr)
    rng = np.random.default_rng(5)
    Q = np.array([problem.q_start + rng.normal(scale=0.2, size=dyn.model.nq) for _ in range(4)])
    V, tau = rng.normal(size=(4, len(vp))), rng.normal(scale=5.0, size=(4, len(vp)))
    none = np.zeros((4, 0))
    A = dyn.accelerations(Q, V, tau, none, 2.5)
    for q, v, a, u in zip(Q, V, A, tau):
        full_v, full_a = np.zeros(dyn.model.nv), np.zeros(dyn.model.nv)
        full_v[vp], full_a[vp] = v, a
        assert np.allclose(pin.rnea(dyn.model, dyn.data, q, full_v, full_a)[vp], u, atol=1e-9)
    _, fq, _, ftau, fm = dyn.linearize(Q, V, tau, none, 2.5)
    eps = 1e-6
    for k in range(len(vp)):
        e = np.zeros(len(vp))
        e[k] = eps
        dq = np.zeros(dyn.model.nv)
        dq[vp[k]] = eps
        plus, minus = dyn.accelerations(Q + dq, V, tau, none, 2.5), dyn.accelerations(Q - dq, V, tau, none, 2.5)
        assert np.allclose((plus - minus) / (2 * eps), fq[:, :, k], atol=1e-4)
        plus, minus = dyn.accelerations(Q, V, tau + e, none, 2.5), dyn.accelerations(Q, V, tau - e, none, 2.5)
        assert np.allclose((plus - minus) / (2 * eps), ftau[:, :, k], atol=1e-4)
    fd = (dyn.accelerations(Q, V, tau, none, 2.5 + eps) - dyn.accelerations(Q, V, tau, none, 2.5 - eps)) / (2 * eps)
    assert np.allclose(fd, fm, atol=1e-5)
