"""Property: whatever a task file or a model holds, dlcc solve exits 0, 1 or 2, never with a
traceback; exit 2 leaves no output folder behind; exits 0 and 1 leave a complete result.json.

Valid tasks (``tasks/*.yaml``, small tasks on ``tests/models/*.urdf``) and models (the URDFs of
``tests/models``, the xacro models) are mutated: a key deleted, a value of another type, NaN, inf,
1e308, negative or huge numbers, joints and frames renamed, the YAML or XML text truncated or
corrupted, an XML element dropped, an attribute spoiled. The solves are kept cheap (6 knots, 3
iterations, refinement to 12 knots at most, no figures).
"""

from __future__ import annotations

import copy
import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

from dlcc.result import Result  # noqa: E402

from conftest import MODELS, PUMA, ROOT, TASKS  # noqa: E402

UR5 = ROOT / "models" / "ur5_track.urdf.xacro"
KNOTS, ITERATIONS, MAX_KNOTS = 6, 3, 12
# the trajectories go to CSVs; a result with nothing kept is never saved
RESULT_KEYS = set(Result.__dataclass_fields__) - {"trajectory", "initial_trajectory", "nothing_kept"}


def _small(task: dict) -> dict:
    return {**task, "knots": KNOTS, "max_iterations": ITERATIONS}


def cart_task():
    return {"payload_frame": "deck", "time": 2.0, "knots": 10, "joints": {"planned": ["rail"]},
            "start": {"joints": {"rail": 0.0}}, "goal": {"joints": {"rail": 1.0}},
            "actuators": {"rail": {"K1": 20.0, "K2": 0.0}}}


def pendulum_task():
    return {"payload_frame": "tip", "time": 1.0, "knots": 10, "joints": {"planned": ["pivot"]},
            "start": {"joints": {"pivot": 0.0}}, "goal": {"joints": {"pivot": 1.2}},
            "limits": {"pivot": [-3.0, 3.0]}}


BASES = {
    "puma_shoulder_origin": (PUMA, lambda: yaml.safe_load((TASKS / "puma_shoulder_origin.yaml").read_text())),
    "puma_paper": (PUMA, lambda: yaml.safe_load((TASKS / "puma_paper.yaml").read_text())),
    "puma_dynamics": (PUMA, lambda: yaml.safe_load((TASKS / "puma_dynamics.yaml").read_text())),
    "ur5_track": (UR5, lambda: yaml.safe_load((TASKS / "ur5_track.yaml").read_text())),
    "cart": (MODELS / "cart.urdf", cart_task),
    "pendulum": (MODELS / "pendulum.urdf", pendulum_task),
}
ODD_VALUES = [None, "abc", "", [], {}, True, False, float("nan"), float("inf"), -float("inf"), 1e308, -1e308,
              -1, 0, 1e-308, -1e-3, 10**12, -10**12, 2**64, 1e9, "pi/0", "1e400", "2*pi", [1, 2, 3],
              {"a": 1}, "ghost", [float("nan"), 1.0]]
# numbers a task may hold that still pass its validation, to reach the solve
EXTREME = [1e-300, 1e-12, 1e-3, 0.5, 3.0, 1e3, 1e6, 1e9, -1e9, -0.5, -3.0, "pi", "-pi/2", "1e-9"]
# keys that keep the solve cheap: changed, never deleted
KEEP = {("knots",), ("max_iterations",)}


def paths(x, prefix=()):
    """Every path (keys and indices) into a parsed YAML document."""
    out = []
    if isinstance(x, dict):
        for k, v in x.items():
            out.append(prefix + (k,))
            out += paths(v, prefix + (k,))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            out.append(prefix + (i,))
            out += paths(v, prefix + (i,))
    return out


def _parent(doc, path):
    for key in path[:-1]:
        doc = doc[key]
    return doc


def names_in(x) -> list[str]:
    """Strings that may be joint or frame names: mapping keys and string values."""
    out = []
    if isinstance(x, dict):
        for k, v in x.items():
            out += [k] if isinstance(k, str) else []
            out += names_in(v)
    elif isinstance(x, list):
        for v in x:
            out += names_in(v)
    elif isinstance(x, str):
        out.append(x)
    return out


def rename(x, old, new):
    if isinstance(x, dict):
        return {(new if k == old else k): rename(v, old, new) for k, v in x.items()}
    if isinstance(x, list):
        return [rename(v, old, new) for v in x]
    return new if x == old else x


