"""Meshcat view of a result: the robot, its payload and paths, and the optimal motion.

:func:`write_html` writes a self-contained page (the viewer's JavaScript and the scene are
inlined, so it opens offline from disk); :func:`serve` plays the same scene from a local Meshcat
server. Both draw through :func:`draw`, so they show the same thing. The page needs no server:
:class:`StaticWindow` keeps the scene as Meshcat's server would and writes the page it would.
"""

from __future__ import annotations

import contextlib
import io
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import coal
import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np
import pinocchio as pin
import umsgpack  # Meshcat's own message packer (one of its dependencies)
from meshcat.animation import Animation
from meshcat.servers.tree import SceneTree, find_node, walk
from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

from ..errors import InputError
from ..result import Result, load_result, write_atomic
from ..robot import set_value
from ..urdf import build_model, declare_world, frame_id
from .model import (SHOWN_MESHES, absolute_meshes, missing_meshes_message, model_file, require_trajectory,
                    result_urdf)

FPS = 30.0  # animation frame rate [1/s]
PAYLOAD_DENSITY = 7850.0  # [kg/m^3]: the payload is drawn as a steel ball of its mass
PAYLOAD_MIN_RADIUS = 0.025  # [m]: a light or zero payload still shows
ROOT = "dlcc"
COLORS = {"payload": 0x9E0142, "load_optimal": 0x1A9850, "load_initial": 0x5A5A5A,
          "base": 0x7B3294, "target": 0x202020,
          "support": 0x2166AC, "margin": 0x4EB3D3, "zmp": 0xE7298A}
ZMP_RADIUS = 0.8 * PAYLOAD_MIN_RADIUS  # [m]
# The support polygon and the ZMP lie under the base: drawn last and through the robot.
ON_TOP = {"transparent": True, "depthTest": False}
BACKGROUND = ([0.97, 0.97, 0.98], [0.72, 0.76, 0.82])  # top, bottom (RGB in [0, 1])
CAMERA_DIRECTION = np.array([-0.5, -1.0, 0.6])  # from the scene's centre, world frame
CAMERA_FOV_DEG = 40.0  # vertical field of view; narrower than Meshcat's 75 deg to keep verticals upright
GRID_SCALE = 0.2  # Meshcat's 20 m grid of 0.5 m cells becomes 4 m of 0.1 m cells
MESH_LOADERS = {".obj": mg.ObjMeshGeometry.from_file, ".dae": mg.DaeMeshGeometry.from_file,
                ".stl": mg.StlMeshGeometry.from_file}
# three.js cylinders run along y, URDF cylinders along z.
CYLINDER_TO_Z = mtf.rotation_matrix(np.pi / 2, [1, 0, 0])


@dataclass
class Visual:
    """One visual element of the robot.

    Attributes:
        name: Meshcat node under ``dlcc/robot``.
        index: Index of its pinocchio geometry object.
        obj: The Meshcat mesh (geometry and material).
        local: Fixed transform from the geometry frame to the mesh (axis, scale).
        corners: The 8 corners of its bounding box in the geometry frame (8, 3) [m].
    """

    name: str
    index: int
    obj: mg.Mesh
    local: np.ndarray
    corners: np.ndarray


@dataclass
class Scene:
    """A result with the kinematic and visual model of its robot."""

    result: Result
    model: pin.Model
    geometry: pin.GeometryModel
    visuals: list[Visual]
    q_ref: np.ndarray
    payload_frame: int

    @property
    def duration(self) -> float:
        """Motion time T [s]."""
        return float(self.result.trajectory["time"][-1])


def load_scene(out_dir: Path) -> Scene:
    """Read a result folder and build the robot of its model file.

    Raises:
        InputError: No result, no trajectory, or the model file cannot be found or built.
    """
    out = Path(out_dir)
    result = load_result(out)
    require_trajectory(result, out, "animate")
    urdf, model_dir = result_urdf(result, out)
    urdf, missing = absolute_meshes(declare_world(urdf), model_dir)
    if missing:
        note(missing_meshes_message(missing, model_dir))
    model = build_model(urdf, str(model_file(result, out)))
    try:
        geometry = pin.buildGeomFromUrdfString(model, urdf, pin.GeometryType.VISUAL)
    except Exception as exc:  # pinocchio raises RuntimeError/ValueError for any bad file
        raise InputError(f"the robot of the result could not be built for viewing: {exc}. Check the model "
                         "file and its mesh files.") from None
    frame = result.problem.get("payload_frame", "")
    if not model.existFrame(frame):
        raise InputError(f'payload frame "{frame}" of result.json is not in the model; was the model file '
                         "changed after the solve?")
    q_ref = pin.neutral(model)
    for name, value in (result.problem.get("locked") or {}).items():
        if model.existJointName(name):
            set_value(model, q_ref, name, value)
    return Scene(result, model, geometry, visuals(geometry), q_ref, frame_id(model, frame))


