"""Bad input: one clear paragraph on stderr, exit code 2, no traceback, no output written."""

from pathlib import Path

import pytest
import yaml

from dlcc.cli import main

from conftest import PUMA, TASKS, MODELS, write_task


def base_task():
    return yaml.safe_load((TASKS / "puma_shoulder_origin.yaml").read_text())


def run(tmp_path, capsys, model, task):
    out = tmp_path / "out"
    code = main(["solve", str(model), str(task), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    return code, err, out


def edited(tmp_path, **changes):
    task = base_task()
    for key, value in changes.items():
        task[key] = value
    return write_task(tmp_path, task)


CASES = {
    "unknown joint": (lambda t: edited(t, joints={"planned": ["track", "wrist", "shoulder"]}), "wrist"),
    "unknown frame": (lambda t: edited(t, payload_frame="gripper"), 'payload frame "gripper" not in model'),
    "nan time": (lambda t: edited(t, time=float("nan")), "finite"),
    "negative time": (lambda t: edited(t, time=-1.0), "must be at least 0.001 s"),
    "bad knots": (lambda t: edited(t, knots=1), "knots"),
    "unknown key": (lambda t: edited(t, speed=3), "unknown key"),
    "bad expression": (lambda t: edited(t, time="2*pie"), "not a number"),
    "bad W length": (lambda t: edited(t, weights={"W": [1.0, 2.0]}), "give one number, or 6"),
    "huge time": (lambda t: edited(t, time=1e308), "beyond any physical value"),
    "huge K1": (lambda t: edited(t, actuators={"track": {"K1": 1e308, "K2": 6.15}}), "beyond any physical value"),
    "too many knots": (lambda t: edited(t, knots=100_000_000), "more than 10000"),
    # the waist is continuous: 60 would be taken as 60 rad, 9.5 turns, without limits to refuse it
    "continuous angle in degrees": (lambda t: edited(t, goal={"joints": {"track": 1.2, "waist": 60, "shoulder": -0.1}}),
                                    ('goal.joints.waist: 60 is more than a full turn (2*pi = 6.283 rad) for the angle of '
                                     'joint "waist", almost surely degrees. Give it in radians: 60 degrees is 1.0472 rad, '
                                     'written "pi/3"')),
    "prescribed angle in degrees": (lambda t: edited(t, joints={"planned": ["track", "waist", "shoulder"], "prescribed":
                                                                {"elbow": {"start": -135, "goal": "2*pi/5 - pi"}}}),
                                    ('joints.prescribed.elbow.start: -135 is more than a full turn (2*pi = 6.283 rad) '
                                     'for the angle of joint "elbow", almost surely degrees. Give it in radians: -135 '
                                     'degrees is -2.35619 rad, written "-3*pi/4"')),
    "locked angle in degrees": (lambda t: edited(t, joints={"planned": ["track", "shoulder"], "locked": {"waist": 90},
                                                            "prescribed": base_task()["joints"]["prescribed"]},
                                                 start={"position": {"x": 0.5, "z": 0.3}},
                                                 goal={"position": {"x": 1.3, "z": 0.3}}),
                                ('joints.locked.waist: 90 is more than a full turn (2*pi = 6.283 rad) for the angle of '
                                 'joint "waist", almost surely degrees. Give it in radians: 90 degrees is 1.5708 rad, '
                                 'written "pi/2"')),
    # limits in degrees beyond the URDF's own (the shoulder's +-2*pi/3), or on a continuous joint, which has none
    "limits in degrees": (lambda t: edited(t, limits={"track": [0.0, 2.0], "shoulder": [-120, 120]}),
                          ('limits.shoulder[0]: -120 is more than a full turn (2*pi = 6.283 rad) for the angle of joint '
                           '"shoulder", almost surely degrees. Give it in radians: -120 degrees is -2.0944 rad, written '
                           '"-2*pi/3"')),
    "misspelt xacro argument": (lambda t: edited(t, xacro_args={"shoulder_heigth": 0.0}),
                                ('xacro_args: "shoulder_heigth" is not an argument of "puma_track.urdf.xacro" or the '
                                 'files it includes (its arguments: shoulder_height), so xacro would ignore it. Did you '
                                 'mean "shoulder_height"?')),
    "orientation in degrees": (lambda t: edited(t, start={"position": [0.5, 0.2, 0.3], "orientation": {"rpy": [0, 90, 0]}}),
                               ('start.orientation.rpy[1]: 90 is more than a full turn (2*pi = 6.283 rad) for the pitch '
                                'of the payload frame, almost surely degrees. Give it in radians: 90 degrees is 1.5708 '
                                'rad, written "pi/2"')),
    "continuous joint's limits in degrees": (lambda t: edited(t, limits={"waist": [-180, 180]}),
                                             ('limits.waist[0]: -180 is more than a full turn (2*pi = 6.283 rad) for '
                                              'the angle of joint "waist", almost surely degrees. Give it in radians: '
                                              '-180 degrees is -3.14159 rad, written "-pi"')),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_task_is_refused(tmp_path, capsys, case):
    """Each malformed task names its problem, exits 2 and writes nothing."""
    make, needle = CASES[case]
    code, err, out = run(tmp_path, capsys, PUMA, make(tmp_path))
    assert code == 2
    assert needle in err and "Traceback" not in err and err.startswith("dlcc: error:")
    assert err.strip().count("\n") == 0  # one paragraph
    assert not out.exists()


def test_an_orientation_within_a_full_turn_is_radians():
    """rpy components up to a full turn each way are taken as radians, as given."""
    from dlcc.task import parse_task

    task = base_task()
    task["goal"] = {**task["goal"], "orientation": {"rpy": ["pi/2", -6.28, "2*pi"]}}
    rpy = parse_task(task).goal.orientation.rpy
    assert rpy == pytest.approx((1.5707963, -6.28, 6.2831853))


def test_malformed_yaml(tmp_path, capsys):
    """A YAML syntax error is reported with its line."""
    path = tmp_path / "task.yaml"
    path.write_text("time: 2.4\nknots: [50\n")
    code, err, out = run(tmp_path, capsys, PUMA, path)
    assert code == 2 and "not valid YAML at line" in err and not out.exists()


def test_malformed_urdf(tmp_path, capsys):
    """A broken URDF is refused as such."""
    model = tmp_path / "broken.urdf"
    model.write_text("<robot name='x'><link name='a'></robot>")
    code, err, out = run(tmp_path, capsys, model, TASKS / "puma_shoulder_origin.yaml")
    assert code == 2 and "not well-formed XML" in err and not out.exists()


def test_missing_model_file(tmp_path, capsys):
    code, err, out = run(tmp_path, capsys, tmp_path / "nope.urdf", TASKS / "puma_shoulder_origin.yaml")
    assert code == 2 and "does not exist" in err and not out.exists()


def test_a_pose_needs_as_many_planned_joints(tmp_path, capsys):
    """A 3-axis Cartesian goal for a 1-joint cart fixes more than it can move: say so and how to fix it."""
    task = {"payload_frame": "deck", "time": 2.0, "knots": 10, "joints": {"planned": ["rail"]},
            "start": {"joints": {"rail": 0.0}}, "goal": {"position": [1.0, 0.0, 0.1]}}
    code, err, out = run(tmp_path, capsys, MODELS / "cart.urdf", write_task(tmp_path, task))
    assert code == 2 and "only 1 joints are planned" in err and "plan more joints" in err and not out.exists()


def test_unwritable_output_folder_is_refused_before_solving(tmp_path, capsys):
    """An --out folder that cannot be made is named before any work is done (exit 2)."""
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code = main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(blocker / "x"),
                 "--quiet"])
    captured = capsys.readouterr()
    assert code == 2 and "cannot write the output folder" in captured.err and "Traceback" not in captured.err
    assert "payload" not in captured.out  # refused before the solve


def test_too_many_knots_on_the_command_line(tmp_path, capsys):
    """--knots beyond the cap is refused with the reason (exit 2), and no folder is left."""
    out = tmp_path / "out"
    code = main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--knots", "100000000",
                 "--out", str(out), "--quiet"])
    assert code == 2 and "more than 10000" in capsys.readouterr().err and not out.exists()


