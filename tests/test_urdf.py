"""Stock URDFs load as they are: world links, shared names, continuous joints, held values."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from dlcc.cli import main
from dlcc.packages import example_robot_data_share
from dlcc.robot import load_robot
from dlcc.task import parse_task

from conftest import ROOT, write_task

INERTIA = '<inertial><mass value="{m}"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>' \
          '</inertial>'
PANDA = ROOT / "models" / "panda_rail.urdf"
PANDA_TASK = Path(__file__).resolve().parent / "tasks" / "panda_rail_joints.yaml"


def link(name, mass=1.0):
    return f'<link name="{name}">{INERTIA.format(m=mass)}</link>'


def joint(name, kind, parent, child, xyz="0 0 0", axis="0 0 1", limit='lower="-1" upper="1"'):
    body = f'<parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}"/>'
    if kind != "fixed":
        body += f'<axis xyz="{axis}"/><limit {limit} effort="100" velocity="2"/>'
    return f'<joint name="{name}" type="{kind}">{body}</joint>'


def write_urdf(tmp_path, *parts, name="robot.urdf"):
    path = Path(tmp_path) / name
    path.write_text('<robot name="r">' + "".join(parts) + "</robot>")
    return path


def task(payload_frame, planned, start, goal, **extra):
    return parse_task({"payload_frame": payload_frame, "time": 1.0, "knots": 10,
                       "joints": {"planned": planned, **extra}, "start": {"joints": start},
                       "goal": {"joints": goal}})


def run(tmp_path, capsys, model, task_path):
    out = tmp_path / "out"
    code = main(["solve", str(model), str(task_path), "--out", str(out), "--quiet", "--no-plots", "--no-html"])
    return code, capsys.readouterr(), out


# An arm: base on the world, a slide along x and a revolute shoulder about y, a 0.5 m link.
ARM = [link("base"), joint("slide", "prismatic", "base", "cart", axis="1 0 0", limit='lower="0" upper="2"'),
       link("cart", 5.0), joint("shoulder", "revolute", "cart", "upper", axis="0 1 0", limit='lower="-2" upper="2"'),
       link("upper", 2.0), joint("tip_fixed", "fixed", "upper", "tip", xyz="0.5 0 0"), link("tip", 0.0)]
ARM_TASK = ({"slide": 0.2, "shoulder": 0.1}, {"slide": 0.6, "shoulder": -0.1})


def test_declared_world_link_is_the_universe(tmp_path):
    """A declared world root link is welded: it stays at the origin and adds no joint."""
    path = write_urdf(tmp_path, '<link name="world"/>', joint("world_joint", "fixed", "world", "base",
                                                               xyz="0 0 0.3"), *ARM)
    robot = load_robot(path, task("tip", ["slide", "shoulder"], *ARM_TASK))
    model = robot.model
    assert model.nq == 2 and robot.planned == ["slide", "shoulder"]
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    world = model.frames[model.getFrameId("world", pin.FrameType.BODY)]
    assert world.parentJoint == 0
    np.testing.assert_allclose(data.oMf[robot.payload_frame_id].translation, [0.5, 0, 0.3], atol=1e-12)


def test_undeclared_world_link_is_declared(tmp_path, capsys):
    """A joint hanging from a world no <link> declares loads (urdfdom alone refuses the file)."""
    path = write_urdf(tmp_path, joint("world_joint", "fixed", "world", "base", xyz="0 0 0.3"), *ARM)
    with pytest.raises(ValueError):
        pin.buildModelFromUrdf(str(path))  # what urdfdom makes of it
    robot = load_robot(path, task("tip", ["slide", "shoulder"], *ARM_TASK))
    assert robot.model.existFrame("world") and robot.model.nq == 2
    code, io, out = run(tmp_path, capsys, path, write_task(tmp_path, {
        "payload_frame": "tip", "time": 1.0, "knots": 10, "joints": {"planned": ["slide", "shoulder"]},
        "start": {"joints": ARM_TASK[0]}, "goal": {"joints": ARM_TASK[1]}}))
    assert code in (0, 1) and "Traceback" not in io.err, io.err  # 1: solved, not verified between knots
    assert "payload " in io.out and (out / "result.json").is_file()


def test_example_robot_data_ur10_solves(tmp_path, capsys):
    """example-robot-data's UR10 (its world link and world_joint included) solves as shipped."""
    ur10 = example_robot_data_share() / "example-robot-data/robots/ur_description/urdf/ur10_robot.urdf"
    t = {"payload_frame": "tool0", "time": 2.0, "knots": 10,
         "joints": {"planned": ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"]},
         "start": {"joints": {"shoulder_pan_joint": 0.0, "shoulder_lift_joint": -1.0, "elbow_joint": 1.0}},
         "goal": {"joints": {"shoulder_pan_joint": 1.0, "shoulder_lift_joint": -1.0, "elbow_joint": 1.0}}}
    code, io, out = run(tmp_path, capsys, ur10, write_task(tmp_path, t))
    assert code == 0, io.err
    assert "payload 20.66" in io.out


@pytest.mark.parametrize("fault, parts, needle", [
    ("two roots", [link("base"), link("stray"), *ARM[1:]], "2 root links (base, stray)"),
    ("undeclared link", [*ARM, joint("j2", "revolute", "tip", "hand")], 'child link "hand", which no <link>'),
    ("no child", [*ARM, '<joint name="j3" type="fixed"><parent link="tip"/></joint>'],
     'joint "j3" has no <child'),
    ("joint type", [*ARM, '<joint name="j4" type="rotational"><parent link="tip"/><child link="x"/></joint>',
                    link("x")], "The <joint> tag misses a 'type' attribute or value is not part of allowed"),
    ("no limit", [*ARM, ('<joint name="j5" type="revolute"><parent link="tip"/><child link="x"/>'
                         '<axis xyz="0 0 1"/></joint>'), link("x")], 'revolute joint "j5" has no <limit>'),
    ("no velocity", [*ARM, ('<joint name="j6" type="prismatic"><parent link="tip"/><child link="x"/>'
                            '<axis xyz="1 0 0"/><limit lower="0" upper="1" effort="10"/></joint>'), link("x")],
     'the <limit> of joint "j6" has no velocity attribute'),
])
def test_malformed_tree_names_the_fault(tmp_path, capsys, fault, parts, needle):
    """What urdfdom only prints on stderr is the message: which link or joint, and how to fix it."""
    path = write_urdf(tmp_path, *parts)
    t = write_task(tmp_path, {"payload_frame": "tip", "time": 1.0, "knots": 10,
                              "joints": {"planned": ["slide", "shoulder"]},
                              "start": {"joints": ARM_TASK[0]}, "goal": {"joints": ARM_TASK[1]}})
    code, io, out = run(tmp_path, capsys, path, t)
    assert code == 2 and needle in io.err, io.err
    assert io.err.startswith("dlcc: error:") and io.err.strip().count("\n") == 0 and "Traceback" not in io.err
    assert "model.cpp" not in io.err and not out.exists()


def test_joint_and_link_with_one_name(tmp_path, capsys):
    """A joint named like its child link: the payload frame by that name is the link."""
    parts = [link("base"), joint("slide", "prismatic", "base", "slide", axis="1 0 0", limit='lower="0" upper="2"'),
             link("slide", 5.0), joint("arm", "revolute", "slide", "arm", axis="0 1 0", limit='lower="-2" upper="2"'),
             link("arm", 2.0), joint("tip", "fixed", "arm", "tip", xyz="0.5 0 0"), link("tip", 0.0)]
    path = write_urdf(tmp_path, *parts)
    robot = load_robot(path, task("tip", ["slide", "arm"], {"slide": 0.2, "arm": 0.1}, {"slide": 0.6, "arm": 0}))
    assert robot.model.frames[robot.payload_frame_id].type == pin.FrameType.BODY
    t = write_task(tmp_path, {"payload_frame": "tip", "time": 1.0, "knots": 10,
                              "joints": {"planned": ["slide", "arm"]},
                              "start": {"joints": {"slide": 0.2, "arm": 0.1}},
                              "goal": {"joints": {"slide": 0.6, "arm": 0.0}}})
    code, io, out = run(tmp_path, capsys, path, t)
    assert code in (0, 1) and "Traceback" not in io.err, io.err
    assert "payload " in io.out and (out / "result.json").is_file()


@pytest.mark.parametrize("held", ["wrist", "slide"])
def test_a_joint_named_like_a_link_is_held_as_another_is(tmp_path, held):
    """A joint sharing its parent link's name (example-robot-data's SO-100: joint and link "gripper"),
    or any other joint, held at a value: the model is the one whose joint has a name of its own, with the
    names kept (Pinocchio's reduction alone refuses the shared name)."""
    def arm(name):
        return [link("base"), joint("slide", "prismatic", "base", "wrist", axis="1 0 0", limit='lower="0" upper="2"'),
                link("wrist", 5.0), joint(name, "revolute", "wrist", "hand", axis="0 1 0", limit='lower="-2" upper="2"'),
                link("hand", 2.0), joint("tip_fixed", "fixed", "hand", "tip", xyz="0.5 0 0.2"), link("tip", 0.0)]

    free = "slide" if held == "wrist" else "wrist"
    robots = []
    for name, where in (("wrist", "shared.urdf"), ("wrist_joint", "own.urdf")):
        path = write_urdf(tmp_path, *arm(name), name=where)
        planned = [free if free == "slide" else name]
        robots.append(load_robot(path, task("tip", planned, {planned[0]: 0.2}, {planned[0]: 0.6},
                                            locked={held if held == "slide" else name: 0.3})))
    shared, own = robots
    assert shared.planned == [free] and set(shared.locked) == {held}
    q = np.array([0.4])
    tips = []
    for robot in robots:
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        tips.append(data.oMf[robot.payload_frame_id].translation.copy())
        assert robot.model.frames[robot.payload_frame_id].name == "tip"
    np.testing.assert_allclose(tips[0], tips[1], atol=1e-12)
    np.testing.assert_allclose(pin.crba(shared.model, shared.model.createData(), q),
                               pin.crba(own.model, own.model.createData(), q), atol=1e-12)
    assert shared.model.existFrame("wrist") and (held != "wrist" or not shared.model.existJointName("wrist"))


def test_xacro_args_the_files_do_not_declare_are_refused(tmp_path):
    """xacro ignores an argument no <xacro:arg> declares: a misspelt one is refused with the arguments the
    file and the files it includes declare, and the closest of them; the included file's are accepted."""
    from dlcc import InputError
    from dlcc.robot import render_urdf

    xmlns = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "arm.xacro").write_text(
        f'<robot {xmlns}><xacro:arg name="arm_length" default="0.5"/>'
        + joint("tip_fixed", "fixed", "upper", "tip", xyz="$(arg arm_length) 0 0") + link("tip", 0.0) + "</robot>")
    main = tmp_path / "robot.urdf.xacro"
    main.write_text(f'<robot name="r" {xmlns}><xacro:arg name="cart_mass" default="5"/>'
                    + "".join(ARM[:2]) + link("cart", "$(arg cart_mass)") + "".join(ARM[3:5])
                    + '<xacro:include filename="parts/arm.xacro"/></robot>')
    urdf = render_urdf(main, {"arm_length": 0.7, "cart_mass": 6})
    assert 'xyz="0.7 0 0"' in urdf and 'value="6"' in urdf
    with pytest.raises(InputError) as refused:
        render_urdf(main, {"arm_lenght": 0.7})
    assert str(refused.value) == (
        'xacro_args: "arm_lenght" is not an argument of "robot.urdf.xacro" or the files it includes (its arguments: '
        'arm_length, cart_mass), so xacro would ignore it. Did you mean "arm_length"? Fix the name, or remove it '
        "from xacro_args.")


