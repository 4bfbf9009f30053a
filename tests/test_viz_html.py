"""The Meshcat scene of a solved result (dlcc.viz.meshcat_view), checked in a headless browser."""

import base64
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

from dlcc import InputError
from dlcc.viz.meshcat_view import (FPS, configurations, frame_times, load_scene, payload_radius, placements,
                                   visuals, write_html)
from dlcc.viz.model import absolute_meshes, resolve_mesh

ROOT = Path(__file__).resolve().parent.parent
PUMA = ROOT / "models" / "puma_track.urdf.xacro"
CHROMIUM = "/usr/bin/chromium"
LINK_ORANGE = np.array([0.95, 0.55, 0.10])
# The only URLs a self-contained page may name: XML namespaces, which are never fetched.
NAMESPACES = {"http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg"}


@pytest.fixture(scope="module")
def page(solved) -> Path:
    return write_html(solved, solved / "scene.html")


def commands(html: str) -> list[dict]:
    """The Meshcat commands inlined in a static page."""
    blobs = re.findall(r'data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"', html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def test_page_is_self_contained(page):
    html = page.read_text()
    assert 500_000 < len(html) < 3_000_000
    assert "MeshCat.Viewer" in html
    assert set(re.findall(r"https?://[^\s\"'<>)]+", html)) <= NAMESPACES
    assert not re.search(r"<(script|link|img)[^>]*\s(src|href)\s*=", html)


def test_scene_holds_robot_payload_paths_and_animation(solved, page):
    scene = load_scene(solved)
    cmds = commands(page.read_text())
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    robot = [p for p in objects if p.startswith("/meshcat/dlcc/robot/")]
    assert len(robot) == len(scene.geometry.geometryObjects) == 7
    for name in ("load_optimal", "load_initial", "base"):
        assert objects[f"/meshcat/dlcc/paths/{name}"]["object"]["object"]["type"] == "Line"
    ball = objects["/meshcat/dlcc/payload"]["object"]["geometries"][0]
    assert ball["type"] == "SphereGeometry"
    assert ball["radius"] == pytest.approx(payload_radius(scene.result.payload_kg))

    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    T = scene.duration
    assert anim["options"]["play"] is True
    tracked = {a["path"] for a in anim["animations"]}
    assert tracked == {"/meshcat/dlcc/payload"} | {p.rsplit("/", 1)[0] for p in robot}
    for a in anim["animations"]:
        clip = a["clip"]
        assert clip["fps"] == pytest.approx(FPS, rel=0.05)
        for track in clip["tracks"]:
            keys = [k["time"] for k in track["keys"]]
            assert len(keys) == round(T * FPS) + 1
            # three.js plays key k at time k / fps: the last one must land on T.
            assert keys[-1] / clip["fps"] == pytest.approx(T, abs=1e-9)
            assert np.all(np.diff(keys) > 0)


def test_kinematics_follow_the_trajectory(solved):
    scene = load_scene(solved)
    t = scene.result.trajectory
    for k in (0, len(t["time"]) // 2, -1):
        q = configurations(scene, [t["time"][k]])[0]
        _, payload = placements(scene, q)
        np.testing.assert_allclose(payload, [t[f"payload_{a}"][k] for a in "xyz"], atol=1e-9)
        waist = scene.model.joints[scene.model.getJointId("waist")]
        assert waist.nq == 2
        assert np.arctan2(q[waist.idx_q + 1], q[waist.idx_q]) == pytest.approx(t["q_waist"][k], abs=1e-12)
    times, fps = frame_times(scene.duration)
    assert times[0] == 0 and times[-1] == scene.duration and np.allclose(np.diff(times), 1 / fps)


def test_payload_ball_grows_with_mass():
    r = [payload_radius(m) for m in (0.0, 0.1, 1.0, 3.0, 10.0, 30.0)]
    assert r[0] == r[1] > 0.0  # a light payload still shows
    assert all(b > a for a, b in zip(r[1:], r[2:]))
    assert payload_radius(8.0) == pytest.approx(2 * payload_radius(1.0))  # a ball: radius ~ mass^(1/3)


def test_at_time_outside_the_motion_is_an_input_error(solved, tmp_path):
    with pytest.raises(InputError, match="at_time"):
        write_html(solved, tmp_path / "x.html", at_time=99.0)


def write_cube_meshes(folder: Path) -> None:
    """A unit cube as binary STL and as OBJ."""
    v = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)], np.float32)
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    folder.mkdir(parents=True)
    tri = np.zeros(len(f), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    tri["v"] = v[f]
    (folder / "cube.stl").write_bytes(b"\0" * 80 + np.uint32(len(f)).tobytes() + tri.tobytes())
    lines = [f"v {a} {b} {c}" for a, b, c in v] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
    (folder / "cube.obj").write_text("\n".join(lines) + "\n")


def test_meshes_resolve_through_package_and_relative_paths(tmp_path):
    pkg = tmp_path / "ws" / "cube_description"
    write_cube_meshes(pkg / "meshes")
    (pkg / "urdf").mkdir()
    urdf = """<robot name="cubes">
      <link name="base"><visual><geometry><mesh filename="package://cube_description/meshes/cube.stl"
        scale="0.2 0.2 0.2"/></geometry></visual></link>
      <link name="arm"><visual><origin xyz="0 0 0.3"/>
        <geometry><mesh filename="../meshes/cube.obj"/></geometry></visual>
        <visual><geometry><mesh filename="package://cube_description/meshes/absent.stl"/></geometry></visual>
      </link>
      <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"""
    model_dir = pkg / "urdf"
    stl = pkg / "meshes" / "cube.stl"
    assert resolve_mesh("package://cube_description/meshes/cube.stl", model_dir) == stl
    assert resolve_mesh("../meshes/cube.obj", model_dir) == pkg / "meshes" / "cube.obj"
    assert resolve_mesh(f"file://{pkg}/meshes/cube.obj", model_dir) == pkg / "meshes" / "cube.obj"
    assert resolve_mesh("package://other_pkg/cube.stl", model_dir) is None
    text, missing = absolute_meshes(urdf, model_dir)
    assert missing == ["package://cube_description/meshes/absent.stl"]
    model = pin.buildModelFromXML(text)
    geometry = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
    drawn = visuals(geometry)
    assert [v.obj.geometry.mesh_format for v in drawn] == ["stl", "obj"]
    np.testing.assert_allclose(np.diag(drawn[0].local)[:3], [0.2, 0.2, 0.2])
    # The bounding box is the scaled cube's.
    np.testing.assert_allclose(drawn[0].corners.max(axis=0), [0.1, 0.1, 0.1], atol=1e-6)


# --- in a real browser ---------------------------------------------------------------------------

def chromium() -> str:
    if os.path.exists(CHROMIUM):
        return CHROMIUM
    if os.environ.get("CI"):
        pytest.fail(f"{CHROMIUM} is missing on CI; install it (apt-get install -y chromium).")
    pytest.skip(f"{CHROMIUM} is not installed")


# Software WebGL draws every frame of the virtual time on the CPU: a small window keeps a loaded
# machine well inside the timeout.
WIDTH, HEIGHT = 480, 360


def screenshot(html: Path, png: Path, budget_ms: int = 3000) -> np.ndarray:
    """Render ``html`` offline in headless Chromium (software WebGL) and return its RGB pixels."""
    profile = png.with_suffix(".profile")
    args = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-dev-shm-usage", "--hide-scrollbars", f"--user-data-dir={profile}",
            "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            # No name resolves: the page must draw without the network.
            "--host-resolver-rules=MAP * ~NOTFOUND",
            f"--window-size={WIDTH},{HEIGHT}", f"--virtual-time-budget={budget_ms}", f"--screenshot={png}",
            html.resolve().as_uri()]
    # A headless run now and then hangs past its virtual-time budget; a fresh profile does not.
    for attempt in range(2):
        try:
            subprocess.run(args, capture_output=True, timeout=90, check=False)
            break
        except subprocess.TimeoutExpired:
            if attempt:
                raise
        finally:
            shutil.rmtree(profile, ignore_errors=True)
    assert png.is_file(), "chromium wrote no screenshot"
    try:
        from PIL import Image
    except ImportError:
        import matplotlib.image

        return np.asarray(matplotlib.image.imread(png)[..., :3] * 255, dtype=np.uint8)
    return np.asarray(Image.open(png).convert("RGB"))


