"""Tip-over in the Meshcat scene and the figures: the support polygon riding with the base, the ZMP in it."""

import numpy as np
import pytest

from conftest import write_task
from test_tipover import MAST, cart_task
from test_viz_html import commands

from dlcc import load_result, solve
from dlcc.problem import resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task
from dlcc.tipover import inset_polygon
from dlcc.viz.meshcat_view import FPS, ZMP_RADIUS, write_html
from dlcc.viz.plots import write_plots

MARGIN = 0.02
KNOTS, TIME = 15, 2.0  # a knot every 4 animation frames
NODE = "/meshcat/dlcc/tipover"


def mast_task(tipover=True):
    """The mast cart turning while it drives, tip-over checked with a 2 cm margin."""
    return cart_task(goal=(0.8, 0.3, 1.2), time=TIME, knots=KNOTS, frame="mast_top",
                     **({"tipover": {"margin": MARGIN}} if tipover else {}))


@pytest.fixture(scope="module")
def tipped(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("tipped")
    result = solve(str(MAST), write_task(tmp, mast_task()), log=None)
    assert result.converged and result.verified, result.message  # verification re-reads the description
    return result.save(tmp / "result")


def matrix(command) -> np.ndarray:
    """The 4x4 transform of a set_transform command (Meshcat sends it column-major)."""
    return np.array(command["matrix"]).reshape(4, 4).T


def points(command) -> np.ndarray:
    """The vertices (k, 3) of a set_object command's line."""
    ext = command["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
    return np.frombuffer(ext.data, np.float32).reshape(-1, 3).astype(float)


def knot_pose(table, k) -> np.ndarray:
    """The root frame's world transform at knot k, from the base's joint columns."""
    c, s = np.cos(table["q_base_yaw"][k]), np.sin(table["q_base_yaw"][k])
    M = np.eye(4)
    M[:2, :2] = [[c, -s], [s, c]]
    M[:2, 3] = table["q_base_x"][k], table["q_base_y"][k]
    return M


def knot_zmp(table, k, z) -> np.ndarray:
    return (knot_pose(table, k) @ [table["zmp_x"][k], table["zmp_y"][k], z, 1.0])[:3]


def test_result_describes_the_support_polygon(tipped):
    """result.json holds the polygon the solve used and the floor's height, both in the root frame."""
    result = load_result(tipped)
    base = result.problem["base"]
    task = parse_task(mast_task())
    support = resolve(load_robot(MAST, task), task).support
    np.testing.assert_allclose(base["support_polygon"], support.vertices, atol=1e-12)
    assert base["floor_z_m"] == pytest.approx(support.z) and base["tipover"] == {"margin": MARGIN}
    inset = inset_polygon(support.vertices, MARGIN)
    np.testing.assert_allclose(support.margins(inset), MARGIN, atol=1e-12)  # every vertex on two moved edges


def test_still_page_places_polygon_and_zmp(tipped, tmp_path):
    """At a knot's time the polygon sits at the base's pose, the ZMP at that pose applied to
    (zmp_x, zmp_y)."""
    result = load_result(tipped)
    table, base = result.trajectory, result.problem["base"]
    z = base["floor_z_m"]
    k = 6
    cmds = commands(write_html(tipped, tmp_path / "still.html", at_time=float(table["time"][k])).read_text())
    transforms = {c["path"]: matrix(c) for c in cmds if c["type"] == "set_transform"}
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    assert {p for p in objects if p.startswith(NODE)} == {f"{NODE}/base/support polygon",
                                                          f"{NODE}/base/margin polygon", f"{NODE}/ZMP",
                                                          f"{NODE}/ZMP path"}
    pose = transforms[f"{NODE}/base"]
    np.testing.assert_allclose(pose, knot_pose(table, k), atol=1e-9)
    np.testing.assert_allclose(pose[:3, 3], [table[f"base_{a}"][k] for a in "xyz"], atol=1e-9)

    polygon = np.column_stack([base["support_polygon"], np.full(len(base["support_polygon"]), z)])
    loop = objects[f"{NODE}/base/support polygon"]
    assert loop["object"]["object"]["type"] == "LineLoop"
    world = points(loop) @ pose[:3, :3].T + pose[:3, 3]
    np.testing.assert_allclose(world, polygon @ knot_pose(table, k)[:3, :3].T + knot_pose(table, k)[:3, 3],
                               atol=1e-6)
    inset = points(objects[f"{NODE}/base/margin polygon"])
    np.testing.assert_allclose(inset, np.column_stack([inset_polygon(polygon[:, :2], MARGIN), polygon[:, 2]]),
                               atol=1e-6)

    ball = objects[f"{NODE}/ZMP"]["object"]["geometries"][0]
    assert ball["type"] == "SphereGeometry" and ball["radius"] == pytest.approx(ZMP_RADIUS)
    np.testing.assert_allclose(transforms[f"{NODE}/ZMP"][:3, 3], knot_zmp(table, k, z), atol=1e-9)
    path = points(objects[f"{NODE}/ZMP path"])
    np.testing.assert_allclose(path[::4], [knot_zmp(table, j, z) for j in range(KNOTS + 1)], atol=1e-6)
    assert not any(c["type"] == "set_animation" for c in cmds)


def test_animation_moves_polygon_and_zmp(tipped, tmp_path):
    """Every fourth animation frame is a knot: the base node and the ZMP are where the knot puts them."""
    result = load_result(tipped)
    table, z = result.trajectory, result.problem["base"]["floor_z_m"]
    cmds = commands(write_html(tipped, tmp_path / "played.html").read_text())
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    tracks = {(a["path"], t["name"]): [key["value"] for key in t["keys"]]
              for a in anim["animations"] for t in a["clip"]["tracks"]}
    frames = round(TIME * FPS) + 1
    keys = ((f"{NODE}/base", ".position"), (f"{NODE}/base", ".quaternion"), (f"{NODE}/ZMP", ".position"))
    base_at, turn, zmp_at = (np.array(tracks[key]) for key in keys)
    assert len(base_at) == len(zmp_at) == frames
    knots = range(KNOTS + 1)
    np.testing.assert_allclose(base_at[::4], [knot_pose(table, j)[:3, 3] for j in knots], atol=1e-9)
    half = np.asarray(table["q_base_yaw"]) / 2
    quaternion = np.column_stack([0 * half, 0 * half, np.sin(half), np.cos(half)])  # x, y, z, w
    np.testing.assert_allclose(np.abs(np.sum(turn[::4] * quaternion, axis=1)), 1.0, atol=1e-9)
    np.testing.assert_allclose(zmp_at[::4], [knot_zmp(table, j, z) for j in knots], atol=1e-9)
    assert np.ptp(table["q_base_yaw"]) > 1.0  # the base turns: the yaw is tested, not only the shift


def test_no_tipover_draws_no_polygon(solved, tmp_path):
    """A result without tip-over draws no tip-over node."""
    cmds = commands(write_html(solved, tmp_path / "plain.html", at_time=0.0).read_text())
    assert not any("tipover" in c["path"] for c in cmds)


def test_zmp_margin_figure_only_with_tipover(tipped, solved):
    names = [p.name for p in write_plots(tipped)]
    assert names[:4] == ["payload_iterations.png", "joints.png", "paths.png", "zmp_margin.png"]
    assert (tipped / "zmp_margin.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tipped / "zmp_margin.png").stat().st_size > 10_000
    assert "zmp_margin.png" not in [p.name for p in write_plots(solved)]
    assert not (solved / "zmp_margin.png").exists()