# A cart on a rail with a continuous wrist, a continuous turntable and a revolute elbow.
SPINNER = [link("base"), joint("slide", "prismatic", "base", "cart", axis="1 0 0", limit='lower="0" upper="2"'),
           link("cart", 5.0), joint("turn", "continuous", "cart", "table", axis="0 0 1"), link("table", 1.0),
           joint("elbow", "revolute", "table", "upper", axis="0 1 0", limit='lower="0.2" upper="1.5"'),
           link("upper", 2.0), joint("wrist", "continuous", "upper", "hand", xyz="0.5 0 0", axis="1 0 0"),
           link("hand", 0.5), joint("tip_fixed", "fixed", "hand", "tip", xyz="0 0.1 0"), link("tip", 0.0)]


def test_continuous_joint_locked_at_an_angle(tmp_path):
    """A continuous joint held at an angle is welded there (cos, sin), and its value is kept."""
    path = write_urdf(tmp_path, *SPINNER)
    t = task("tip", ["slide", "elbow"], {"slide": 0.2, "elbow": 0.5}, {"slide": 0.8, "elbow": 0.6},
             locked={"turn": np.pi / 2, "wrist": "pi/3"})
    robot = load_robot(path, t)
    assert robot.locked == {"turn": pytest.approx(np.pi / 2), "wrist": pytest.approx(np.pi / 3)}
    assert robot.model.nq == 2
    data = robot.model.createData()
    q = np.array([0.0, 0.0])
    pin.framesForwardKinematics(robot.model, data, q)
    # Turned +90 deg about z: the 0.5 m upper arm points along +y; the wrist's 60 deg turns the
    # tip's 0.1 m offset from +y towards +z, and the turntable maps +y to -x.
    np.testing.assert_allclose(data.oMf[robot.payload_frame_id].translation,
                               [-0.1 * np.cos(np.pi / 3), 0.5, 0.1 * np.sin(np.pi / 3)], atol=1e-12)