def note(text: str) -> None:
    """One plain line on stderr about what the page leaves out."""
    print(f"dlcc: note: {text}", file=sys.stderr, flush=True)


def visuals(geometry: pin.GeometryModel) -> list[Visual]:
    """The Meshcat meshes of the drawable objects of a pinocchio visual model; the others named in
    one note."""
    drawn = [(g, _visual(i, g)) for i, g in enumerate(geometry.geometryObjects)]
    left_out = []
    for g, v in drawn:
        if v is None:
            mesh = f', "{g.meshPath}"' if g.meshPath else ""
            left_out.append(f'"{g.name}" ({type(g.geometry).__name__}{mesh})')
    if left_out:
        more = f" and {len(left_out) - SHOWN_MESHES} more" if len(left_out) > SHOWN_MESHES else ""
        note(f"{len(left_out)} visual{'s' * (len(left_out) > 1)} with a shape Meshcat does not draw (boxes, "
             f"cylinders, spheres and .obj/.dae/.stl meshes) left out: {', '.join(left_out[:SHOWN_MESHES])}{more}.")
    return [v for _, v in drawn if v is not None]


def _visual(index: int, g: pin.GeometryObject) -> Visual | None:
    """The Meshcat mesh of one pinocchio geometry object, None if not drawable."""
    shape, local = g.geometry, np.eye(4)
    if isinstance(shape, coal.Box):
        geometry = mg.Box(2 * shape.halfSide)
    elif isinstance(shape, coal.Cylinder):
        geometry, local = mg.Cylinder(2 * shape.halfLength, shape.radius), CYLINDER_TO_Z
    elif isinstance(shape, coal.Sphere):
        geometry = mg.Sphere(shape.radius)
    elif Path(g.meshPath).suffix.lower() in MESH_LOADERS and Path(g.meshPath).is_file():
        geometry = MESH_LOADERS[Path(g.meshPath).suffix.lower()](g.meshPath)
        local = np.diag([*g.meshScale, 1.0])
    else:
        return None
    rgba = np.clip(np.asarray(g.meshColor, float), 0, 1)
    color = int(round(rgba[0] * 255)) << 16 | int(round(rgba[1] * 255)) << 8 | int(round(rgba[2] * 255))
    material = mg.MeshPhongMaterial(color=color, opacity=float(rgba[3]))
    shape.computeLocalAABB()
    lo, hi = np.asarray(shape.aabb_local.min_), np.asarray(shape.aabb_local.max_)
    corners = np.array([[(lo, hi)[(k >> a) & 1][a] for a in range(3)] for k in range(8)])
    return Visual(g.name.replace("/", "_"), index, mg.Mesh(geometry, material), local, corners)


def payload_radius(mass_kg: float) -> float:
    """Radius [m] of a steel ball of the payload's mass, at least :data:`PAYLOAD_MIN_RADIUS`."""
    r = (3.0 * max(mass_kg, 0.0) / (4.0 * np.pi * PAYLOAD_DENSITY)) ** (1.0 / 3.0)
    return max(r, PAYLOAD_MIN_RADIUS)


def frame_times(duration: float, fps: float = FPS) -> tuple[np.ndarray, float]:
    """Animation frame times [s] over [0, T] and the frame rate [1/s] that ends exactly at T."""
    n = max(int(round(duration * fps)), 1)
    return np.linspace(0.0, duration, n + 1), n / duration if duration > 0 else fps


def configurations(scene: Scene, times: np.ndarray) -> np.ndarray:
    """Robot configurations (len(times), nq) along the optimal trajectory, linear between knots."""
    table, model = scene.result.trajectory, scene.model
    times = np.atleast_1d(np.asarray(times, float))
    Q = np.tile(scene.q_ref, (len(times), 1))
    for name in (c[2:] for c in table if c.startswith("q_")):
        if not model.existJointName(name):
            continue
        j = model.joints[model.getJointId(name)]
        if j.nq == 1:
            Q[:, j.idx_q] = np.interp(times, table["time"], table[f"q_{name}"])
        elif j.nq == 2:
            # Continuous joints store (cos, sin); the angle is unwrapped so it interpolates the short way.
            angle = np.interp(times, table["time"], np.unwrap(table[f"q_{name}"]))
            Q[:, j.idx_q], Q[:, j.idx_q + 1] = np.cos(angle), np.sin(angle)
    return Q