def orange(pixels: np.ndarray) -> np.ndarray:
    """Pixels of the links' orange under any shading: its hue, saturated and not dark."""
    rgb = pixels.astype(float)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    ratio_rg, ratio_bg = LINK_ORANGE[1] / LINK_ORANGE[0], LINK_ORANGE[2] / LINK_ORANGE[1]
    hue = np.abs(g / np.maximum(r, 1) - ratio_rg) < 0.12
    return (r > 100) & hue & (b / np.maximum(g, 1) < 2.5 * ratio_bg)


def distinct_colors(pixels: np.ndarray) -> int:
    rgb = pixels.astype(np.uint32)
    return len(np.unique(rgb[..., 0] << 16 | rgb[..., 1] << 8 | rgb[..., 2]))


@pytest.fixture(scope="module")
def shots(solved, tmp_path_factory):
    """Screenshots of the still poses at t = 0 and t = T, and of the animation after it ended."""
    out = tmp_path_factory.mktemp("shots")
    T = float(np.asarray(load_scene(solved).duration))
    pages = {"start": write_html(solved, out / "start.html", at_time=0.0),
             "end": write_html(solved, out / "end.html", at_time=T),
             "played": write_html(solved, out / "played.html")}
    budget = {"start": 3000, "end": 3000, "played": int(1000 * T) + 2000}
    return {k: screenshot(p, out / f"{k}.png", budget[k]) for k, p in pages.items()}