def test_the_python_api_checks_its_knots_as_the_command_line_does():
    """dlcc.solve(knots=1) is refused as --knots 1 is, before any iteration (it ran 278 of them)."""
    from dlcc import InputError, solve

    with pytest.raises(InputError, match="knots: expected a whole number of at least 2, found 1"):
        solve(str(PUMA), TASKS / "puma_dynamics.yaml", log=None, knots=1)


def test_a_damaged_result_folder_is_refused_by_every_command(tmp_path, capsys):
    """A result.json that is JSON but not a result, or a trajectory.csv cut short: verify, plot and show
    exit 2 with one line naming the file, and write nothing."""
    import shutil

    out = tmp_path / "out"
    assert main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(out), "--quiet",
                 "--no-plots", "--no-html"]) == 0
    partial, cut = tmp_path / "partial", tmp_path / "cut"
    shutil.copytree(out, partial)
    (partial / "result.json").write_text('{"payload_kg": 3}')
    shutil.copytree(out, cut)
    lines = (out / "trajectory.csv").read_text().splitlines()
    (cut / "trajectory.csv").write_text("\n".join(lines[:20]) + "\n")
    capsys.readouterr()
    for folder, needle in ((partial, "is not a result dlcc wrote: it has no status, problem"),
                           (cut, "has 19 rows of the motion where the result's problem has 50 knots")):
        for command in (["verify", str(folder)], ["plot", str(folder)],
                        ["show", str(folder), "--html", str(tmp_path / "page.html")]):
            assert main(command) == 2, command
            err = capsys.readouterr().err
            assert needle in err and err.strip().count("\n") == 0 and "Traceback" not in err, err
    assert not (tmp_path / "page.html").exists()
    assert not any(p.suffix == ".png" for p in partial.iterdir()) and not any(p.suffix == ".png" for p in cut.iterdir())