def placements(scene: Scene, q: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """World transforms (4x4) of the visuals at configuration ``q``, and the payload position [m]."""
    data, gdata = scene.model.createData(), scene.geometry.createData()
    pin.framesForwardKinematics(scene.model, data, q)
    pin.updateGeometryPlacements(scene.model, data, scene.geometry, gdata)
    poses = {v.name: gdata.oMg[v.index].homogeneous for v in scene.visuals}
    return poses, data.oMf[scene.payload_frame].translation.copy()


def _bounds(scene: Scene, frames: list) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corner [m] of everything drawn over the motion."""
    tables = [t for t in (scene.result.trajectory, scene.result.initial_trajectory) if "payload_x" in t]
    points = [np.column_stack([t[f"{p}_{a}"] for a in "xyz"]) for t in tables for p in ("payload", "base")]
    lower = np.min([p.min(axis=0) for p in points], axis=0)
    upper = np.max([p.max(axis=0) for p in points], axis=0)
    for pose, _ in frames:
        for v in scene.visuals:
            corners = v.corners @ pose[v.name][:3, :3].T + pose[v.name][:3, 3]
            lower, upper = np.minimum(lower, corners.min(axis=0)), np.maximum(upper, corners.max(axis=0))
    return lower, upper


def _path_line(table: dict, prefix: str, color: int) -> mg.Line:
    points = np.vstack([table[f"{prefix}_{a}"] for a in "xyz"]).astype(np.float32)
    return mg.Line(mg.PointsGeometry(points), mg.LineBasicMaterial(color=color))


def root_poses(scene: Scene, Q: np.ndarray) -> np.ndarray:
    """World transforms (N, 4, 4) of a moving base's root frame at configurations Q (N, nq): the
    virtual joints base_x, base_y (along the world's x and y) and base_yaw (about z)."""
    model = scene.model
    x, y, yaw = (Q[:, model.joints[model.getJointId(n)].idx_q] for n in ("base_x", "base_y", "base_yaw"))
    M = np.tile(np.eye(4), (len(Q), 1, 1))
    M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1] = np.cos(yaw), -np.sin(yaw), np.sin(yaw), np.cos(yaw)
    M[:, 0, 3], M[:, 1, 3] = x, y
    return M


def zmp_positions(scene: Scene, times: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """World positions (N, 3) [m] of the ZMP at ``times``: the root frame's ``poses`` (N, 4, 4)
    applied to (zmp_x, zmp_y) on the floor, linear between knots."""
    table = scene.result.trajectory
    z = scene.result.problem["base"].get("floor_z_m", 0.0)
    P = np.column_stack([np.interp(times, table["time"], table["zmp_x"]),
                         np.interp(times, table["time"], table["zmp_y"]), np.full(len(times), z)])
    return np.einsum("nij,nj->ni", poses[:, :3, :3], P) + poses[:, :3, 3]


def has_tipover(scene: Scene) -> bool:
    """The result checks tip-over: its trajectory has the ZMP's columns."""
    return {"zmp_x", "zmp_y"} <= scene.result.trajectory.keys()


def _loop(vertices: np.ndarray, z: float, color: int) -> mg.LineLoop:
    points = np.column_stack([vertices, np.full(len(vertices), z)]).T.astype(np.float32)
    return mg.LineLoop(mg.PointsGeometry(points), mg.LineBasicMaterial(color=color, **ON_TOP))


def _draw_tipover(node: meshcat.Visualizer, scene: Scene, pose: np.ndarray, zmp: np.ndarray,
                  path: np.ndarray) -> None:
    """The support polygon and its inset by the margin in the root frame (node ``base``, at
    ``pose``), the ZMP's ball at ``zmp`` and its world ``path`` (N, 3) on the floor."""
    from ..tipover import inset_polygon

    base = scene.result.problem["base"]
    if "support_polygon" in base:
        polygon, z = np.asarray(base["support_polygon"], float), base["floor_z_m"]
        node["base"].set_transform(pose)
        node["base"]["support polygon"].set_object(_loop(polygon, z, COLORS["support"]))
        margin = base.get("tipover", {}).get("margin", 0.0)
        if margin > 0:
            inset = inset_polygon(polygon, margin)
            node["base"]["margin polygon"].set_object(_loop(inset, z, COLORS["margin"]))
    node["ZMP"].set_object(mg.Sphere(ZMP_RADIUS), mg.MeshPhongMaterial(color=COLORS["zmp"], **ON_TOP))
    node["ZMP"].set_transform(mtf.translation_matrix(zmp))
    node["ZMP path"].set_object(mg.Line(mg.PointsGeometry(path.T.astype(np.float32)),
                                        mg.LineBasicMaterial(color=COLORS["zmp"], **ON_TOP)))


def draw(vis: meshcat.Visualizer, scene: Scene, at_time: float | None = None) -> None:
    """Load the scene into ``vis``: robot, payload ball, paths, camera and the motion; with tip-over,
    the support polygon (and its inset by the margin) riding with the base and the ZMP in it.

    Args:
        vis: A Meshcat visualizer (its root path).
        scene: From :func:`load_scene`.
        at_time: None to animate the optimal motion (autoplay, T seconds at :data:`FPS`); a time
            [s] in [0, T] to show the pose at that time instead, with no animation.
    """
    T = scene.duration
    if at_time is not None and not (np.isfinite(at_time) and -1e-9 <= at_time <= T + 1e-9):
        raise InputError(f"at_time must lie in the motion's time span [0, {T:g}] s, found {at_time}.")
    times, fps = frame_times(T)
    Q, q0 = configurations(scene, times), configurations(scene, [at_time or 0.0])
    frames = [placements(scene, q) for q in Q]
    pose0, payload0 = placements(scene, q0[0])
    lower, upper = _bounds(scene, frames)
    centre = (lower + upper) / 2

    # The orbit controls turn about the world origin, so the scene is shifted to put its centre there.
    root = vis[ROOT]
    root.set_transform(mtf.translation_matrix(-centre))
    vis["/Axes"].set_transform(mtf.translation_matrix(-centre))
    floor = mtf.translation_matrix([-centre[0], -centre[1], lower[2] - centre[2]])
    vis["/Grid"].set_transform(floor @ mtf.scale_matrix(GRID_SCALE))
    vis["/Background"].set_property("top_color", BACKGROUND[0])
    vis["/Background"].set_property("bottom_color", BACKGROUND[1])
    _place_camera(vis, upper - lower)

    for v in scene.visuals:
        root["robot"][v.name]["shape"].set_object(v.obj)
        root["robot"][v.name]["shape"].set_transform(v.local)
        root["robot"][v.name].set_transform(pose0[v.name])
    r = payload_radius(scene.result.payload_kg)
    root["payload"].set_object(mg.Sphere(r), mg.MeshPhongMaterial(color=COLORS["payload"]))
    root["payload"].set_transform(mtf.translation_matrix(payload0))

    opt, ini = scene.result.trajectory, scene.result.initial_trajectory
    root["paths"]["load_optimal"].set_object(_path_line(opt, "payload", COLORS["load_optimal"]))
    if "payload_x" in ini:
        root["paths"]["load_initial"].set_object(_path_line(ini, "payload", COLORS["load_initial"]))
    root["paths"]["base"].set_object(_path_line(opt, "base", COLORS["base"]))
    marker = mg.Sphere(0.4 * PAYLOAD_MIN_RADIUS)
    for name, k in (("start", 0), ("goal", -1)):
        root["targets"][name].set_object(marker, mg.MeshPhongMaterial(color=COLORS["target"]))
        root["targets"][name].set_transform(mtf.translation_matrix([opt[f"payload_{a}"][k] for a in "xyz"]))
    tipover = has_tipover(scene)
    if tipover:  # the support polygon rides with the base; the ZMP moves within it
        bases, base0 = root_poses(scene, Q), root_poses(scene, q0)
        zmps, zmp0 = zmp_positions(scene, times, bases), zmp_positions(scene, [at_time or 0.0], base0)
        _draw_tipover(root["tipover"], scene, base0[0], zmp0[0], zmps)

    if at_time is not None:
        return
    anim = Animation(default_framerate=fps)
    for k, (poses, payload) in enumerate(frames):
        with anim.at_frame(vis, k) as frame:
            for v in scene.visuals:
                frame[f"{ROOT}/robot/{v.name}"].set_transform(poses[v.name])
            frame[f"{ROOT}/payload"].set_transform(mtf.translation_matrix(payload))
            if tipover:
                frame[f"{ROOT}/tipover/base"].set_transform(bases[k])
                frame[f"{ROOT}/tipover/ZMP"].set_transform(mtf.translation_matrix(zmps[k]))
    vis.set_animation(anim, play=True, repetitions=1)


def _place_camera(vis: meshcat.Visualizer, size: np.ndarray) -> None:
    """Put the default camera where it frames a scene of extent ``size`` [m] about the origin."""
    distance = 0.85 * (np.linalg.norm(size) / 2) / np.tan(np.radians(CAMERA_FOV_DEG) / 2)
    x, y, z = distance * CAMERA_DIRECTION / np.linalg.norm(CAMERA_DIRECTION)
    # The camera sits in a y-up frame turned +90 deg about x from the world's z-up frame.
    camera = vis["/Cameras/default/rotated/<object>"]
    camera.set_property("fov", CAMERA_FOV_DEG)
    camera.set_property("position", [float(x), float(z), float(-y)])


# The page Meshcat's server returns for "get_scene" (meshcat/servers/zmqserver.py), verbatim.
PAGE = """
                <!DOCTYPE html>
                <html>
                    <head> <meta charset=utf-8> <title>MeshCat</title> </head>
                    <body>
                        <div id="meshcat-pane">
                        </div>
                        <script>
                            {mainminjs}
                        </script>
                        <script>
                            var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
                            {commands}
                        </script>
                         <style>
                            body {{margin: 0; }}
                            #meshcat-pane {{
                                width: 100vw;
                                height: 100vh;
                                overflow: hidden;
                            }}
                        </style>
                        <script id="embedded-json"></script>
                    </body>
                </html>
            """


class StaticWindow:
    """A Meshcat viewer window without a server, for writing a page.

    ``meshcat.Visualizer(window=StaticWindow())`` draws as usual; the window keeps the scene tree
    the Meshcat server would keep from the same commands, and :meth:`get_scene` returns the
    self-contained page the server would return, with no server process to start and stop.
    """

    def __init__(self):
        self.tree = SceneTree()

    def send(self, command) -> None:
        data = command.lower()
        packed = umsgpack.packb(data)
        kind, path = data["type"], [p for p in data["path"].split("/") if p]
        if kind == "delete":
            if not path:
                self.tree = SceneTree()
            elif path[-1] in (parent := find_node(self.tree, path[:-1])):
                del parent[path[-1]]
            return
        node = find_node(self.tree, path)
        if kind == "set_transform":
            node.transform = packed
        elif kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        else:
            raise ValueError(f"a static Meshcat page cannot hold a {kind!r} command")

    def get_scene(self) -> str:
        """The page: the viewer's JavaScript and every drawing command, inlined."""
        commands = []
        for node in walk(self.tree):
            blobs = [node.object, *node.properties, node.transform, node.animation]
            commands.extend(create_command(b) for b in blobs if b is not None)
        with open(Path(VIEWER_ROOT) / "main.min.js") as f:
            script = f.read()
        return PAGE.format(mainminjs=script, commands="".join(commands))


@contextlib.contextmanager
def _visualizer():
    """A Meshcat visualizer on its own local server, stopped on exit."""
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its URL; callers decide what to print
        vis = meshcat.Visualizer()
    try:
        yield vis
    finally:
        vis.window.zmq_socket.close(linger=0)
        proc = vis.window.server_proc
        proc.kill()
        proc.wait()


def write_html(out_dir: Path, html_path: Path, at_time: float | None = None) -> Path:
    """Write a self-contained HTML page of the result that plays offline in a browser.

    Args:
        out_dir: Folder written by ``dlcc solve``.
        html_path: The page to write.
        at_time: None to animate the motion; a time [s] to show that pose, still.

    Returns:
        ``html_path``.
    """
    scene = load_scene(out_dir)
    vis = meshcat.Visualizer(window=StaticWindow())
    draw(vis, scene, at_time)
    html = vis.static_html()
    html_path = Path(html_path)
    html_path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(html_path, html)
    return html_path


def serve(out_dir: Path, open_browser: bool = False) -> None:
    """Play the result from a local Meshcat server until Ctrl-C (or SIGTERM).

    Args:
        out_dir: Folder written by ``dlcc solve``.
        open_browser: Open the page in the default browser.
    """
    scene = load_scene(out_dir)
    with _visualizer() as vis, _terminate_as_interrupt():
        draw(vis, scene)
        print(f"Meshcat: {vis.url()} (payload {scene.result.payload_kg:.4f} kg, {scene.duration:g} s); "
              "press Ctrl-C to stop", flush=True)
        if open_browser:
            vis.open()
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            print("Meshcat server stopped", flush=True)


@contextlib.contextmanager
def _terminate_as_interrupt():
    """Treat SIGTERM like Ctrl-C, so the Meshcat server process is stopped and not orphaned."""
    def interrupt(signum, frame):
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, interrupt)
    except ValueError:  # not the main thread: signals cannot be handled here
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
