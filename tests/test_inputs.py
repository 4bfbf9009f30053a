"""Bad input: one clear paragraph on stderr, exit code 2, no traceback, no output written."""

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
