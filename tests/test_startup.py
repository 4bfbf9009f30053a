"""What start-up leaves out, and the faster paths that must equal the ones they replace.

No timing is asserted: the tests check which modules load (for ``import dlcc``, --help, the solver's
import and the paper's task from the command line), and that the page written without a Meshcat
server, the verification's right-hand side and the task files read by libyaml are the same as
before, to the bit.
"""

import json
from pathlib import Path
import subprocess
import sys
import uuid
from itertools import count

import numpy as np
import pytest

from conftest import ROOT

HEAVY = ("numpy", "yaml", "pinocchio", "scipy", "clarabel", "xacro", "matplotlib", "meshcat")


# What the paper's task from the command line, without figures or page, has no use for; the SciPy
# subpackages only its verification needs (solve_ivp imports scipy.optimize), loaded when it runs.
NOT_FOR_A_SOLVE = ("matplotlib", "meshcat", "yourdfpy", "trimesh", "tqdm", "distributed", "highspy", "piqp")
VERIFICATION_ONLY = ("scipy.integrate", "scipy.optimize", "scipy.interpolate", "scipy.spatial", "scipy.special")


def modules_after(code: str) -> set[str]:
    """Every module a fresh interpreter holds after running ``code``."""
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, check=True)
    return set(json.loads(out.stdout.splitlines()[-1]))


def loaded_after(code: str) -> list[str]:
    """The heavy modules a fresh interpreter holds after running ``code``."""
    return sorted({m.split(".")[0] for m in modules_after(code)} & set(HEAVY))


def holds(modules: set[str], names) -> list[str]:
    """The packages among ``names`` of which ``modules`` holds the package or a submodule."""
    return [n for n in names if any(m == n or m.startswith(n + ".") for m in modules)]


def test_import_dlcc_is_light():
    assert loaded_after("import dlcc") == []


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["solve", "--help"], ["verify", "--help"]])
def test_command_line_help_is_light(argv):
    code = f"import contextlib, io, dlcc.cli\nwith contextlib.redirect_stdout(io.StringIO()):\n" \
           f"    try:\n        dlcc.cli.main({argv!r})\n    except SystemExit:\n        pass"
    assert loaded_after(code) == []


def test_help_does_not_read_the_task_module():
    """--help's choices and the knot check come from dlcc.optimize, not from the task parser."""
    code = "import contextlib, io, dlcc.cli\nwith contextlib.redirect_stdout(io.StringIO()):\n" \
           "    try:\n        dlcc.cli.main(['solve', '--help'])\n    except SystemExit:\n        pass"
    loaded = modules_after(code)
    assert "dlcc.task" not in loaded and "tempfile" not in loaded


def test_solve_module_leaves_the_verification_and_the_viewers_out():
    """Importing the solver loads Pinocchio and scipy.sparse (the LPs), not what only the verification,
    the task's parser, a xacro model or the figures use."""
    loaded = modules_after("import dlcc.cli, importlib\nimportlib.import_module('dlcc.solve')")
    assert holds(loaded, ("pinocchio", "scipy.sparse", "clarabel")) == ["pinocchio", "scipy.sparse", "clarabel"]
    assert holds(loaded, NOT_FOR_A_SOLVE + VERIFICATION_ONLY + ("yaml", "xacro")) == []


def test_paper_task_from_the_command_line_loads_no_viewer(tmp_path):
    """The paper's task as `dlcc solve ... --no-plots --no-html` runs: solved, verified, and neither
    matplotlib, Meshcat, yourdfpy nor the sweep's or the other solvers' packages loaded."""
    out = tmp_path / "out"
    code = ("import sys, dlcc.cli\n"
            f"code = dlcc.cli.main(['solve', 'models/puma_track.urdf.xacro', 'tasks/puma_shoulder_origin.yaml', "
            f"'--out', {str(out)!r}, '--no-plots', '--no-html', '--quiet'])\n"
            "assert code == 0, code")
    loaded = modules_after(code)
    assert json.loads((out / "result.json").read_text())["verified"]
    assert holds(loaded, NOT_FOR_A_SOLVE) == []
    assert "scipy.integrate" in loaded  # the verification ran


def test_argument_parsing_is_light():
    code = "import dlcc.cli\n" \
           "args = dlcc.cli._parser().parse_args(['solve', 'm.urdf', 't.yaml', '--knots', '20'])\n" \
           "assert args.knots == 20 and args.transcription is None"
    assert loaded_after(code) == []


def test_plots_do_not_need_pinocchio_or_meshcat():
    loaded = loaded_after("import dlcc.viz.plots")
    assert "matplotlib" in loaded and "pinocchio" not in loaded and "meshcat" not in loaded


