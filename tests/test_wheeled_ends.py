"""Cartesian ends on a differential drive: the end configuration, base pose included, left to the
optimizer; the base still rolls, and the payload frame ends on its goal."""

import numpy as np
import pinocchio as pin
import pytest

from conftest import MODELS, write_task

from dlcc import solve
from dlcc.base import phase_spans, turn_drive_turn
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task

def _pitching_link(link, joint, parent, origin, mass, com_x, ixx, iyy, effort) -> str:
    """A link on a revolute joint about -y (pitching in the x-z plane), its centre of mass on x."""
    return f"""
  <link name="{link}">
    <inertial><origin xyz="{com_x} 0 0"/><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{iyy}"/></inertial>
  </link>
  <joint name="{joint}" type="revolute">
    <parent link="{parent}"/><child link="{link}"/><origin xyz="{origin}"/><axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="{effort}" velocity="3"/>
  </joint>"""


# A two-link arm pitching in the cart's x-z plane on the deck of diff_cart.urdf.
ARM = (_pitching_link("upper", "shoulder", "deck", "0 0 0.05", 2.0, 0.2, 0.002, 0.03, 40)
       + _pitching_link("fore", "elbow", "upper", "0.4 0 0", 1.0, 0.15, 0.001, 0.01, 20) + """
  <link name="tool"/>
  <joint name="tool_fixed" type="fixed">
    <parent link="fore"/><child link="tool"/><origin xyz="0.3 0 0"/>
  </joint>
</robot>""")
GOAL = [1.2, 0.0, 0.5]


def cart_arm(tmp_path):
    path = tmp_path / "diff_cart_arm.urdf"
    path.write_text((MODELS / "diff_cart.urdf").read_text().replace("</robot>", ARM))
    return path


def cart_arm_task(goal=None, knots=20):
    wheels = {w: {"K1": 5.0, "K2": 0.0} for w in ("wheel_right_joint", "wheel_left_joint")}
    return {"payload_frame": "tool", "time": 2.0, "knots": knots, "base": {"kind": "diff_drive"},
            "joints": {"planned": ["shoulder", "elbow"]}, "actuators": wheels,
            "start": {"joints": {"base_x": 0.0, "base_y": 0.0, "base_yaw": 0.0, "shoulder": 0.5, "elbow": -1.0}},
            "goal": goal or {"position": GOAL, "guess": {"base_x": 0.8, "base_y": 0.0, "base_yaw": 0.0,
                                                         "shoulder": 0.5, "elbow": -1.0}}}


def tool_position(urdf: str, x: float, y: float, yaw: float, shoulder: float, elbow: float) -> np.ndarray:
    """The tool's world position: Pinocchio on the bare URDF (root at the origin), then the base pose."""
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    q = pin.neutral(model)
    for name, value in (("shoulder", shoulder), ("elbow", elbow)):
        j = model.joints[model.getJointId(name)]
        if j.nq == 1:
            q[j.idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    p = data.oMf[model.getFrameId("tool")].translation
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([x + c * p[0] - s * p[1], y + s * p[0] + c * p[1], p[2]])


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheeled_ends")
    model = cart_arm(tmp)
    return model, solve(str(model), write_task(tmp, cart_arm_task()), log=None)


def test_short_phases_last_a_few_intervals():
    """A goal slightly aside asks for a small first turn: it lasts at least ``least``, not a sliver of
    an interval, and the base still rolls (no lateral velocity)."""
    spans = phase_spans([0.13, 1.34, 0.6], 6.0, 0.9)
    assert spans[0] == pytest.approx(0.9) and spans.sum() == pytest.approx(6.0)
    assert spans[2] / spans[1] == pytest.approx(0.6 / 1.34)
    assert phase_spans([0.0, 1.0, 0.01], 2.0, 0.3)[0] == 0.0
    t = np.linspace(0, 6, 21)
    Q, V, _ = turn_drive_turn(t, 6.0, (0, 0, 0), (1.8, -0.15, 1.69), 0.4, least=0.9)
    assert np.abs(-np.sin(Q[:, 2]) * V[:, 0] + np.cos(Q[:, 2]) * V[:, 1]).max() < 1e-12
    assert np.allclose(Q[-1], (1.8, -0.15, 1.69)) and np.abs(Q[:4, 2]).max() > 0.05  # the turn spans knots


def test_fixed_start_bounds_a_free_goal(tmp_path):
    """With the start fixed and the goal free, the start's static capacity still bounds the payload
    (section 4's final constraint), and the goal's IK stops once it holds as much."""
    from dlcc.optimize import make_method

    task = parse_task(cart_arm_task())
    robot = load_robot(cart_arm(tmp_path), task)
    problem = resolve(robot, task)
    assert problem.targets["start"] is None and problem.targets["goal"] is not None
    assert problem.capacity["goal"].kg >= problem.capacity["start"].kg
    assert make_method(problem, "qp").capacity == pytest.approx(problem.capacity["start"].kg)
    guess = quintic_guess(problem)
    assert np.abs(robot.drive.slip(guess.trajectory.Q[:, :3], guess.trajectory.V[:, :3])).max() < 1e-12


def test_cartesian_goal_on_a_diff_drive(solved):
    """The free goal converges and verifies: no slip, the payload frame on the goal within 1 mm by
    Pinocchio's forward kinematics at the last knot, the payload within the start's statics."""
    model, result = solved
    assert result.converged and result.verified, result.message
    v = result.verification
    assert v["slip_velocity"]["max_m_s"] < 1e-6 and v["rolling_error"]["max_m_s"] < 1e-6
    tr = result.trajectory
    end = tool_position(model.read_text(), *(tr[f"q_{n}"][-1] for n in ("base_x", "base_y", "base_yaw",
                                                                        "shoulder", "elbow")))
    assert np.linalg.norm(end - GOAL) < 1e-3
    assert np.linalg.norm([tr["payload_x"][-1] - GOAL[0], tr["payload_y"][-1] - GOAL[1],
                           tr["payload_z"][-1] - GOAL[2]]) < 1e-3
    assert tr["q_base_x"][-1] > 0.5  # the base drove there
    assert 0.0 < result.payload_kg <= result.static_capacity_kg["start"] + 1e-6


def test_long_intervals_on_a_moving_base_are_refused(tmp_path):
    """TIAGo at 20 knots in 6 s (h*rate about 4.4 for its wrist) diverges whatever its ends: the solve
    refuses it up front and names the knots to use."""
    import yaml

    from conftest import ROOT
    from dlcc.errors import InputError

    task = yaml.safe_load((ROOT / "tasks" / "tiago_table_shelf.yaml").read_text())
    guess = {**task["goal"]["joints"]}
    task.update(knots=20, goal={"position": [2.0, 0.6, 0.9], "guess": guess})
    with pytest.raises(InputError, match=r"knots: 20 intervals .* Use knots: \d+ or more"):
        solve("example-robot-data/robots/tiago_description/robots/tiago_no_hand.urdf",
              write_task(tmp_path, task), log=None)