def test_base_yaw_in_degrees_is_refused(tmp_path, capsys):
    """A differential drive's goal yaw of 90 (a quarter turn in degrees, 14 turns in radians) is refused
    by name; 1.5 rad is not. A planar base's yaw has no limits of its own, so the task's limits on it
    cannot reach beyond a full turn either: [-10, 10] is refused as degrees."""
    wheels = {w: {"K1": 5.0, "K2": 0.0} for w in ("wheel_right_joint", "wheel_left_joint")}
    task = {"payload_frame": "deck", "time": 2.0, "knots": 20, "base": {"kind": "diff_drive"},
            "joints": {"planned": []}, "actuators": wheels,
            "start": {"joints": {"base_x": 0.0, "base_y": 0.0, "base_yaw": 0.0}},
            "goal": {"joints": {"base_x": 1.0, "base_y": 0.0, "base_yaw": 90}}}
    code, err, out = run(tmp_path, capsys, MODELS / "diff_cart.urdf", write_task(tmp_path, task))
    assert code == 2 and not out.exists() and "Traceback" not in err
    assert ('goal.joints.base_yaw: 90 is more than a full turn (2*pi = 6.283 rad) for the angle of joint "base_yaw", '
            'almost surely degrees. Give it in radians: 90 degrees is 1.5708 rad, written "pi/2"') in err, err
    from dlcc import InputError
    from dlcc.kinematics import check_angle
    from dlcc.robot import load_robot
    from dlcc.task import parse_task

    robot = load_robot(MODELS / "diff_cart.urdf", parse_task(task))
    for value in (1.5, -6.28):
        check_angle(robot, "base_yaw", value, "goal.joints.base_yaw")
    planar = {"base_x": {"K1": 50.0, "K2": 0.0}, "base_y": {"K1": 50.0, "K2": 0.0}, "base_yaw": {"K1": 5.0, "K2": 0.0}}
    with pytest.raises(InputError, match=r"limits.base_yaw\[0\]: -10 is more than a full turn .* almost surely degrees"):
        load_robot(MODELS / "diff_cart.urdf", parse_task({**task, "base": {"kind": "planar"}, "actuators": planar,
                                                          "limits": {"base_yaw": [-10, 10]}}))
    check_angle(robot, "base_x", 90.0, "goal.joints.base_x")  # a distance: 90 m is a distance