def test_robot_is_drawn_and_framed(shots):
    for name in ("start", "end"):
        pixels = shots[name]
        assert pixels.shape == (HEIGHT, WIDTH, 3)
        assert distinct_colors(pixels) > 500, name
        mask = orange(pixels)
        assert mask.sum() > 700, (name, mask.sum())
        rows, cols = np.nonzero(mask)
        # The arm is in view, not cut by the image border, and not a speck.
        assert rows.min() > 5 and rows.max() < HEIGHT - 5 and cols.min() > 5 and cols.max() < WIDTH - 5, name
        assert rows.max() - rows.min() > 72, name


def test_two_times_give_two_pictures(shots):
    start, end = shots["start"].astype(int), shots["end"].astype(int)
    changed = (np.abs(start - end).max(axis=2) > 40).mean()
    assert changed > 0.02, changed
    # The base rides the track about 1 m along x: the arm moves across the picture.
    shift = np.nonzero(orange(shots["end"]))[1].mean() - np.nonzero(orange(shots["start"]))[1].mean()
    assert abs(shift) > 36, shift


def test_animation_plays_to_the_goal_pose(shots):
    played, end, start = (shots[k].astype(int) for k in ("played", "end", "start"))
    assert (np.abs(played - end).max(axis=2) > 40).mean() < 0.002
    assert (np.abs(played - start).max(axis=2) > 40).mean() > 0.02


# --- stock meshes found with no environment set up ----------------------------------------------

PANDA = ROOT / "models" / "panda_rail.urdf"
PANDA_TASK = ROOT / "tests" / "tasks" / "panda_rail_joints.yaml"


def test_package_paths_from_ros_and_ament(tmp_path, monkeypatch):
    """A package is found on ROS_PACKAGE_PATH (<root>/pkg) and AMENT_PREFIX_PATH (<prefix>/share/pkg)."""
    ros, ament = tmp_path / "ros", tmp_path / "ament"
    write_cube_meshes(ros / "ros_pkg" / "meshes")
    write_cube_meshes(ament / "share" / "ament_pkg" / "meshes")
    model_dir = tmp_path / "elsewhere"
    model_dir.mkdir()
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(ros))
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(ament))
    assert resolve_mesh("package://ros_pkg/meshes/cube.stl", model_dir) == ros / "ros_pkg/meshes/cube.stl"
    assert resolve_mesh("package://ament_pkg/meshes/cube.obj", model_dir) == \
        ament / "share/ament_pkg/meshes/cube.obj"
    monkeypatch.delenv("ROS_PACKAGE_PATH")
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    assert resolve_mesh("package://ros_pkg/meshes/cube.stl", model_dir) is None
    # example-robot-data's meshes, by its own package name and by a robot's description package.
    link0 = resolve_mesh("package://example-robot-data/robots/panda_description/meshes/visual/link0.dae",
                         model_dir)
    assert link0 is not None and link0.is_file()
    assert resolve_mesh("package://panda_description/meshes/visual/link0.dae", model_dir) == link0


def test_a_missing_mesh_is_named_once(tmp_path):
    """Two visuals of one absent mesh: one warning line, naming it once and where it was sought."""
    pkg = tmp_path / "ws" / "cube_description"
    write_cube_meshes(pkg / "meshes")
    urdf = """<robot name="cubes">
      <link name="a"><visual><geometry><mesh filename="package://cube_description/meshes/absent.stl"/>
        </geometry></visual></link>
      <link name="b"><visual><geometry><mesh filename="package://cube_description/meshes/absent.stl"/>
        </geometry></visual></link>
      <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
    </robot>"""
    from dlcc.viz.model import missing_meshes_message

    _, missing = absolute_meshes(urdf, pkg / "urdf")
    assert missing == ["package://cube_description/meshes/absent.stl"]
    line = missing_meshes_message(missing, pkg / "urdf")
    assert "\n" not in line and line.count("absent.stl") == 1 and str(pkg) in line