def test_continuous_joints_planned_and_prescribed(tmp_path, capsys):
    """A continuous joint planned and one prescribed: the motion goes from start to goal angle, the
    turn the short way round, through -pi (the table's angles do not wrap), and it verifies."""
    path = write_urdf(tmp_path, *SPINNER)
    t = {"payload_frame": "tip", "time": 3.0, "knots": 12,
         "joints": {"planned": ["slide", "turn", "elbow"], "prescribed": {"wrist": {"start": 0.0, "goal": 2.5}}},
         "start": {"joints": {"slide": 0.2, "turn": -0.5, "elbow": 0.5}},
         "goal": {"joints": {"slide": 0.8, "turn": 2.8, "elbow": 0.6}}}
    out = tmp_path / "out"
    code = main(["solve", str(path), str(write_task(tmp_path, t)), "--out", str(out), "--quiet", "--no-plots",
                 "--no-html"])
    assert code == 0, capsys.readouterr().err
    import csv

    rows = list(csv.DictReader((out / "trajectory.csv").open()))
    assert float(rows[0]["q_turn"]) == pytest.approx(-0.5, abs=1e-6)
    assert float(rows[-1]["q_turn"]) == pytest.approx(2.8 - 2 * np.pi, abs=1e-4)
    assert float(rows[-1]["q_wrist"]) == pytest.approx(2.5, abs=1e-9)


