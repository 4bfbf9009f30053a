"""Free end configurations: a Cartesian pose with redundant planned joints, the configuration the
optimizer's to choose. Checked against finite differences and a closed-form statics search."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from conftest import MODELS, write_task
from dlcc.errors import InputError
from dlcc.kinematics import PoseTarget, closest_miss, joint_values, pose_ik, set_joint, slide_on_pose
from dlcc.optimize import make_method
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.solve import solve
from dlcc.task import Orientation, parse_task

ROOT = MODELS.parent.parent
RAIL_ARM = MODELS / "rail_arm.urdf"
G = 9.81


def rail_arm_task(**changes) -> dict:
    """The rail arm carries a load 0.1 m down at x = 0.9 m, its rail free (one redundant joint)."""
    guess = {"rail": 1.2, "shoulder": 2.78, "elbow": 2.24}
    task = {"payload_frame": "tool", "time": 3.0, "knots": 30,
            "joints": {"planned": ["rail", "shoulder", "elbow"]},
            "start": {"position": {"x": 0.9, "z": 0.6}, "guess": guess},
            "goal": {"position": {"x": 0.9, "z": 0.5}, "guess": guess}}
    task.update(changes)
    return task


def strongest_by_geometry(x: float, z: float, branch: int) -> float:
    """The largest payload the rail arm holds at rest with its tool at (x, z), over every rail
    position, from the link geometry alone (no Pinocchio): gravity torques are weights times
    horizontal lever arms, the elbow where circles of the two link lengths meet."""
    L, H, masses, K1 = 0.5, 0.3, (2.0, 1.0), {"shoulder": 60.0, "elbow": 25.0}
    s = np.linspace(0.0, 1.5, 200001)
    d = np.stack([x - s, np.full_like(s, z - H)], 1)
    D = np.linalg.norm(d, axis=1)
    h = np.sqrt(np.maximum(L**2 - (D / 2) ** 2, 0.0))
    perp = np.stack([-d[:, 1], d[:, 0]], 1) / D[:, None]
    shoulder_x = s
    elbow_x = shoulder_x + d[:, 0] / 2 + branch * h * perp[:, 0]
    c1, c2 = (shoulder_x + elbow_x) / 2, (elbow_x + x) / 2
    joints = {"shoulder": (G * (masses[0] * (c1 - shoulder_x) + masses[1] * (c2 - shoulder_x)), G * (x - shoulder_x)),
              "elbow": (G * masses[1] * (c2 - elbow_x), G * (x - elbow_x))}
    cap = np.full_like(s, np.inf)
    for name, (a, b) in joints.items():
        with np.errstate(divide="ignore"):  # a lever of zero: that joint bounds nothing
            cap = np.minimum(cap, np.where(np.abs(a) > K1[name], -np.inf, (K1[name] - np.sign(b) * a) / np.abs(b)))
    cap[D > 2 * L] = -np.inf
    return float(cap.max())


def test_pose_jacobian_matches_finite_differences():
    """The residual's Jacobian (position, rotation log, axis kept) against central differences."""
    task = parse_task(yaml_of(ROOT / "tasks" / "panda_rail.yaml"))
    robot = load_robot(ROOT / "models" / "panda_rail.urdf", task)
    rng = np.random.default_rng(3)
    targets = [PoseTarget({"x": 1.0, "y": 0.1, "z": 0.5}, Orientation(rpy=(2.9, 0.2, -0.4))),
               PoseTarget({"x": 1.0, "z": 0.5}, Orientation(axis="z", along=(0.0, 0.0, -1.0))),
               PoseTarget({"y": 0.3}, None)]
    pin.seed(3)
    q = pin.randomConfiguration(robot.model)
    # log3 is singular at a half turn, where differences and Jlog3 both lose their digits
    while np.linalg.norm(targets[0].residual_and_jacobian(robot, q)[0][3:]) > 3.0:
        q = pin.randomConfiguration(robot.model)
    for target in targets:
        r, J = target.residual_and_jacobian(robot, q)
        assert J.shape == (target.rows, robot.model.nv)
        eps = 1e-6
        for k in rng.choice(robot.model.nv, 4, replace=False):
            dq = np.zeros(robot.model.nv)
            dq[k] = eps
            plus = target.residual_and_jacobian(robot, pin.integrate(robot.model, q, dq))[0]
            minus = target.residual_and_jacobian(robot, pin.integrate(robot.model, q, -dq))[0]
            np.testing.assert_allclose((plus - minus) / (2 * eps), J[:, k], atol=1e-6)