def test_missing_meshes_are_one_plain_note_with_their_count(solved, tmp_path, capsys):
    """A result whose model names five absent meshes draws without them and says so in one line on stderr,
    `dlcc: note: ...`, counting them and naming the first three with where they were looked for (no
    Python warning with dlcc's file and line)."""
    import json
    import warnings

    model = tmp_path / "puma_meshes.urdf.xacro"
    absent = "".join(f'<visual><geometry><mesh filename="package://absent_description/meshes/part{k}.stl"/>'
                     "</geometry></visual>" for k in range(5))
    model.write_text(PUMA.read_text().replace('<link name="column">', '<link name="column">' + absent, 1))
    folder = tmp_path / "result"
    shutil.copytree(solved, folder)
    data = json.loads((folder / "result.json").read_text())
    data["problem"]["model"] = str(model)
    (folder / "result.json").write_text(json.dumps(data))
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene = load_scene(folder)
    assert len(scene.visuals) == 7  # the PUMA's own
    err = capsys.readouterr().err
    assert err == ("dlcc: note: 5 mesh files not found, their visuals left out: "
                   + ", ".join(f"package://absent_description/meshes/part{k}.stl" for k in range(3))
                   + ' and 2 more (no folder of package "absent_description" next to the model, in example-robot-data, '
                   "on ROS_PACKAGE_PATH or on AMENT_PREFIX_PATH). Install the package that holds them or add its "
                   "folder to ROS_PACKAGE_PATH.\n")


def test_a_shape_meshcat_does_not_draw_is_one_plain_note(capsys):
    """A capsule is left out of the page with one line on stderr naming it; a box is drawn."""
    import warnings

    import coal

    geometry = pin.GeometryModel()
    geometry.addGeometryObject(pin.GeometryObject("pill", 0, pin.SE3.Identity(), coal.Capsule(0.1, 0.2)))
    geometry.addGeometryObject(pin.GeometryObject("crate", 0, pin.SE3.Identity(), coal.Box(0.1, 0.2, 0.3)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert [v.name for v in visuals(geometry)] == ["crate"]
    assert capsys.readouterr().err == ('dlcc: note: 1 visual with a shape Meshcat does not draw (boxes, cylinders, '
                                       'spheres and .obj/.dae/.stl meshes) left out: "pill" (Capsule).\n')


@pytest.fixture(scope="module")
def panda_page(tmp_path_factory):
    """The Panda rail solved and drawn with neither ROS_PACKAGE_PATH nor AMENT_PREFIX_PATH set."""
    import contextlib
    import io
    import warnings

    from dlcc import solve

    saved = {k: os.environ.pop(k) for k in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH") if k in os.environ}
    try:
        out = tmp_path_factory.mktemp("panda")
        result = solve(str(PANDA), PANDA_TASK, log=None, knots=10, check=False)
        assert result.trajectory
        folder = result.save(out / "result")
        with contextlib.redirect_stderr(io.StringIO()) as err, warnings.catch_warnings():
            warnings.simplefilter("error")
            page = write_html(folder, out / "still.html", at_time=0.0)
        assert "dlcc: note:" not in err.getvalue(), err.getvalue()  # a missing mesh would say so
        return page
    finally:
        os.environ.update(saved)


def test_panda_page_embeds_the_stock_meshes(panda_page):
    cmds = commands(panda_page.read_text())
    meshes = [c["object"]["geometries"][0] for c in cmds if c["type"] == "set_object"
              and c["path"].startswith("/meshcat/dlcc/robot/")]
    dae = [g for g in meshes if g.get("format") == "dae"]
    assert len(dae) == 11  # link0-7, the hand and the two fingers
    assert all(len(g["data"]) > 10_000 for g in dae)


def test_panda_meshes_are_drawn(panda_page, tmp_path):
    """The Panda's white links fill a large area of the picture, below the bright top of the sky."""
    pixels = screenshot(panda_page, tmp_path / "panda.png", 4000)
    assert distinct_colors(pixels) > 800
    rgb = pixels.astype(int)
    white = (rgb.max(axis=2) - rgb.min(axis=2) <= 5) & (rgb.min(axis=2) >= 225)
    white[: HEIGHT // 4] = False  # the background's top is near white too; lower down it is blue-grey
    assert white.sum() > 600, white.sum()
    rows = np.nonzero(white)[0]
    assert rows.max() - rows.min() > 40
