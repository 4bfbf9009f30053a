"""The figures of a sweep folder (dlcc.viz.sweep_plots), from hand-written sweep.json and sweep.csv."""

import csv
import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from dlcc.cli import main
from dlcc.sweep.table import COLUMNS
from dlcc.viz.plots import DPI
from dlcc.viz.sweep_plots import (CURVE_SIZE, MAP_SIZE, cell_edges, curve_figure, field_label, sweep_data,
                                  write_sweep_plots)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
CAPACITY = 18.05
UNREACHABLE_GREY = 184  # face colour "0.72" of unreachable cells


def write_sweep(out: Path, vary: dict, rows: dict[int, dict]) -> Path:
    """A sweep folder as dlcc sweep leaves it: the grid in sweep.json, ``rows`` (by point) in sweep.csv,
    written in reverse point order as points finish out of order."""
    out.mkdir(parents=True, exist_ok=True)
    names = list(vary)
    points = [dict(zip(names, combo)) for combo in itertools.product(*vary.values())]
    spec = {"model": "models/puma_track.urdf.xacro", "task": "tasks/puma_dynamics.yaml", "knots": 20,
            "vary": vary}
    (out / "sweep.json").write_text(json.dumps({"spec": spec, "points": points}, indent=2))
    with open(out / "sweep.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=["point", *names, *COLUMNS[1:]], lineterminator="\n")
        writer.writeheader()
        for k in sorted(rows, reverse=True):
            status, payload, capacity = rows[k]
            writer.writerow({"point": k, **points[k], "status": status,
                             "exit_code": {"converged": 0, "error": 2}.get(status, 1),
                             "payload_kg": "" if payload is None else repr(payload),
                             "static_capacity_kg": "" if capacity is None else repr(capacity),
                             "iterations": 5, "wall_time_s": 1.0, "verified": status == "converged",
                             "warm_start": False, "message": f"{status} at point {k}"})
    return out


def png_size(path: Path) -> tuple[int, int]:
    raw = path.read_bytes()
    assert raw[:8] == PNG_SIGNATURE, path.name
    return int.from_bytes(raw[16:20], "big"), int.from_bytes(raw[20:24], "big")


def pixels(path: Path) -> np.ndarray:
    import matplotlib.image

    return np.asarray(matplotlib.image.imread(path)[..., :3] * 255 + 0.5, dtype=np.uint8)


# Motion times given out of order; point 4 (T = 1.8 s) is not in the table.
TIMES = [2.0, 1.5, 3.0, 2.5, 1.8, 2.2]
TIME_ROWS = {0: ("converged", 12.0, CAPACITY), 1: ("infeasible", 0.0, CAPACITY), 2: ("converged", 17.5, CAPACITY),
             3: ("not_verified", 16.0, CAPACITY), 5: ("not_converged", 3.0, CAPACITY)}


@pytest.fixture
def time_sweep(tmp_path):
    return write_sweep(tmp_path / "time", {"time": TIMES}, TIME_ROWS)


def test_curve_data_sorted_with_gaps(time_sweep):
    data = sweep_data(time_sweep)
    assert data.names == ["time"]
    np.testing.assert_array_equal(data.axes[0], [1.5, 1.8, 2.0, 2.2, 2.5, 3.0])
    # Payload only where the point converged (verified or not); NaN for infeasible, not converged, missing.
    np.testing.assert_array_equal(data.payload, [np.nan, np.nan, 12.0, np.nan, 16.0, 17.5])
    np.testing.assert_array_equal(data.capacity, [CAPACITY, np.nan, CAPACITY, CAPACITY, CAPACITY, CAPACITY])
    assert list(data.status) == ["infeasible", "missing", "converged", "not_converged", "not_verified",
                                 "converged"]


def test_curve_png(time_sweep):
    paths = write_sweep_plots(time_sweep)
    assert paths == [time_sweep / "payload_vs_time.png"]
    assert paths[0].stat().st_size > 10_000
    assert png_size(paths[0]) == (round(CURVE_SIZE[0] * DPI), round(CURVE_SIZE[1] * DPI))
    red = pixels(paths[0]).astype(int)
    red_cross = (red[..., 0] > 180) & (red[..., 1] < 80) & (red[..., 2] < 80)
    assert red_cross.sum() > 20  # the infeasible and not converged points are drawn


def test_curve_artists(time_sweep):
    data = sweep_data(time_sweep)
    ax = curve_figure(data).axes[0]
    labels = ax.get_legend_handles_labels()[1]
    assert "infeasible or not converged" in labels
    assert f"static capacity {CAPACITY:.2f} kg" in labels
    assert "unreachable (bad input at the point)" not in labels  # no error point in this sweep
    marks = {line.get_label(): line for line in ax.get_lines()}
    np.testing.assert_array_equal(marks["infeasible or not converged"].get_xdata(), [1.5, 2.2])
    np.testing.assert_array_equal(marks["infeasible or not converged"].get_ydata(), [0.0, 0.0])
    np.testing.assert_array_equal(marks["payload (converged)"].get_xdata(), [2.0, 3.0])
    assert ax.get_xlabel() == "motion time T [s]"
    assert "puma_dynamics.yaml" in ax.get_title() and "1 of 6 points not solved" in ax.get_title()


def test_varying_capacity_drawn_through_the_points(tmp_path):
    out = write_sweep(tmp_path / "k1", {"actuators.track.K1": [30.0, 40.0, 50.0]},
                      {0: ("converged", 9.0, 14.0), 1: ("converged", 13.0, 18.0), 2: ("error", None, None)})
    ax = curve_figure(sweep_data(out)).axes[0]
    marks = {line.get_label(): line for line in ax.get_lines()}
    np.testing.assert_array_equal(marks["static capacity"].get_xdata(), [30.0, 40.0])
    np.testing.assert_array_equal(marks["static capacity"].get_ydata(), [14.0, 18.0])
    np.testing.assert_array_equal(marks["unreachable (bad input at the point)"].get_xdata(), [50.0])
    assert ax.get_xlabel() == "actuators.track.K1"


# Goal x (first, slowest) by y; the y = 0.6 column is out of reach, x = 1.6 is infeasible at y = 0.
XS, YS = [0.6, 1.1, 1.6], [-0.2, 0.0, 0.2, 0.6]


def map_rows():
    rows = {}
    for k, (x, y) in enumerate(itertools.product(XS, YS)):
        if y == 0.6:
            rows[k] = ("error", None, None)
        elif x == 1.6 and y == 0.0:
            rows[k] = ("infeasible", 0.0, CAPACITY)
        elif not (x == 1.6 and y == 0.2):  # not solved yet
            rows[k] = ("converged", 18.0 - 8.0 * (x - 0.6) - y, CAPACITY)
    return rows


@pytest.fixture
def goal_sweep(tmp_path):
    return write_sweep(tmp_path / "goal", {"goal.position.x": XS, "goal.position.y": YS}, map_rows())


def test_map_data_on_the_grid(goal_sweep):
    data = sweep_data(goal_sweep)
    assert data.payload.shape == (3, 4)
    np.testing.assert_allclose(data.payload[:, :3], [[18.2, 18.0, 17.8], [14.2, 14.0, 13.8],
                                                     [10.2, np.nan, np.nan]])
    assert np.isnan(data.payload[:, 3]).all()
    assert list(data.status[2]) == ["converged", "infeasible", "missing", "error"]


def test_map_png(goal_sweep):
    paths = write_sweep_plots(goal_sweep)
    assert paths == [goal_sweep / "payload_map.png"]
    assert paths[0].stat().st_size > 10_000
    assert png_size(paths[0]) == (round(MAP_SIZE[0] * DPI), round(MAP_SIZE[1] * DPI))
    grey = (pixels(paths[0]) == UNREACHABLE_GREY).all(axis=2)
    assert grey.mean() > 0.05  # the unreachable column, a quarter of the axes, is grey


def test_plot_command_on_a_sweep_folder(goal_sweep, capsys):
    (goal_sweep / "payload_map.png").unlink(missing_ok=True)
    assert main(["plot", str(goal_sweep)]) == 0
    assert f"wrote {goal_sweep / 'payload_map.png'}" in capsys.readouterr().out
    assert (goal_sweep / "payload_map.png").stat().st_size > 0


def test_three_fields_have_no_figure(tmp_path, capsys):
    out = write_sweep(tmp_path / "three", {"time": [2.0, 2.2], "goal.position.x": [1.0, 1.2],
                                           "goal.position.y": [0.0, 0.2]}, {0: ("converged", 10.0, CAPACITY)})
    assert write_sweep_plots(out) == []
    assert not list(out.glob("*.png"))
    assert main(["plot", str(out)]) == 0
    assert "no figure" in capsys.readouterr().err


def test_labels_and_edges():
    assert field_label("time") == "motion time T [s]"
    assert field_label("goal.position.x") == "goal.position.x [m]"
    assert field_label("actuators.track.K2") == "actuators.track.K2"
    np.testing.assert_allclose(cell_edges(np.array([0.0, 1.0, 3.0])), [-0.5, 0.5, 2.0, 4.0])