def test_a_continuous_joints_end_beyond_half_a_turn_is_noted_as_reached_the_short_way(tmp_path, capsys):
    """A continuous joint's goal at 4 rad is the angle -2.283 and the motion turns it -2.283 rad, not 4: the
    solve's log says so in one line; values within (-pi, pi] get no line."""
    path = write_urdf(tmp_path, *SPINNER)
    t = {"payload_frame": "tip", "time": 3.0, "knots": 12, "joints": {"planned": ["slide", "turn", "elbow"]},
         "start": {"joints": {"slide": 0.2, "turn": 0.0, "elbow": 0.5}},
         "goal": {"joints": {"slide": 0.8, "turn": 4.0, "elbow": 0.6}}}
    out = tmp_path / "out"
    code = main(["solve", str(path), str(write_task(tmp_path, t)), "--out", str(out), "--no-plots", "--no-html"])
    log = capsys.readouterr().out
    note = "continuous joint: turn's goal value 4 rad is the same angle as -2.283 rad, reached the short way"
    assert code == 0 and log.splitlines()[1] == note and log.count("short way") == 1, log
    import csv

    rows = list(csv.DictReader((out / "trajectory.csv").open()))
    assert float(rows[-1]["q_turn"]) == pytest.approx(4.0 - 2 * np.pi, abs=1e-4)
    from dlcc.problem import short_way_note

    robot = load_robot(path, parse_task(t))
    within = {**t, "start": {"joints": {**t["start"]["joints"], "turn": -np.pi}},
              "goal": {"joints": {**t["goal"]["joints"], "turn": "pi"}}}
    assert short_way_note(robot, parse_task(within)) == ""
    both = {**t, "start": {"joints": {**t["start"]["joints"], "turn": -5.0}}}
    assert short_way_note(robot, parse_task(both)) == (
        "continuous joints: turn's start value -5 rad is the same angle as 1.283 rad; turn's goal value 4 rad is "
        "the same angle as -2.283 rad, reached the short way")


