"""Tip-over: the zero-moment point (ZMP) of the robot and its load in the support polygon.

A moving base stands on the floor on its wheel and caster contacts. The floor must exert the
wrench that the whole robot's motion and weight need, ``(f, n_O) = sum_i (d/dt h_i) - m_i g``
about the world origin: that is the force the world transmits through the first virtual joint,
Pinocchio's RNEA ``data.f`` of joint 1 (base_x) with the payload in the model. The ZMP is the
point ``p`` of the floor plane ``z = z_f`` about which that wrench has no horizontal moment::

    p_x = (z_f f_x - n_y) / f_z,      p_y = (n_x + z_f f_y) / f_z

(at rest, the centre of mass's projection; on a cart of mass M accelerating at ``a`` with its
centre of mass at height h, offset by ``-h a / g``). It is expressed in the base's root frame,
where the support polygon is fixed: the convex hull of the contacts, the lowest points of the
collision spheres and cylinders of the links named like a wheel or a caster (or the task's
``support`` points), each edge a row ``a_k . p <= b_k``. The robot stays on its wheels while
``a_k . p <= b_k - margin`` for every edge: the smallest ``b_k - a_k . p`` is the ZMP margin [m]
(negative outside).

The wheels' spin angular momentum is left out of the ZMP: its rate, ``I phidd`` per wheel, shifts
the ZMP by ``2 I phidd / (M g)``, 0.25 mm on TIAGo braking at 1 m/s^2.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import InputError

CONTACT_BAND = 5e-3  # m: contacts within this of the lowest one touch the floor
LEVEL = 1e-6  # [m] a cylinder whose lower end sits less than this below its middle lies level


@dataclass
class TipOverSpec:
    """The ``tipover`` entry of a task's base: the margin [m] and, optionally, the support points
    ``[[x, y], ...]`` in the root frame (else read from the URDF's wheels and casters)."""

    margin: float = 0.0
    support: np.ndarray | None = None

    def describe(self) -> dict:
        out = {"margin": self.margin}
        if self.support is not None:
            out["support"] = self.support.tolist()
        return out


def parse_tipover(raw, number) -> TipOverSpec | None:
    """Validate ``base.tipover`` (``true``, or a mapping with ``margin`` and ``support``)."""
    if raw is None or raw is False:
        return None
    if raw is True:
        return TipOverSpec()
    if not isinstance(raw, dict):
        raise InputError(f"base.tipover: expected a mapping such as {{margin: 0.02}}, found {raw!r}.")
    extra = set(raw) - {"margin", "support"}
    if extra:
        raise InputError(f"base.tipover: unknown key(s) {sorted(extra)}; allowed: margin, support.")
    margin = number(raw.get("margin", 0.0), "base.tipover.margin")
    if margin < 0:
        raise InputError(f"base.tipover.margin: expected a length >= 0 [m], found {margin}.")
    support = raw.get("support")
    if support is not None:
        try:
            support = np.array([[number(c, "base.tipover.support") for c in p] for p in support], float)
        except TypeError:
            support = np.zeros((0, 0))
        if support.ndim != 2 or support.shape[1] != 2 or len(support) < 3:
            raise InputError("base.tipover.support: expected three or more points [[x, y], ...] in the root "
                             "frame [m].")
    return TipOverSpec(float(margin), support)


def _lowest_point(geometry: ET.Element, placement: pin.SE3):
    """Lowest point (world z) of a sphere or cylinder placed at ``placement`` (root frame), or None."""
    sphere, cylinder = geometry.find("sphere"), geometry.find("cylinder")
    c, R = placement.translation, placement.rotation
    down = np.array([0.0, 0.0, -1.0])
    if sphere is not None:
        return c + float(sphere.get("radius")) * down
    if cylinder is not None:
        r, length = float(cylinder.get("radius")), float(cylinder.get("length"))
        axis = R[:, 2]
        radial = down - (down @ axis) * axis
        norm = np.linalg.norm(radial)
        along = down @ axis
        # a tilted cylinder touches at its lower end's rim; one lying within rounding of level (rpy 1.5707963 or
        # 1.5708, its end under a micrometre lower) along its whole length, so at the middle of it
        p = c + (0.5 * length * np.sign(along) * axis if 0.5 * length * abs(along) > LEVEL else 0.0)
        return p + (r * radial / norm if norm > 1e-9 else 0.0)
    return None


def _origin(element: ET.Element) -> pin.SE3:
    """The placement of a URDF element's ``origin`` (identity where it has none)."""
    origin = element.find("origin")
    xyz = [float(a) for a in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
    rpy = [float(a) for a in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
    return pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz))


def contact_points(robot) -> np.ndarray:
    """Floor contacts (k, 3) in the root frame: the lowest point of each wheel or caster link's
    collision sphere or cylinder, those within CONTACT_BAND of the lowest. A differential drive's wheel
    without either (a mesh, as Hello Robot's Stretch has) touches the floor the drive's radius below its
    axle (the wheel joint's origin)."""
    model = robot.model
    data = model.createData()
    q = pin.neutral(model)
    pin.framesForwardKinematics(model, data, q)
    rootM = data.oMi[model.getJointId("base_yaw")]
    tree = ET.fromstring(robot.urdf)
    drive = robot.drive
    driven = {j.find("child").get("link") for j in tree.findall("joint")
              if drive is not None and j.get("name") in drive.wheels and j.find("child") is not None}
    points = []
    for link in tree.findall("link"):
        name = link.get("name", "")
        if ("wheel" not in name.lower() and "caster" not in name.lower() and name not in driven) \
                or not model.existFrame(name):
            continue
        M = rootM.actInv(data.oMf[model.getFrameId(name)])
        found = [p for p in (_lowest_point(col.find("geometry"), M * _origin(col)) for col in link.findall("collision"))
                 if p is not None]
        if not found and name in driven:
            found = [M.translation - np.array([0.0, 0.0, drive.radius])]
        points += found
    if len(points) < 3:
        raise InputError(f"base.tipover: found {len(points)} wheel or caster contact(s) (collision spheres or "
                         "cylinders of links named like a wheel or caster, and the driven wheels); give the support "
                         "polygon as base.tipover.support: [[x, y], ...] in the root frame.")
    points = np.array(points)
    return points[points[:, 2] <= points[:, 2].min() + CONTACT_BAND]


@dataclass
class Support:
    """The support polygon in the root frame: vertices (k, 2), edges ``A p <= b`` (unit outward
    normals A), the floor's height ``z`` in the root frame and the margin required."""

    vertices: np.ndarray
    A: np.ndarray
    b: np.ndarray
    z: float
    margin: float

    def margins(self, P) -> np.ndarray:
        """Distance [m] of each point P (..., 2) inside the polygon (its nearest edge), negative outside."""
        return (self.b - P @ self.A.T).min(-1)

    def describe(self) -> dict:
        """The polygon's vertices (counterclockwise) [m] and the floor's height [m], root frame."""
        return {"support_polygon": self.vertices.tolist(), "floor_z_m": self.z}


def rest_capacity(dyn, q: np.ndarray, support: Support) -> tuple[float, float]:
    """The largest payload [kg] with which the robot standing at rest at ``q`` keeps its ZMP, there its centre of
    mass's projection, ``support.margin`` inside the support polygon (closed form: the centre of mass moves along
    the line to the payload's point as the payload grows), inf where no payload tips it, -1 where no payload keeps
    the margin (a payload that sits on the other side may restore one the bare robot lacks); and how far [m]
    inside the polygon the bare robot's centre of mass lies."""
    com = []
    for m in (0.0, 1.0):
        dyn.set_payload(m)
        com.append(pin.centerOfMass(dyn.model, dyn.data, q).copy())
    bare = float(pin.computeTotalMass(dyn.model)) - 1.0  # with the unit payload set
    point = com[1] * (bare + 1.0) - bare * com[0]  # the payload's point: (M c + 1 p) / (M + 1) = com[1]
    root = lambda p: in_root_frame(dyn.model, q[None], p[None, :2])[0]
    # each edge: (b - margin) (M + m) - A (M c + m p) >= 0, i.e. bare_room + m * slope >= 0
    room = support.b - support.margin
    bare_room = bare * (room - support.A @ root(com[0]))
    slope = room - support.A @ root(point)
    inside = float(support.margins(root(com[0])))
    dyn.set_payload(0.0)
    short = bare_room < 0.0  # edges the bare robot is too near: only a payload that moves it away keeps them
    if np.any(short & (slope <= 0.0)):
        return -1.0, inside
    least = float(np.max(-bare_room[short] / slope[short], initial=0.0))
    shrinking = slope < 0.0
    most = float(np.min(bare_room[shrinking] / -slope[shrinking], initial=np.inf))
    return (most if least <= most else -1.0), inside


def inset_polygon(vertices, margin: float) -> np.ndarray:
    """The vertices (k, 2) of a convex polygon (counterclockwise vertices (k, 2)) with every edge
    moved ``margin`` [m] inwards: where the ZMP keeps the margin."""
    V = np.asarray(vertices, float)
    edge = np.roll(V, -1, axis=0) - V
    normal = np.stack([edge[:, 1], -edge[:, 0]], 1) / np.linalg.norm(edge, axis=1)[:, None]  # outward
    # vertex i joins edge i-1 and edge i: both moved inwards by the margin
    N = np.stack([np.roll(normal, 1, axis=0), normal], 1)
    return V - margin * np.linalg.solve(N, np.ones((len(V), 2, 1)))[..., 0]


def support_polygon(robot, spec: TipOverSpec) -> Support:
    """The polygon of ``spec.support`` or of the URDF's contacts (:func:`contact_points`)."""
    from scipy.spatial import ConvexHull

    if spec.support is not None:
        points = spec.support
        try:  # the floor's height still comes from the contacts, where there are some
            z = float(contact_points(robot)[:, 2].mean())
        except InputError:
            z = 0.0
    else:
        contacts = contact_points(robot)
        points, z = contacts[:, :2], float(contacts[:, 2].mean())
    hull = ConvexHull(points)
    eq = hull.equations  # a . p + c <= 0 inside, |a| = 1
    vertices = points[hull.vertices]
    support = Support(vertices, eq[:, :2], -eq[:, 2], z, spec.margin)
    inside = support.margins(vertices.mean(0))
    if inside <= spec.margin:
        raise InputError(f"base.tipover.margin: {spec.margin} m leaves no room in the support polygon "
                         f"(its centre is {inside:.4f} m from the nearest edge).")
    return support


def zmp(dyn, Q, V, A, m, z: float) -> np.ndarray:
    """The ZMP (N, 2) in the root frame at configurations Q, velocities V, accelerations A (all
    joints of ``dyn.model``) with a payload of ``m`` kg, on the floor at height ``z`` of the root frame."""
    dyn.set_payload(m)
    model, data = dyn.model, dyn.data
    out = np.empty((len(Q), 2))
    for k in range(len(Q)):
        pin.rnea(model, data, Q[k], V[k], A[k])
        w = data.liMi[1].act(data.f[1])  # joint 1 hangs from the world: its frame is liMi[1]
        f, n = w.linear, w.angular
        out[k] = (z * f[0] - n[1]) / f[2], (n[0] + z * f[1]) / f[2]
    return in_root_frame(model, Q, out)


def in_root_frame(model, Q, P) -> np.ndarray:
    """Floor points P (N, 2), world x and y, in the root frame of the base at configurations Q (N, nq)."""
    ix, iy, iyaw = (model.joints[model.getJointId(n)].idx_q for n in ("base_x", "base_y", "base_yaw"))
    c, s = np.cos(Q[:, iyaw]), np.sin(Q[:, iyaw])
    dx, dy = P[:, 0] - Q[:, ix], P[:, 1] - Q[:, iy]
    return np.stack([c * dx + s * dy, -s * dx + c * dy], 1)
