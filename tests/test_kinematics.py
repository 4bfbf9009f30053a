"""The PUMA-on-track model against the paper's closed-form kinematics (eq 51-52)."""

import numpy as np
import pinocchio as pin
import pytest

from dlcc.errors import InputError
from dlcc.kinematics import augmented_jacobian, set_joint
from dlcc.robot import load_robot
from dlcc.task import parse_task
from dlcc import solve

from conftest import PUMA, write_task

L = 0.5


def puma(z0, tmp_path=None):
    raw = {"xacro_args": {"shoulder_height": z0}, "payload_frame": "tool", "time": 2.4, "knots": 10,
           "joints": {"planned": ["track", "waist", "shoulder"],
                      "prescribed": {"elbow": {"start": -2.0, "goal": -1.8}}},
           "start": {"joints": {"track": 0.5, "waist": 0.0, "shoulder": 0.0}},
           "goal": {"joints": {"track": 1.0, "waist": 0.0, "shoulder": 0.0}}}
    return load_robot(PUMA, parse_task(raw))


def config(robot, xb, th0, th1, th2):
    q = pin.neutral(robot.model)
    for name, value in zip(("track", "waist", "shoulder", "elbow"), (xb, th0, th1, th2)):
        set_joint(robot, q, name, value)
    return q


def eq51_position(xb, th0, th1, th2, z0):
    s = np.sin(th1) + np.sin(th1 + th2)
    return np.array([xb + L * np.cos(th0) * s, L * np.sin(th0) * s, z0 + L * (np.cos(th1) + np.cos(th1 + th2))])


def eq51_jacobian(xb, th0, th1, th2):
    """Rows x, y, z, beta; columns theta0, theta1, theta2, x_b (the paper's order)."""
    s, c, s12, c12 = np.sin(th1) + np.sin(th1 + th2), np.cos(th1) + np.cos(th1 + th2), np.sin(th1 + th2), np.cos(th1 + th2)
    return np.array([
        [-L * np.sin(th0) * s, L * np.cos(th0) * c, L * np.cos(th0) * c12, 1.0],
        [L * np.cos(th0) * s, L * np.sin(th0) * c, L * np.sin(th0) * c12, 0.0],
        [0.0, -L * s, -L * s12, 0.0],
        [0.0, 0.0, 1.0, 0.0]])


@pytest.mark.parametrize("z0", [0.0, 0.4])
def test_forward_kinematics_equals_eq51(z0):
    """The payload frame sits where eq 51 puts it at random configurations, to 1e-9 m."""
    robot = puma(z0)
    data = robot.model.createData()
    rng = np.random.default_rng(7)
    for _ in range(50):
        xb, th0, th1, th2 = rng.uniform(0, 2), *rng.uniform(-np.pi, np.pi, 3)
        pin.framesForwardKinematics(robot.model, data, config(robot, xb, th0, th1, th2))
        assert np.allclose(data.oMf[robot.payload_frame_id].translation, eq51_position(xb, th0, th1, th2, z0),
                           atol=1e-9)


def test_augmented_jacobian_equals_eq51():
    """J_a of the model is eq 51's matrix (columns reordered), and det(J_a) is eq 52 times l^2."""
    robot = puma(0.4)
    rng = np.random.default_rng(3)
    cols = [robot.v_index(n) for n in ("waist", "shoulder", "elbow", "track")]
    ratios = []
    for _ in range(50):
        xb, th0, th1, th2 = rng.uniform(0, 2), *rng.uniform(-np.pi, np.pi, 3)
        Ja = augmented_jacobian(robot, config(robot, xb, th0, th1, th2), ["x", "y", "z"])
        assert np.allclose(Ja[:, cols], eq51_jacobian(xb, th0, th1, th2), atol=1e-9)
        eq52 = np.cos(th0) * (np.sin(th1) + np.sin(th1 + th2)) ** 2
        ratios.append(np.linalg.det(eq51_jacobian(xb, th0, th1, th2)) / eq52)
        assert np.isclose(abs(np.linalg.det(Ja)), abs(np.linalg.det(eq51_jacobian(xb, th0, th1, th2))), atol=1e-9)
    assert np.allclose(np.abs(ratios), L**2, rtol=1e-9)  # the constant of eq 52 is l^2


def test_singular_endpoint_is_refused(tmp_path, feasible_task):
    """A goal straight above the shoulder (sin th1 + sin(th1+th2) = 0, eq 52) is refused by name."""
    reach = L * np.sqrt(2 + 2 * np.cos(2 * np.pi / 5 - np.pi))
    feasible_task["goal"] = {"position": [1.3, 0.0, float(reach)], "guess": {"track": 1.3, "waist": 0.3, "shoulder": 0.9}}
    with pytest.raises(InputError, match="singular"):
        solve(PUMA, write_task(tmp_path, feasible_task), log=None)


def test_unreachable_endpoint_is_refused(tmp_path, feasible_task):
    """A goal farther from the shoulder than the folded arm reaches is refused with the distance."""
    feasible_task["goal"]["position"] = [1.3, 0.9, 0.3]
    with pytest.raises(InputError, match=r"goal position \(x = 1.3, y = 0.9, z = 0.3 m\) is not reachable with "
                                         r"the prescribed joints elbow at -1.885: the closest the payload frame "
                                         r"came is [0-9.]+ m away\. Move the point, or give"):
        solve(PUMA, write_task(tmp_path, feasible_task), log=None)