def test_a_pose_that_keeps_the_tool_axis_slides_its_free_turn_back_to_the_guess():
    """The Panda's last joint turns its hand about the tool axis, so a pose that keeps only that
    axis leaves it free: from the guess with the last joint turned 2.5 rad, sliding along the pose
    towards the guess brings it back, and forward kinematics (Pinocchio, independent of the
    residual) still puts the tool at the same point with the same axis."""
    raw = yaml_of(ROOT / "tasks" / "panda_rail.yaml")
    robot = load_robot(ROOT / "models" / "panda_rail.urdf", parse_task(raw))
    guess = pin.neutral(robot.model)
    for name, value in raw["start"]["guess"].items():
        set_joint(robot, guess, name, value)
    turned = guess.copy()
    set_joint(robot, turned, "panda_joint7", float(joint_values(robot, guess, "panda_joint7")) - 2.5)
    frame = robot.payload_frame_id

    def tool(q):
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        pose = data.oMf[frame]
        return pose.translation.copy(), pose.rotation[:, 2].copy()

    point, axis = tool(turned)
    target = PoseTarget(dict(zip("xyz", point)), Orientation(axis="z", along=tuple(axis)))
    slid = slide_on_pose(robot, turned, target, guess)
    assert float(joint_values(robot, slid, "panda_joint7")) == pytest.approx(
        float(joint_values(robot, guess, "panda_joint7")), abs=1e-3)
    np.testing.assert_allclose(pin.difference(robot.model, guess, slid)[robot.vp], 0.0, atol=1e-3)
    p, a = tool(slid)
    np.testing.assert_allclose(p, point, atol=1e-9)
    np.testing.assert_allclose(a, axis, atol=1e-9)


def yaml_of(path):
    import yaml

    return yaml.safe_load(path.read_text())


def test_free_ends_take_the_strongest_configuration(tmp_path):
    """Statics decide (3 s for 0.1 m): the payload is the largest any rail position can hold at the
    start, from the geometry alone; the chosen ends sit on their poses and the result verifies."""
    truth = min(strongest_by_geometry(0.9, 0.6, 1), strongest_by_geometry(0.9, 0.5, 1))
    result = solve(RAIL_ARM, write_task(tmp_path, rail_arm_task()), log=None)
    assert result.status == "converged" and result.verified
    assert result.payload_kg == pytest.approx(truth, rel=2e-3)
    problem = result.problem
    assert problem["free_ends"] == ["start", "goal"]
    tr = result.trajectory
    for k, (x, z) in ((0, (0.9, 0.6)), (-1, (0.9, 0.5))):
        assert abs(tr["payload_x"][k] - x) < 1e-6 and abs(tr["payload_z"][k] - z) < 1e-6
        assert problem["q_start" if k == 0 else "q_goal"]["rail"] == pytest.approx(tr["q_rail"][k])


def test_holding_rows_move_an_end_to_its_strongest_configuration(tmp_path):
    """From the plain IK solution (not the strongest one) the iteration itself moves the free start
    along the rail until it holds what the geometry says."""
    task = parse_task(rail_arm_task())
    robot = load_robot(RAIL_ARM, task)
    problem = resolve(robot, task)
    q0 = problem.q_start.copy()
    q0[:] = [1.0, 2.78, 2.24]  # the IK lands at rail 1.17, where the arm holds 11.7 kg
    problem.q_start, miss = pose_ik(robot, q0, problem.targets["start"])
    assert miss < 1e-9
    guess = quintic_guess(problem)
    method = make_method(problem, "qp")
    outcome = method.run(guess.trajectory, log=None)
    truth = min(strongest_by_geometry(0.9, 0.6, 1), strongest_by_geometry(0.9, 0.5, 1))
    assert guess.payload < 0.75 * truth
    assert outcome.feasible and outcome.trajectory.mass == pytest.approx(truth, rel=5e-3)


def test_free_ends_carry_at_least_the_fixed_ones(tmp_path):
    """When the dynamics decide (0.5 m in 0.5 s), ends left free carry at least as much as the same
    ends held at the guess's configurations, which the free problem also admits."""
    moved = {"time": 0.5, "goal": {"position": {"x": 0.4, "z": 0.6}, "guess": {"rail": 0.7, "shoulder": 2.78,
                                                                                "elbow": 2.24}}}
    free = solve(RAIL_ARM, write_task(tmp_path, rail_arm_task(**moved), "free.yaml"), log=None)
    task = parse_task(rail_arm_task(**moved))
    problem = resolve(load_robot(RAIL_ARM, task), task)
    values = lambda q: {"rail": float(q[0]), "shoulder": float(q[1]), "elbow": float(q[2])}
    fixed_task = rail_arm_task(time=0.5, start={"joints": values(problem.q_start)},
                               goal={"joints": values(problem.q_goal)})
    fixed = solve(RAIL_ARM, write_task(tmp_path, fixed_task, "fixed.yaml"), log=None)
    assert fixed.payload_kg > 1.0
    assert free.payload_kg >= fixed.payload_kg - 1e-3
    assert free.payload_kg < free.static_capacity_kg["start"] - 0.1  # the dynamics decide