def test_k1_without_k2_keeps_the_urdf_no_load_speed(tmp_path, capsys):
    """K1 alone takes K2 = K1 / the URDF's velocity limit (the rail arm's rail: 150 N over 2 m/s read from
    its XML, 75; it was 0, no speed limit at all); an explicit K2: 0 stays 0. A planar base's joint has
    no URDF velocity to take it from: refused by name, exit 2, nothing written."""
    import xml.etree.ElementTree as ET

    from dlcc.robot import load_robot
    from dlcc.task import parse_task

    rail_arm = MODELS / "rail_arm.urdf"
    velocity = float(ET.parse(rail_arm).find("joint[@name='rail']/limit").get("velocity"))
    ends = {"start": {"joints": {"rail": 0.5, "shoulder": 0.0, "elbow": 0.5}},
            "goal": {"joints": {"rail": 1.0, "shoulder": 0.0, "elbow": 0.5}}}
    task = {"payload_frame": "tool", "time": 2.0, "knots": 20, "joints": {"planned": ["rail", "shoulder", "elbow"]},
            **ends}
    for given, K2 in (({"K1": 150.0}, 150.0 / velocity), ({"K1": 150.0, "K2": 0}, 0.0), ({"K1": 150.0, "K2": 9}, 9.0)):
        line = load_robot(rail_arm, parse_task({**task, "actuators": {"rail": given}})).actuators["rail"]
        assert (line.K1, line.K2) == (150.0, pytest.approx(K2, rel=1e-12)), given
    assert velocity == 2.0
    planar = {"payload_frame": "deck", "time": 2.0, "knots": 20, "base": {"kind": "planar"}, "joints": {"planned": []},
              "actuators": {"base_x": {"K1": 50.0}, "base_y": {"K1": 50.0, "K2": 0}, "base_yaw": {"K1": 5.0, "K2": 0}},
              "start": {"joints": {"base_x": 0.0, "base_y": 0.0, "base_yaw": 0.0}},
              "goal": {"joints": {"base_x": 1.0, "base_y": 0.0, "base_yaw": 0.0}}}
    code, err, out = run(tmp_path, capsys, MODELS / "diff_cart.urdf", write_task(tmp_path, planar))
    assert code == 2 and not out.exists() and err.strip().count("\n") == 0
    assert ('actuators.base_x: K1 is given without K2, and the model gives "base_x" no velocity limit to take its '
            "no-load speed from (K2 = K1 / velocity, as without constants). Give K2 (K1 over the no-load speed), or "
            "K2: 0 for no speed limit.") in err, err


@pytest.mark.parametrize("options, needle", [
    (["--formulation", "condensed"], "it goes with --method ilp"),
    (["--lp-solver", "highs"], "use --method ilp with it"),
])
def test_options_that_do_not_go_together_are_refused_before_any_work(tmp_path, capsys, options, needle):
    """A method with a formulation or subproblem solver it cannot use: exit 2 before the task is read
    or a progress line printed, nothing written."""
    out = tmp_path / "out"
    code = main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(out), *options])
    io = capsys.readouterr()
    assert code == 2 and needle in io.err and io.out == "" and not out.exists(), (io.out, io.err)


