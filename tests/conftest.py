"""Shared paths and helpers for the tests."""

from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
PUMA = ROOT / "models" / "puma_track.urdf.xacro"
TASKS = ROOT / "tasks"
MODELS = Path(__file__).resolve().parent / "models"


def write_task(tmp_path, data, name="task.yaml"):
    """Write a task mapping as YAML and return its path."""
    path = Path(tmp_path) / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture
def feasible_task():
    return yaml.safe_load((TASKS / "puma_shoulder_origin.yaml").read_text())


@pytest.fixture(scope="session")
def solved(tmp_path_factory):
    """A converged solve of the feasible reading of the paper's task, saved to a folder."""
    from dlcc import solve

    result = solve(str(PUMA), TASKS / "puma_shoulder_origin.yaml", log=None)
    assert result.converged and result.trajectory
    return result.save(tmp_path_factory.mktemp("solved") / "result")


def central_difference(fn, traj, model, vp, dq, dv, dtau, dm, eps):
    """``(fn(traj + step) - fn(traj - step)) / (2 eps)`` for the LP step (dq, dv, dtau, dm), retracted."""
    plus = fn(traj.retract(model, vp, dq, dv, dtau, dm))
    minus = fn(traj.retract(model, vp, -dq, -dv, -dtau, -dm))
    return (plus - minus) / (2 * eps)