@st.composite
def mutated_task(draw):
    """(model, YAML text) of a small valid task after one to three mutations."""
    name = draw(st.sampled_from(sorted(BASES)))
    model, make = BASES[name]
    doc = _small(make())
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "value", "number", "number", "number", "rename", "add"]))
        every = paths(doc)
        if kind == "delete":
            every = [p for p in every if p not in KEEP]
        if kind == "number":
            every = [p for p in every if p not in KEEP and isinstance(_parent(doc, p)[p[-1]], (int, float, str))
                     and not isinstance(_parent(doc, p)[p[-1]], bool)]
        if not every:
            continue
        path = draw(st.sampled_from(every))
        parent = _parent(doc, path)
        if kind == "delete":
            del parent[path[-1]]
        elif kind == "value":
            parent[path[-1]] = copy.deepcopy(draw(st.sampled_from(ODD_VALUES)))
        elif kind == "number":
            parent[path[-1]] = draw(st.sampled_from(EXTREME))
        elif kind == "rename":
            names = sorted(set(names_in(doc)))
            old = draw(st.sampled_from(names)) if names else None
            new = draw(st.sampled_from(["ghost", "", "world", "universe", "root_joint", "tool", "track"]))
            doc = rename(doc, old, new)
        elif kind == "add" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["extra", "K1", "position", "joints", "max_knots"]))] = \
                copy.deepcopy(draw(st.sampled_from(ODD_VALUES + [3, 7, 5000])))
    text = yaml.safe_dump(doc, sort_keys=False)
    edit = draw(st.sampled_from(["none", "none", "truncate", "insert", "bytes"]))
    if edit == "truncate":
        text = text[: draw(st.integers(0, len(text)))]
    elif edit == "insert":
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.text(alphabet=":-[]{}\n\t '\"&*!%@|>#?,x1.", max_size=6)) + text[at:]
    return model, _bytes(draw, text, edit == "bytes")


def _bytes(draw, text: str, corrupt: bool) -> bytes:
    """The file's bytes; ``corrupt``: with bytes that are not UTF-8 somewhere."""
    data = text.encode()
    if corrupt:
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.sampled_from([b"\xff", b"\xfe\xff", b"\xc3", b"\x00"])) + data[at:]
    return data


def _spoil_xml(draw, text: str) -> str:
    kind = draw(st.sampled_from(["truncate", "drop", "drop", "attribute", "attribute", "rename", "garbage"]))
    if kind == "truncate":
        return text[: draw(st.integers(0, len(text)))]
    if kind == "garbage":
        at = draw(st.integers(0, len(text)))
        return text[:at] + draw(st.text(alphabet="<>/=\"'&;x ", min_size=1, max_size=5)) + text[at:]
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return text
    elements = [(parent, child) for parent in root.iter() for child in parent]
    parent, child = draw(st.sampled_from(elements))
    if kind == "drop":
        parent.remove(child)
    else:
        with_attributes = [e for e in root.iter() if e.attrib]
        element = draw(st.sampled_from(with_attributes))
        key = draw(st.sampled_from(sorted(element.attrib)))
        if kind == "rename" and "name" in element.attrib:
            key = "name"
        element.set(key, draw(st.sampled_from(["nan", "inf", "-1", "0", "abc", "", "1e308", "1 2", "ghost",
                                               "0 0 0 0", "-1e308 0 0"])))
    return ET.tostring(root, encoding="unicode")


@st.composite
def mutated_model(draw):
    """(model file name, model text, YAML text of its small task): a spoiled URDF or xacro."""
    name = draw(st.sampled_from(["cart", "pendulum", "cart", "pendulum", "puma_shoulder_origin"]))
    model, make = BASES[name]
    text = _spoil_xml(draw, model.read_text())
    return model.name, _bytes(draw, text, draw(st.integers(0, 7)) == 0), yaml.safe_dump(_small(make()), sort_keys=False)


def _no_nan(token):
    raise ValueError(f"result.json holds {token}")


def run_cli(tmp_path: Path, model: Path, task: Path, capsys) -> tuple[int, Path, str]:
    """dlcc solve in process; every exit code, and any exception but SystemExit fails the test."""
    from dlcc.cli import main

    out = tmp_path / "out"
    argv = ["solve", str(model), str(task), "--out", str(out), "--quiet", "--no-plots", "--no-html",
            "--max-knots", str(MAX_KNOTS)]
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err + captured.out
    return code, out, captured.err


def check_outcome(code, out: Path, err: str):
    hypothesis.event(f"exit {code}")
    assert code in (0, 1, 2), (code, err)
    if code == 2:
        assert err.startswith("dlcc: error:") and not out.exists(), err
    else:
        data = json.loads((out / "result.json").read_text(), parse_constant=_no_nan)
        assert RESULT_KEYS <= set(data), RESULT_KEYS - set(data)
        assert data["status"] in ("converged", "not_verified", "infeasible", "not_converged")
        assert (code == 0) == (data["status"] == "converged" and data["verified"] is not False)