def test_an_unexpected_exception_is_one_line_naming_its_traceback_file(tmp_path, capsys, monkeypatch):
    """An exception dlcc did not expect (a defect, here planted in the robot's loading) is one line on stderr,
    exit 3, no traceback on the terminal; the file it names holds the command and the traceback."""
    import importlib
    import re
    import tempfile

    pipeline = importlib.import_module("dlcc.solve")  # the module (dlcc.solve is the function)

    def broken(*args, **kwargs):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(pipeline, "load_robot", broken)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    code = main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 3 and "Traceback" not in err and err.count("\n") == 1
    assert err.startswith("dlcc: internal error: ZeroDivisionError: float division by zero. This is a defect in dlcc")
    path = re.search(r"the traceback is in (\S+)\. ", err).group(1)
    assert path.startswith(str(tmp_path))
    text = Path(path).read_text()
    assert "puma_shoulder_origin.yaml" in text and "Traceback" in text and "in broken" in text
    assert not (tmp_path / "o").exists()


def test_a_result_written_into_an_old_folder_leaves_nothing_of_the_old_one(tmp_path, capsys):
    """Solved into a folder that holds another result's figures, page and a minimum-time summary (and a file
    of the user's), with the figures and the page left out: the old ones are gone, the user's file stays, and
    result.json says verified true or false, never null (an infeasible task: false)."""
    import json

    out = tmp_path / "out"
    out.mkdir()
    stale = ["torque_joint1.png", "joints.png", "scene.html", "mintime.json", "zmp_margin.png"]
    for name in stale + ["notes.txt"]:
        (out / name).write_text("old")
    assert main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(out), "--quiet",
                 "--no-plots", "--no-html"]) == 0
    assert not any((out / name).exists() for name in stale) and (out / "notes.txt").read_text() == "old"
    assert json.loads((out / "result.json").read_text())["verified"] is True
    assert main(["solve", str(PUMA), str(TASKS / "puma_paper.yaml"), "--out", str(out), "--quiet"]) == 1
    saved = json.loads((out / "result.json").read_text())
    assert saved["status"] == "infeasible" and saved["verified"] is False
    assert not (out / "trajectory.csv").exists() and not list(out.glob("*.png")) and not (out / "scene.html").exists()


def test_paths_of_the_wrong_kind_and_options_that_do_not_go_together_are_named(tmp_path, capsys):
    """A folder passed for the task or the model, a result.json passed for its folder (read), another file
    passed for a result folder, --html naming a folder, --at without --html, --open without --show: exit 2,
    one line each, nothing written."""
    out = tmp_path / "out"
    assert main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(out), "--quiet",
                 "--no-plots", "--no-html"]) == 0
    capsys.readouterr()
    assert main(["verify", str(out / "result.json")]) == 0
    capsys.readouterr()
    for argv, needle in (
            (["solve", str(PUMA), str(TASKS), "--out", str(tmp_path / "a")], f'task file "{TASKS}" is a folder'),
            (["solve", str(MODELS), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(tmp_path / "b")],
             f'model file "{MODELS}" is a folder'),
            (["verify", str(out / "trajectory.csv")], "is a file; pass the folder"),
            (["show", str(out), "--html", str(out)], "is a folder; pass the page's file name"),
            (["show", str(out), "--at", "1.0"], "--at shows one pose on a written page"),
            (["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(tmp_path / "c"), "--open"],
             "--open opens a browser on the page --show serves")):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert needle in err and err.strip().count("\n") == 0 and "Traceback" not in err, err
    assert not any((tmp_path / name).exists() for name in "abc")
    assert not (out / "scene.html").exists()


def test_a_mintime_that_finds_no_time_removes_the_result_an_earlier_solve_left(tmp_path, capsys):
    """dlcc mintime into a folder holding a solve's result: where no motion time carries the load, the folder
    holds its mintime.json alone, not the other task's result beside it."""
    import json

    out = tmp_path / "out"
    assert main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--out", str(out), "--quiet",
                 "--no-html"]) == 0
    assert (out / "result.json").exists() and list(out.glob("*.png"))
    assert main(["mintime", str(PUMA), str(TASKS / "puma_paper.yaml"), "--payload", "1", "--out", str(out),
                 "--quiet"]) == 1
    assert sorted(p.name for p in out.iterdir()) == ["mintime.json"]
    assert json.loads((out / "mintime.json").read_text())["time_s"] is None
