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
