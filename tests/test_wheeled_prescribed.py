"""Prescribed arm joints on a differential drive: the KKT dynamics restricted to the planned
joints, the prescribed accelerations given."""

import numpy as np
import pytest

from conftest import write_task
from test_wheeled_ends import cart_arm, cart_arm_task

from dlcc import solve
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task

ELBOW = {"start": -1.0, "goal": 0.0, "profile": "quintic"}
T = 1.2  # [s]: the elbow's swing needs its torque, so the dynamics decide the payload


def prescribed_task(knots=20):
    task = cart_arm_task(goal={"joints": {"base_x": 0.8, "base_y": 0.0, "base_yaw": 0.0, "shoulder": 0.5}},
                         knots=knots)
    task["joints"], task["time"] = {"planned": ["shoulder"], "prescribed": {"elbow": ELBOW}}, T
    del task["start"]["joints"]["elbow"]
    return task


def problem_of(path, raw):
    task = parse_task(raw)
    return resolve(load_robot(path, task), task)


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    return cart_arm(tmp_path_factory.mktemp("wheeled_prescribed"))


def test_jacobians_match_finite_differences(model):
    """f's Jacobians on the planned state, torques and payload, and the prescribed elbow's torque
    Jacobians, match central differences to 1e-6 relative."""
    dyn = problem_of(model, prescribed_task()).dynamics
    vp, vr = dyn.vp, dyn.vr
    assert list(vp) == [0, 1, 2, 3] and list(vr) == [4]
    rng = np.random.default_rng(5)
    N, n = 3, len(vp)
    Q, V, U = rng.normal(size=(N, 5)), rng.normal(size=(N, 5)), rng.normal(size=(N, n))
    A_r = rng.normal(size=(N, 1))
    m, eps = 1.5, 1e-6
    f, fq, fv, fu, fm = dyn.linearize(Q, V, U, A_r, m)
    _, Tq, Tv, Tu, Tm = dyn.torque_linearize(Q, V, U, A_r, m, vr)
    assert np.allclose(f, dyn.accelerations(Q, V, U, A_r, m), rtol=0, atol=1e-12)
    both = lambda Qa, Va, Ua, ma=m: np.hstack([dyn.accelerations(Qa, Va, Ua, A_r, ma),
                                               dyn.torque_linearize(Qa, Va, Ua, A_r, ma, vr)[0]])

    def close(num, ana):
        assert np.abs(num - ana).max() <= 1e-6 * max(1.0, np.abs(ana).max())

    for k in range(n):
        e = np.zeros(5)
        e[vp[k]] = eps
        u = np.zeros(n)
        u[k] = eps
        close((both(Q + e, V, U) - both(Q - e, V, U)) / (2 * eps), np.hstack([fq[:, :, k], Tq[:, :, k]]))
        close((both(Q, V + e, U) - both(Q, V - e, U)) / (2 * eps), np.hstack([fv[:, :, k], Tv[:, :, k]]))
        close((both(Q, V, U + u) - both(Q, V, U - u)) / (2 * eps), np.hstack([fu[:, :, k], Tu[:, :, k]]))
    close((both(Q, V, U, m + eps) - both(Q, V, U, m - eps)) / (2 * eps), np.hstack([fm, Tm]))


def test_prescribed_motion_of_a_planned_one_gives_its_accelerations(model):
    """The elbow prescribed on the accelerations the all-planned dynamics give it: the other joints'
    accelerations, the multiplier and the elbow's torque are the all-planned ones (1e-9)."""
    planned = problem_of(model, cart_arm_task(goal={"joints": {"base_x": 0.8, "base_y": 0.0, "base_yaw": 0.0,
                                                                "shoulder": 0.5, "elbow": -0.5}}))
    prescribed = problem_of(model, prescribed_task())
    full, dyn = planned.dynamics, prescribed.dynamics
    traj = quintic_guess(planned).trajectory  # a planned motion, its torques at every knot
    Q, V, U, m = traj.Q, traj.V, traj.tau, 2.0
    a = full.accelerations(Q, V, U, None, m)
    keep = [0, 1, 2, 3]
    a_r = dyn.accelerations(Q, V, U[:, keep], a[:, 4:], m)
    assert np.abs(a_r - a[:, keep]).max() < 1e-9 * max(1.0, np.abs(a).max())
    assert np.allclose(dyn.lateral_force(Q, V, U[:, keep], a[:, 4:], m), full.lateral_force(Q, V, U, None, m),
                       rtol=1e-9, atol=1e-9)
    tau = dyn.torque_linearize(Q, V, U[:, keep], a[:, 4:], m, dyn.vr)[0]
    assert np.allclose(tau[:, 0], U[:, 4], rtol=1e-9, atol=1e-9)


def test_prescribed_elbow_on_a_cart_solves_and_verifies(model, tmp_path):
    """One arm joint prescribed: the solve converges and verifies without slip, the elbow's line
    decides the payload, and trajectory.csv has the elbow on its profile."""
    result = solve(str(model), write_task(tmp_path, prescribed_task()), log=None)
    assert result.converged and result.verified, result.message
    assert result.verification["slip_velocity"]["max_m_s"] < 1e-6
    assert result.payload_kg == pytest.approx(3.96, abs=0.01)  # the README's
    assert result.payload_kg < min(result.static_capacity_kg.values()) - 0.5
    tr = result.trajectory
    K1, K2 = 20.0, 20.0 / 3.0  # the URDF's effort and velocity
    line = np.abs(np.asarray(tr["tau_elbow"]) + K2 * np.asarray(tr["qd_elbow"])) / K1
    assert 0.99 < line.max() < 1.005
    s = np.asarray(tr["time"]) / T
    profile = ELBOW["start"] + (ELBOW["goal"] - ELBOW["start"]) * (10 * s**3 - 15 * s**4 + 6 * s**5)
    assert np.allclose(tr["q_elbow"], profile, atol=1e-12)
    assert abs(tr["q_base_x"][-1] - 0.8) < 1e-6
