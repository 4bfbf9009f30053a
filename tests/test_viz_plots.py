"""The PNG figures of a solved result (dlcc.viz.plots)."""

from pathlib import Path

import numpy as np
import pytest

from dlcc import InputError, load_result, solve
from dlcc.viz.plots import (actuated_joints, joint_kinds, payload_figure, torque_bounds, torque_figure,
                            write_plots)

ROOT = Path(__file__).resolve().parent.parent
PUMA = ROOT / "models" / "puma_track.urdf.xacro"
PAPER_K = {"track": (40.62, 6.15), "waist": (10.02, 1.75), "shoulder": (30.0, 4.68)}
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def written(solved):
    return write_plots(solved)


def read_png(path: Path) -> np.ndarray:
    try:
        from PIL import Image
    except ImportError:
        import matplotlib.image

        return np.asarray(matplotlib.image.imread(path)[..., :3] * 255, dtype=np.uint8)
    return np.asarray(Image.open(path).convert("RGB"))


def distinct_colors(pixels: np.ndarray) -> int:
    rgb = pixels.astype(np.uint32)
    return len(np.unique(rgb[..., 0] << 16 | rgb[..., 1] << 8 | rgb[..., 2]))


def test_one_png_per_topic(solved, written):
    expected = {"payload_iterations.png", "joints.png", "paths.png",
                "torque_track.png", "torque_waist.png", "torque_shoulder.png", "torque_elbow.png"}
    assert [p.name for p in written][:3] == ["payload_iterations.png", "joints.png", "paths.png"]
    assert {p.name for p in written} == expected
    assert len(written) == len(expected)
    assert {p.name for p in solved.glob("*.png")} == expected


def test_pngs_are_valid_and_drawn(written):
    for path in written:
        raw = path.read_bytes()
        assert raw[:8] == PNG_SIGNATURE, path.name
        width, height = int.from_bytes(raw[16:20], "big"), int.from_bytes(raw[20:24], "big")
        assert 600 <= width <= 2000 and 400 <= height <= 2000, (path.name, width, height)
        assert 10_000 < len(raw) < 1_000_000, (path.name, len(raw))
        pixels = read_png(path)
        assert pixels.shape == (height, width, 3)
        inked = (pixels.min(axis=2) < 200).mean()
        assert 0.01 < inked < 0.5, (path.name, inked)
        assert distinct_colors(pixels) > 50, path.name


def test_torque_bounds_are_the_torque_speed_lines(solved):
    result = load_result(solved)
    assert set(actuated_joints(result)) == {"track", "waist", "shoulder", "elbow"}
    t = result.trajectory
    for joint, (K1, K2) in PAPER_K.items():
        K = result.problem["actuators"][joint]
        assert (K["K1"], K["K2"]) == (K1, K2)
        time, lower, upper = torque_bounds(result, joint)
        qd = t[f"qd_{joint}"]
        np.testing.assert_array_equal(time, t["time"])
        np.testing.assert_allclose(lower, -K1 - K2 * qd, rtol=0, atol=1e-9)
        np.testing.assert_allclose(upper, K1 - K2 * qd, rtol=0, atol=1e-9)
        # Both ends are rest states (qd = 0), where the bounds are the stall torque.
        assert abs(qd[0]) < 1e-9 and abs(qd[-1]) < 1e-9
        np.testing.assert_allclose([lower[0], upper[0], lower[-1], upper[-1]], [-K1, K1, -K1, K1], atol=1e-9)
        assert np.ptp(upper) > 0.1  # the bounds move with the speed, they are not constants


def test_torque_figure_draws_those_bounds_and_units(solved):
    """The figure draws exactly the bound curves of torque_bounds, in the joint's units."""
    result = load_result(solved)
    kinds = joint_kinds(result, solved)
    assert kinds["track"] == "prismatic" and kinds["shoulder"] == "revolute"
    assert result.problem["transcription"] == "rk4"  # torques at every knot, linear between
    for joint, unit in (("track", "[N]"), ("waist", "[N*m]"), ("shoulder", "[N*m]")):
        fig = torque_figure(result, joint, kinds)
        ax = fig.axes[0]
        assert ax.get_ylabel().endswith(unit) and ax.get_xlabel() == "time [s]"
        lines = {l.get_label(): l.get_data() for l in ax.lines}
        t, lower, upper = torque_bounds(result, joint)
        drawn_upper = next(v for k, v in lines.items() if k.startswith("upper"))
        drawn_lower = next(v for k, v in lines.items() if k.startswith("lower"))
        drawn_tau = next(v for k, v in lines.items() if k.startswith("torque"))
        np.testing.assert_array_equal(drawn_upper[1], upper)
        np.testing.assert_array_equal(drawn_lower[1], lower)
        np.testing.assert_array_equal(drawn_upper[0], t)
        tau = drawn_tau[1]
        assert len(tau) == len(t)
        assert np.all(tau <= upper + 1e-6) and np.all(tau >= lower - 1e-6)


def test_a_transmission_does_not_hide_a_joints_type():
    """ROS URDFs name each actuated joint again inside a <transmission>, without a type: the rail
    stays prismatic (its torques in N, its positions in m)."""
    from dlcc.viz.model import joint_types

    urdf = """<robot name="r"><link name="world"/><link name="cart"/>
      <joint name="rail" type="prismatic"><parent link="world"/><child link="cart"/>
        <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="10" velocity="1"/></joint>
      <transmission name="t"><type>transmission_interface/SimpleTransmission</type>
        <joint name="rail"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
      </transmission></robot>"""
    assert joint_types(urdf) == {"rail": "prismatic"}


def test_rejected_steps_are_marked(solved):
    result = load_result(solved)
    fig = payload_figure(result)
    assert not any(line.get_label().startswith("rejected") for line in fig.axes[0].lines)
    result.iterations[2]["accepted"] = False
    fig = payload_figure(result)
    marks = [line for line in fig.axes[0].lines if line.get_label().startswith("rejected")]
    assert len(marks) == 1
    np.testing.assert_array_equal(marks[0].get_xdata(), [result.iterations[2]["iteration"]])
    assert fig.axes[0].get_ylabel() == "payload [kg]"


def test_infeasible_result_has_nothing_to_plot(tmp_path):
    result = solve(str(PUMA), ROOT / "tasks" / "puma_paper.yaml", log=None)
    assert result.status == "infeasible" and not result.trajectory
    out = result.save(tmp_path / "infeasible")
    with pytest.raises(InputError, match="no trajectory to plot"):
        write_plots(out)
    assert not list(out.glob("*.png"))


def test_a_straight_path_keeps_readable_axes(solved):
    """A load moving along x only (y and z constant to 1e-7) still gets axes spanning a fair share of
    its travel, equal in scale: the equal aspect widens the data limits, not the axes' box."""
    from dlcc.viz.plots import paths_figure

    result = load_result(solved)
    for table in (result.trajectory, result.initial_trajectory):
        for key in ("payload_y", "payload_z", "base_y", "base_z"):
            table[key] = np.asarray(table[key]) * 0.0 + 0.3 + 1e-7 * np.linspace(0, 1, len(table[key]))
    top, side = paths_figure(result).axes[:2]
    for ax in (top, side):
        ax.figure.canvas.draw()
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        assert y1 - y0 > 0.2 * (x1 - x0) and y0 < 0.3 < y1