def test_unlisted_joint_defaults_into_its_limits_and_is_printed(tmp_path, capsys):
    """An unlisted joint whose limits exclude 0 is held at the nearest limit; the log says so."""
    path = write_urdf(tmp_path, *SPINNER)
    t = task("tip", ["slide", "turn"], {"slide": 0.2, "turn": 0.1}, {"slide": 0.6, "turn": 0.3},
             locked={"wrist": 0.25})
    robot = load_robot(path, t)
    assert robot.locked == {"elbow": 0.2, "wrist": 0.25} and robot.defaulted == ["elbow"]
    assert robot.held() == "held joints: elbow 0.2 (default), wrist 0.25"
    code = main(["solve", str(path), str(write_task(tmp_path, {
        "payload_frame": "tip", "time": 1.0, "knots": 10, "joints": {"planned": ["slide", "turn"],
                                                                      "locked": {"wrist": 0.25}},
        "start": {"joints": {"slide": 0.2, "turn": 0.1}}, "goal": {"joints": {"slide": 0.6, "turn": 0.3}}})),
        "--out", str(tmp_path / "out"), "--no-plots", "--no-html"])
    log = capsys.readouterr().out
    assert code in (0, 1) and "held joints: elbow 0.2 (default), wrist 0.25" in log.splitlines()


def test_locked_value_outside_limits_is_refused(tmp_path, capsys):
    path = write_urdf(tmp_path, *SPINNER)
    t = write_task(tmp_path, {"payload_frame": "tip", "time": 1.0, "knots": 10,
                              "joints": {"planned": ["slide", "turn"], "locked": {"elbow": 2.0}},
                              "start": {"joints": {"slide": 0.2, "turn": 0.1}},
                              "goal": {"joints": {"slide": 0.6, "turn": 0.3}}})
    code, io, out = run(tmp_path, capsys, path, t)
    assert code == 2 and not out.exists() and "Traceback" not in io.err
    assert "joints.locked.elbow: 2 is outside the joint's limits [0.2, 1.5]" in io.err
    assert "leave it out to hold it at 0.2" in io.err and io.err.strip().count("\n") == 0


@pytest.mark.parametrize("where, joint_name, value, limits", [("goal", "slide", 2.5, "[0, 2]"),
                                                              ("start", "elbow", 0.1, "[0.2, 1.5]")])
def test_an_end_beyond_a_joint_limit_is_refused(tmp_path, capsys, where, joint_name, value, limits):
    """A joint-space end outside a joint's limits is bad input (exit 2, one paragraph), not a task the
    iteration fails at: no motion within the limits reaches it."""
    path = write_urdf(tmp_path, *SPINNER)
    ends = {"start": {"slide": 0.2, "elbow": 0.5}, "goal": {"slide": 0.8, "elbow": 0.6}}
    ends[where][joint_name] = value
    t = write_task(tmp_path, {"payload_frame": "tip", "time": 1.0, "knots": 10,
                              "joints": {"planned": ["slide", "elbow"]},
                              "start": {"joints": ends["start"]}, "goal": {"joints": ends["goal"]}})
    code, io, out = run(tmp_path, capsys, path, t)
    assert code == 2 and not out.exists() and "Traceback" not in io.err
    assert f"{where}.joints.{joint_name}: {value:g} is outside the joint's limits {limits}" in io.err
    assert io.err.strip().count("\n") == 0