def beyond_reach(x: float, z: float, rail=(0.0, 1.5)) -> float:
    """How far the rail arm's tool stays from (x, z) at best: the shoulder rides at z = 0.3 m over the
    rail's range and the arm reaches 1 m around it, so the distance to that segment less 1 m."""
    return float(np.hypot(x - np.clip(x, *rail), z - 0.3) - 1.0)


def test_closest_miss_is_the_distance_beyond_reach():
    """Descending from eight random configurations (a free end's IK restarts give it theirs), the closest
    miss of points out of reach on the rail's side is the closed form to 1e-7 m (the arm's limits do not
    bind there, the rail's do)."""
    robot = load_robot(RAIL_ARM, parse_task(rail_arm_task()))
    rng = np.random.default_rng(4)
    for x, z in rng.uniform([0.0, -2.0], [4.0, 3.0], (40, 2)):
        truth = beyond_reach(x, z)
        if truth < 0.05:
            continue
        starts = rng.uniform([0.0, -3.0, -3.0], [1.5, 3.0, 3.0], (8, 3))
        miss, nearest = closest_miss(robot, starts, PoseTarget({"x": x, "z": z}, None))
        assert miss == pytest.approx(truth, abs=1e-7)
        assert PoseTarget({"x": x, "z": z}, None).distance(robot, nearest) == pytest.approx((miss, 0.0), abs=1e-12)


@pytest.mark.parametrize("orientation", ["rotation", "axis"])
def test_a_pose_distance_is_metres_and_an_angle(orientation):
    """The distance of a pose from the tool's: the offset's length in metres, and the angle in radians of
    the rotation left (0.7 rad about y), or between the kept z axis and a direction 0.5 rad off it."""
    robot = load_robot(RAIL_ARM, parse_task(rail_arm_task()))
    q = pin.neutral(robot.model)
    for n, v in {"rail": 0.4, "shoulder": 0.9, "elbow": -0.6}.items():
        set_joint(robot, q, n, v)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    pose = data.oMf[robot.payload_frame_id]
    p = pose.translation + [0.3, 0.0, -0.4]
    if orientation == "rotation":
        turned, angle = pose.rotation @ pin.utils.rotate("y", 0.7), 0.7
        target = Orientation(rpy=tuple(pin.rpy.matrixToRpy(turned)))
    else:
        u = pose.rotation[:, 2]
        side = np.cross(u, [0.0, 1.0, 0.0] if abs(u[1]) < 0.9 else [1.0, 0.0, 0.0])
        along, angle = pin.exp3(0.5 * side / np.linalg.norm(side)) @ u, 0.5
        target = Orientation(axis="z", along=tuple(along))
    pose_target = PoseTarget(dict(zip("xyz", p)), target)
    assert pose_target.distance(robot, q) == pytest.approx((0.5, angle), abs=1e-9)


@pytest.mark.parametrize("goal, truth", [
    ({"position": {"x": 2.5, "z": 1.3}}, beyond_reach(2.5, 1.3)),  # the IK's last iterate: 0.943 m
    ({"position": {"x": 2.0, "z": 1.3}, "joints": {"rail": 0.2}}, beyond_reach(2.0, 1.3, (0.2, 0.2)))])
def test_an_unreachable_end_names_its_closest_distance(goal, truth):
    """A goal beyond the arm's reach, the rail free (a free end) or held: the error names how far the
    tool stays at best, |p - c| - 1 m (0.414 and 1.06 m), not where the IK stopped."""
    task = parse_task(rail_arm_task(goal=goal))
    with pytest.raises(InputError, match="not reachable") as error:
        resolve(load_robot(RAIL_ARM, task), task)
    assert f"came is {truth:.3g} m away" in str(error.value), (truth, str(error.value))


@pytest.mark.parametrize("model, task", [("panda_rail.urdf", "panda_rail.yaml"),
                                         ("ur5_track.urdf.xacro", "ur5_track.yaml")])