def test_public_names_load_on_first_use():
    code = "import dlcc\nassert callable(dlcc.solve) and dlcc.Result.__name__ == 'Result'\n" \
           "assert callable(dlcc.load_result) and {'solve', 'Result', 'load_result'} <= set(dir(dlcc))"
    assert "pinocchio" in loaded_after(code)


def test_solve_stays_the_function_when_its_module_is_imported():
    """Importing the submodule ``dlcc.solve`` binds it on the package; the name stays the function."""
    code = "import dlcc, importlib\nmodule = importlib.import_module('dlcc.solve')\nfrom dlcc import solve\n" \
           "assert callable(dlcc.solve) and dlcc.solve is solve is module.solve"
    loaded_after(code)
    loaded_after("import importlib\nimportlib.import_module('dlcc.solve')\nimport dlcc\nassert callable(dlcc.solve)")


def test_unknown_attribute_is_an_attribute_error():
    import dlcc

    with pytest.raises(AttributeError):
        dlcc.no_such_name  # noqa: B018


@pytest.fixture
def numbered_uuids(monkeypatch):
    """Meshcat names every object by uuid1; numbered instead, two drawings give the same bytes."""
    def restart():
        numbers = count()
        monkeypatch.setattr(uuid, "uuid1", lambda *a, **k: uuid.UUID(int=next(numbers)))
    return restart


@pytest.mark.parametrize("at_time", [None, 1.0])
def test_page_without_server_is_the_servers_page(solved, tmp_path, numbered_uuids, at_time):
    from dlcc.viz.meshcat_view import _visualizer, draw, load_scene, write_html

    numbered_uuids()
    written = write_html(solved, tmp_path / "scene.html", at_time=at_time).read_text()
    numbered_uuids()
    with _visualizer() as vis:  # a Meshcat server process, as the page used to be made
        draw(vis, load_scene(solved), at_time)
        served = vis.static_html()
    assert written == served


def test_verification_rates_equal_the_dynamics(solved):
    """The single-state right-hand side of the re-simulation equals Dynamics.accelerations, and the
    torque interpolation equals np.interp, to the bit (so verification numbers do not move)."""
    from dlcc.result import load_result
    from dlcc.verify import _Motion, _Rates, _torque_function, problem_of

    result = load_result(solved)
    problem = problem_of(result)
    rates, motion, robot = _Rates(result, problem), _Motion(problem), problem.robot
    t = np.asarray(result.trajectory["time"])
    tau = np.column_stack([result.trajectory[f"tau_{n}"] for n in robot.planned])
    torque = _torque_function(result, problem)
    rng = np.random.default_rng(1)
    times = np.r_[rng.uniform(0.0, t[-1], 40), t[:3], t[-1]]
    states = rng.normal(scale=0.3, size=(len(times), 2 * robot.n))
    rows = []
    for s, y in zip(times, states):
        qr, vr, ar = (a[0] for a in motion.prescribed(np.array([s])))
        q = motion.configuration(y[:robot.n], qr)
        v = np.zeros(robot.model.nv)
        v[robot.vp], v[robot.vr] = y[robot.n:], vr
        u = np.array([np.interp(s, t, tau[:, i]) for i in range(tau.shape[1])])
        assert np.array_equal(torque(s), u)
        a = problem.dynamics.accelerations(q[None], v[None], u[None], ar[None], float(result.payload_kg))[0]
        rows.append(np.r_[y[robot.n:], a])
        assert np.array_equal(rates(s, y), rows[-1])
    assert np.array_equal(rates.many(times, states), np.array(rows))
    assert np.array_equal(torque(times), np.array([torque(s) for s in times]))


def test_task_yaml_parsed_by_libyaml_equals_pyyaml():
    """Every shipped and test task reads to the same mapping by libyaml's parser as by PyYAML's, and a
    text either refuses is reported with PyYAML's message."""
    import yaml

    from dlcc.task import _safe_load

    files = sorted(ROOT.glob("tasks/**/*.yaml")) + sorted(ROOT.glob("tests/**/*.yaml"))
    assert len(files) > 10
    for path in files:
        text = path.read_text()
        assert _safe_load(text) == yaml.safe_load(text), path
    for bad in ("time: 2.4\nknots: [50\n", "a:\n\t- 1\n", "a: b: c\n"):
        with pytest.raises(yaml.YAMLError) as theirs:
            yaml.safe_load(bad)
        with pytest.raises(yaml.YAMLError) as ours:
            _safe_load(bad)
        assert str(ours.value) == str(theirs.value)


def test_version_is_the_package_s(capsys):
    """``dlcc --version`` prints the version pyproject.toml gives the package, and exits 0."""
    import re

    from dlcc.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    declared = re.search(r'^version = "([^"]+)"', (Path(__file__).parent.parent / "pyproject.toml").read_text(),
                         re.MULTILINE).group(1)
    assert capsys.readouterr().out.strip() == f"dlcc {declared}"