def test_limits_beyond_a_full_turn_are_degrees_only_beyond_the_urdfs_own(tmp_path, capsys):
    """A task's angle limit beyond a full turn is refused as degrees (exit 2, nothing written) where the
    URDF's own limits do not reach it; a revolute joint built for [-10, 10] rad keeps [-8, 8] and admits
    an end at 7 rad there, and a prismatic joint's limits are lengths (a 20 m rail)."""
    from dlcc import InputError
    from dlcc.kinematics import check_angle

    parts = [link("base"), joint("slide", "prismatic", "base", "cart", axis="1 0 0", limit='lower="0" upper="30"'),
             link("cart", 5.0), joint("spin", "revolute", "cart", "upper", axis="0 1 0", limit='lower="-10" upper="10"'),
             link("upper", 2.0), joint("tip_fixed", "fixed", "upper", "tip", xyz="0.5 0 0"), link("tip", 0.0)]
    path = write_urdf(tmp_path, *parts)
    raw = {"payload_frame": "tip", "time": 1.0, "knots": 10, "joints": {"planned": ["slide", "spin"]},
           "start": {"joints": {"slide": 0.2, "spin": 0.1}}, "goal": {"joints": {"slide": 15.0, "spin": 7.0}},
           "limits": {"slide": [0, 20], "spin": [-8, 8]}}
    robot = load_robot(path, parse_task(raw))
    assert robot.limits == {"slide": (0.0, 20.0), "spin": (-8.0, 8.0)}
    check_angle(robot, "spin", 7.0, "goal.joints.spin")
    with pytest.raises(InputError, match=r'limits.spin\[1\]: 12 is more than a full turn .* joint "spin", almost '
                                         r"surely degrees. Give it in radians: 12 degrees is 0.20944 rad"):
        load_robot(path, parse_task({**raw, "limits": {"spin": [-8, 12]}}))
    code, io, out = run(tmp_path, capsys, path, write_task(tmp_path, {**raw, "limits": {"spin": [-170, 170]}}))
    assert code == 2 and not out.exists() and "Traceback" not in io.err
    assert io.err.startswith("dlcc: error: limits.spin[0]: -170 is more than a full turn") and \
        io.err.strip().count("\n") == 0, io.err


@pytest.mark.parametrize("where, value", [("start", 0.1), ("goal", 1.7)])
def test_a_prescribed_profile_beyond_a_joint_limit_is_refused(tmp_path, capsys, where, value):
    """A prescribed joint's profile runs monotonically from its start to its goal value: an end of it
    outside the joint's limits [0.2, 1.5] is bad input (exit 2), as a planned joint's end is."""
    path = write_urdf(tmp_path, *SPINNER)
    profile = {"start": 0.5, "goal": 0.6, where: value}
    t = write_task(tmp_path, {"payload_frame": "tip", "time": 1.0, "knots": 10,
                              "joints": {"planned": ["slide"], "prescribed": {"elbow": profile}},
                              "start": {"joints": {"slide": 0.2}}, "goal": {"joints": {"slide": 0.8}}})
    code, io, out = run(tmp_path, capsys, path, t)
    assert code == 2 and not out.exists() and "Traceback" not in io.err, io.err
    assert f"joints.prescribed.elbow.{where}: {value:g} is outside the joint's limits [0.2, 1.5]" in io.err
    assert io.err.strip().count("\n") == 0