PROPERTY = settings(max_examples=500, deadline=None, database=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@PROPERTY
@given(case=mutated_task())
def test_mutated_task_files(tmp_path_factory, capsys, case):
    model, text = case
    tmp = tmp_path_factory.mktemp("task")
    task = tmp / "task.yaml"
    task.write_bytes(text)
    check_outcome(*run_cli(tmp, model, task, capsys))


@PROPERTY
@given(case=mutated_model())
def test_mutated_models(tmp_path_factory, capsys, case):
    name, model_text, task_text = case
    tmp = tmp_path_factory.mktemp("model")
    model, task = tmp / name, tmp / "task.yaml"
    model.write_bytes(model_text)
    task.write_text(task_text)
    check_outcome(*run_cli(tmp, model, task, capsys))


# -- what the property found, kept as explicit cases -----------------------------------------------

PENDULUM = (MODELS / "pendulum.urdf").read_text()


def _refused(tmp_path, capsys, model_text, needle, task=None, model_name="pendulum.urdf"):
    model, task_path = tmp_path / model_name, tmp_path / "task.yaml"
    model.write_bytes(model_text if isinstance(model_text, bytes) else model_text.encode())
    task_path.write_bytes(task if isinstance(task, bytes) else yaml.safe_dump(_small(pendulum_task())).encode())
    code, out, err = run_cli(tmp_path, model, task_path, capsys)
    assert code == 2 and needle in err and err.startswith("dlcc: error:") and not out.exists(), err
    assert err.strip().count("\n") == 0  # one paragraph


def test_an_inertial_urdfdom_cannot_read_is_refused(tmp_path, capsys):
    """urdfdom only warns (on stderr) about <origin xyz="nan"/> in an <inertial>, drops the inertial
    and builds the model: the pendulum's joint then moved no mass and the solve failed with numpy's
    LinAlgError (a traceback). Now: exit 2, the joint named, the fix given."""
    spoiled = PENDULUM.replace('<origin xyz="0 0 0.25"/>\n      <mass', '<origin xyz="nan"/>\n      <mass')
    assert spoiled != PENDULUM
    _refused(tmp_path, capsys, spoiled, "the planned joints (pivot) move no mass")


def test_a_planned_joint_that_moves_no_mass_is_refused(tmp_path, capsys):
    """Without the rod's <inertial> the pendulum's joint moves no mass: its mass matrix is singular and
    every forward-dynamics solve would fail. Now: exit 2, the joint named, the fix given."""
    spoiled = re.sub(r"<inertial>.*?</inertial>", "", PENDULUM, flags=re.S)
    _refused(tmp_path, capsys, spoiled, "the planned joints (pivot) move no mass")


def test_a_negative_mass_is_refused(tmp_path, capsys):
    _refused(tmp_path, capsys, PENDULUM.replace('<mass value="2.0"/>', '<mass value="-1"/>'), "negative mass")


def test_a_task_file_that_is_not_utf8_is_refused(tmp_path, capsys):
    """A byte that is not UTF-8 in the task file raised UnicodeDecodeError (a traceback); now exit 2."""
    _refused(tmp_path, capsys, PENDULUM, "is not UTF-8 text", task=b"payload_frame: tip\ntime: \xff1.0\n")


def test_a_urdf_that_is_not_utf8_is_refused(tmp_path, capsys):
    _refused(tmp_path, capsys, PENDULUM.encode().replace(b"pendulum", b"pend\xffulum", 1), "is not UTF-8 text")


def test_model_check_names_what_is_not_finite():
    """Numbers urdfdom lets through as NaN or inf are named by the link or joint that holds them."""
    import numpy as np
    import pinocchio as pin

    from dlcc.errors import InputError
    from dlcc.model_check import check_model

    model = pin.buildModelFromUrdf(str(MODELS / "pendulum.urdf"))
    check_model(model, "pendulum.urdf", ["pivot"])  # the model as shipped passes
    rod = model.inertias[1]
    model.inertias[1] = pin.Inertia(float("nan"), rod.lever, rod.inertia)
    with pytest.raises(InputError, match='joint "pivot" has an inertial element that is not a finite number'):
        check_model(model, "pendulum.urdf", ["pivot"])
    model = pin.buildModelFromUrdf(str(MODELS / "pendulum.urdf"))
    placement = model.jointPlacements[1]
    placement.translation = np.array([np.inf, 0.0, 0.0])
    model.jointPlacements[1] = placement
    with pytest.raises(InputError, match='joint "pivot" has an <origin> that is not a finite number'):
        check_model(model, "pendulum.urdf", ["pivot"])