def test_shipped_arms_with_every_joint_planned_verify(tmp_path, model, task):
    """The shipped 7-axis Panda and the UR5 on their rails, every joint planned, Cartesian ends:
    converged and verified (refined if need be), every joint within 0.5% of its torque-speed line
    at the knots (from trajectory.csv) and between them (the verification), the ends on their poses."""
    import json

    from dlcc.cli import main
    from dlcc.result import read_table

    out = tmp_path / "out"
    code = main(["solve", str(ROOT / "models" / model), str(ROOT / "tasks" / task), "--out", str(out),
                 "--quiet", "--no-plots", "--no-html"])
    result = json.loads((out / "result.json").read_text())
    assert code == 0 and result["status"] == "converged" and result["verified"], result["message"]
    assert result["payload_kg"] > 5.0
    # eq 49 on the payload ends the slide of free ends along their redundancy (ur5_track: 43, was 131)
    assert len(result["iterations"]) <= 80, result["message"]
    table = read_table(out / "trajectory.csv")
    joints = result["problem"]["planned"]
    assert len(joints) >= 7 and not result["problem"]["prescribed"]
    for j in joints:
        tau, lo, hi = (np.asarray(table[f"{k}_{j}"]) for k in ("tau", "tau_min", "tau_max"))
        K1 = result["problem"]["actuators"][j]["K1"]
        assert np.all(tau <= hi + 5e-3 * K1) and np.all(tau >= lo - 5e-3 * K1), j
    assert result["verification"]["torque_violation"]["percent_of_K1"] <= 0.5
    spec = yaml_of(ROOT / "tasks" / task)
    parsed = parse_task(spec)
    robot = load_robot(ROOT / "models" / model, parsed)
    data = robot.model.createData()
    for where in ("start", "goal"):
        q = pin.neutral(robot.model)
        for j, v in result["problem"][f"q_{where}"].items():
            q[robot.q_index(j)] = v
        pin.framesForwardKinematics(robot.model, data, q)
        pose = data.oMf[robot.payload_frame_id]
        np.testing.assert_allclose(pose.translation, spec[where]["position"], atol=1e-4)
        orientation = getattr(parsed, where).orientation
        if orientation and orientation.rpy:
            np.testing.assert_allclose(pose.rotation, pin.rpy.rpyToMatrix(*orientation.rpy), atol=1e-4)
        elif orientation:
            np.testing.assert_allclose(pose.rotation[:, "xyz".index(orientation.axis)], orientation.along, atol=1e-4)


RAIL_CARRIAGE = """
  <link name="carriage"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="30"/>
    <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial></link>
  <joint name="rail" type="prismatic"><parent link="world"/><child link="carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="3" effort="600" velocity="1"/></joint>
</robot>"""


def test_a_stock_ur10_on_a_rail_with_tool_down_ends_verifies(tmp_path):
    """example-robot-data's UR10, its base on a 3 m rail, carries a load with the tool pointing down
    from (0.6, 0.3, 0.4) to (2.0, -0.3, 0.6) m in 2.1 s. The start is out of reach near its guess,
    so the IK restarts; the tool's free turn about its axis stays near the guess's instead of the
    restart's, the motion verifies, and the goal's statics decide the payload."""
    from dlcc.packages import example_robot_data_share

    share = example_robot_data_share()
    assert share is not None, "example-robot-data is a dependency of dlcc; reinstall it (pip install -e .)"
    urdf = (share / "example-robot-data/robots/ur_description/urdf/ur10_robot.urdf").read_text()
    stock = '<joint name="world_joint" type="fixed">\n    <parent link="world"/>'
    assert stock in urdf  # the stock file welds base_link to world: a carriage on the rail goes between
    urdf = urdf.replace(stock, '<joint name="world_joint" type="fixed">\n    <parent link="carriage"/>')
    model = tmp_path / "ur10_rail.urdf"
    model.write_text(urdf.replace("</robot>", RAIL_CARRIAGE))
    arm = {"shoulder_pan_joint": 0.3, "shoulder_lift_joint": -1.2, "elbow_joint": 1.6, "wrist_1_joint": -1.9,
           "wrist_2_joint": -1.57, "wrist_3_joint": 0.0}
    down = {"axis": "z", "along": [0, 0, -1]}
    task = parse_task({"payload_frame": "tool0", "time": 2.1, "knots": 30,
                       "joints": {"planned": ["rail", *arm]},
                       "start": {"position": [0.6, 0.3, 0.4], "orientation": down, "guess": {"rail": 0.2, **arm}},
                       "goal": {"position": [2.0, -0.3, 0.6], "orientation": down,
                                "guess": {"rail": 1.6, **arm, "shoulder_pan_joint": -0.3}}})
    result = solve(str(model), task, log=None)
    assert result.converged and result.verified, result.failed_checks
    assert result.payload_kg == pytest.approx(min(result.static_capacity_kg.values()), rel=1e-6)
    wrist = np.asarray(result.trajectory["q_wrist_3_joint"])
    assert abs(wrist[0]) < 1.0 and abs(wrist[-1]) < 1.0  # the guess's turn, not a restart's 4.8 rad