def test_payload_no_bounded_joint_carries_is_refused(tmp_path, capsys):
    """Wheels that do not carry the payload frame cannot bound it: refused, not iterated upward."""
    parts = [link("base", 10.0),
             joint("wheel_l", "continuous", "base", "wl", xyz="0 0.2 0", axis="0 1 0"), link("wl", 1.0),
             joint("wheel_r", "continuous", "base", "wr", xyz="0 -0.2 0", axis="0 1 0"), link("wr", 1.0),
             joint("mast", "fixed", "base", "tray", xyz="0 0 0.5"), link("tray", 0.0)]
    path = write_urdf(tmp_path, *parts)
    t = write_task(tmp_path, {"payload_frame": "tray", "time": 1.0, "knots": 10,
                              "joints": {"planned": ["wheel_l", "wheel_r"]},
                              "start": {"joints": {"wheel_l": 0.0, "wheel_r": 0.0}},
                              "goal": {"joints": {"wheel_l": 1.0, "wheel_r": 1.0}}})
    code, io, out = run(tmp_path, capsys, path, t)
    assert code == 2 and not out.exists() and "Traceback" not in io.err, io.err
    assert 'no torque-bounded joint limits the payload at "tray"' in io.err
    assert "wheel_l, wheel_r" in io.err and "it hangs from no moving joint" in io.err


def test_panda_rail_solves(tmp_path, capsys, monkeypatch):
    """The shipped Panda on its rail: eight joints, stock meshes, solved end to end."""
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    robot = load_robot(PANDA, parse_task(yaml.safe_load(PANDA_TASK.read_text())))
    assert robot.planned == ["rail"] + [f"panda_joint{k}" for k in range(1, 8)] and robot.locked == {}
    assert robot.limits["rail"] == (0.0, 3.0) and robot.actuators["rail"].K1 == 400.0
    assert robot.actuators["rail"].K2 == 400.0
    code, io, out = run(tmp_path, capsys, PANDA, PANDA_TASK)
    assert code == 0, io.err
    assert "mesh" not in io.err


def _planar(payload_frame, planned, start, goal):
    moved = {"base_x": 1.0, "base_y": 0.5, "base_yaw": np.pi / 2}
    raw = {"payload_frame": payload_frame, "time": 1.0, "knots": 10, "base": {"kind": "planar"},
           "actuators": {n: {"K1": 100.0, "K2": 0.0} for n in moved},
           "joints": {"planned": planned}, "start": {"joints": {**dict.fromkeys(moved, 0.0), **start}},
           "goal": {"joints": {**moved, **goal}}}
    return parse_task(raw)


@pytest.mark.parametrize("world", ['<link name="world"/>', ""], ids=["declared", "undeclared"])
def test_a_model_fixed_to_the_world_rides_a_planar_base_on_its_mount(tmp_path, world):
    """A stock arm fixed to a world link by one fixed joint (example-robot-data's xArm, Z1) goes on a
    planar base through that joint: the tip sits where the free model's does, raised by the mount's
    0.3 m at any base pose, with the same mass matrix (a vertical shift changes no planar inertia)."""
    mounted = write_urdf(tmp_path, world, joint("world_joint", "fixed", "world", "base", xyz="0 0 0.3"), *ARM,
                         name="mounted.urdf")
    free = write_urdf(tmp_path, *ARM, name="free.urdf")
    t = _planar("tip", ["slide", "shoulder"], *ARM_TASK)
    a, b = load_robot(mounted, t), load_robot(free, t)
    assert a.planned == b.planned == ["base_x", "base_y", "base_yaw", "slide", "shoulder"]
    q, tip, M = np.array([1.0, 0.5, 0.7, 0.4, -0.3]), [], []
    for robot in (a, b):
        assert robot.model.nq == 5
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        tip.append(data.oMf[robot.payload_frame_id].translation.copy())
        M.append(np.triu(pin.crba(robot.model, data, q)))
    np.testing.assert_allclose(tip[0], tip[1] + [0, 0, 0.3], atol=1e-12)
    np.testing.assert_allclose(M[0], M[1], atol=1e-12)
    assert np.linalg.norm(tip[1][:2] - [1.0, 0.5]) > 0.3  # the arm reaches out from the base


def test_a_model_tied_to_the_world_twice_is_refused_on_a_planar_base(tmp_path, capsys):
    path = write_urdf(tmp_path, '<link name="world"/>', joint("world_joint", "fixed", "world", "base"),
                      joint("table_joint", "fixed", "world", "table"), link("table"), *ARM)
    t = _planar("tip", ["slide", "shoulder"], *ARM_TASK)
    with pytest.raises(Exception, match="ties 2 joint"):
        load_robot(path, t)
