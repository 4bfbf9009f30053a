"""Mobile bases on the floor: the base kinds of a task, their virtual joints, the differential
drive's geometry and rolling constraints, and its constrained dynamics.

A ``planar`` or ``diff_drive`` base puts three scalar joints between the world and the model's
root link: ``base_x`` and ``base_y`` (prismatic along the world's x and y) and ``base_yaw``
(revolute about z), with massless links between them. Each adds like a vector, so the
transcriptions (rk4's shooting, the trapezoidal rule) integrate them as they integrate any arm
joint, the LP's steps ``dq`` are plain differences, and the yaw is an angle that keeps counting
past pi (Pinocchio's ``JointModelPlanar`` stores (x, y, cos, sin), nq = 4 for nv = 3).

A differential drive rolls on two coaxial wheels and is carried by passive casters. Its
nonholonomic constraint (eq 3, ``J_c qd = 0``) says the wheel axle has no lateral velocity::

    -sin(yaw) xd + cos(yaw) yd + x_a yawd = 0        (x_a: the axle's x in the root frame)

and each wheel rolls, so its spin is set by the base's forward speed ``v = cos(yaw) xd +
sin(yaw) yd`` and yaw rate ``w``: ``phid_k = s_k (v - y_k w) / r`` (``y_k`` the wheel's lateral
position, ``s_k = +-1`` the sense of its joint axis along the root's y). The wheels are the
base's actuators: by virtual work their torques ``u_k`` act on the virtual joints as
``tau_base = sum_k u_k s_k / r (cos yaw, sin yaw, -y_k)``; the virtual joints have no motor.
The wheels are welded in the model; their spin inertia (``DiffDrive.spin_inertia``) enters the
dynamics through the rolling constraint (:mod:`dlcc.wheeled`).

The dynamics (:class:`WheeledDynamics`) hold the constraint at the acceleration level: the
Lagrange multiplier ``lambda`` (the floor's lateral force on the axle) solves
``M qdd + b = tau(u) + J_c^T lambda``, ``J_c qdd = -Jd_c qd``, so the flow keeps the base on the
constraint from a state on it (both rest states are). The LP's torque slots of the three
virtual joints carry the right wheel's torque, the left wheel's, and an unused zero.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from .errors import InputError

KINDS = ("fixed", "planar", "diff_drive")
VIRTUAL = ("base_x", "base_y", "base_yaw")
TRAVEL = 1e4  # m or rad: the virtual joints' range, wide enough to mean "unlimited"


@dataclass
class BaseSpec:
    """The ``base`` entry of a task.

    Attributes:
        kind: "fixed" (the model as it comes), "planar" (x, y, yaw driven by their own forces)
            or "diff_drive" (x, y, yaw driven by two wheels that roll without slip).
        wheels: (right, left) wheel joint names, or None to find them in the URDF.
        radius: Wheel radius [m], or None to read it from the wheel link's collision cylinder.
        track: Distance between the wheels [m], or None to read it from the wheel joints.
        tipover: The ZMP's margin in the support polygon (:mod:`dlcc.tipover`), or None: not checked.
    """

    kind: str = "fixed"
    wheels: tuple[str, str] | None = None
    radius: float | None = None
    track: float | None = None
    tipover: object | None = None  # dlcc.tipover.TipOverSpec

    @property
    def moving(self) -> bool:
        return self.kind != "fixed"


def parse_base(raw, number) -> BaseSpec:
    """Validate a task's ``base`` mapping (``number`` reads a numeric field)."""
    if raw is None:
        return BaseSpec()
    if isinstance(raw, str):
        raw = {"kind": raw}
    if not isinstance(raw, dict):
        raise InputError(f"base: expected a mapping such as {{kind: diff_drive}}, found {raw!r}.")
    extra = set(raw) - {"kind", "wheels", "radius", "track", "tipover"}
    if extra:
        raise InputError(f"base: unknown key(s) {sorted(extra)}; allowed: kind, wheels, radius, track, tipover.")
    kind = raw.get("kind", "fixed")
    if kind not in KINDS:
        raise InputError(f"base.kind: {kind!r} is not one of {', '.join(KINDS)}.")
    if kind == "fixed" and raw.get("tipover") not in (None, False):
        raise InputError("base.tipover: a fixed base stands where the model puts it; tip-over is checked on a "
                         "planar or diff_drive base.")
    if kind != "diff_drive" and set(raw) - {"kind", "tipover"}:
        raise InputError(f"base: wheels, radius and track belong to a diff_drive base, not to a {kind} one.")
    wheels = raw.get("wheels")
    if wheels is not None and (not isinstance(wheels, list) or len(wheels) != 2
                               or not all(isinstance(w, str) for w in wheels)):
        raise InputError(f"base.wheels: expected [right_wheel_joint, left_wheel_joint], found {wheels!r}.")
    spec = BaseSpec(kind, tuple(wheels) if wheels else None,
                    number(raw["radius"], "base.radius") if "radius" in raw else None,
                    number(raw["track"], "base.track") if "track" in raw else None)
    from .tipover import parse_tipover

    spec.tipover = parse_tipover(raw.get("tipover"), number)
    for key in ("radius", "track"):
        value = getattr(spec, key)
        if value is not None and value <= 0:
            raise InputError(f"base.{key}: expected a positive length [m], found {value}.")
    return spec


def _root_link(tree: ET.Element) -> str:
    links = [link.get("name") for link in tree.findall("link")]
    children = {c.get("link") for c in tree.findall("joint/child")}
    roots = [n for n in links if n not in children]
    return roots[0] if len(roots) == 1 else ""


MOUNT = "base_yaw_link"  # the link base_yaw turns, where a model fixed to the world is mounted instead


def add_planar_root(urdf: str, where: str) -> str:
    """The URDF with the virtual joints base_x, base_y, base_yaw between the world and its root link;
    a model fixed to a world link by one fixed joint keeps that joint, on the link base_yaw turns."""
    tree = ET.fromstring(urdf)
    names = {e.get("name") for e in tree.iter() if e.tag in ("joint", "link")}
    taken = [n for n in VIRTUAL + tuple(f"{n}_link" for n in VIRTUAL[:2]) if n in names]
    if taken:
        raise InputError(f'"{where}" already names {", ".join(taken)}; a moving base adds joints of these names. '
                         "Rename them in the URDF, or use base kind fixed.")
    root, mounted = _root_link(tree), []
    mounts = [j for j in tree.findall("joint") if j.find("parent") is not None
              and j.find("parent").get("link") == "world"]
    if root == "world" or (not root and mounts):
        if len(mounts) != 1 or mounts[0].get("type") != "fixed":
            raise InputError(f'"{where}" ties {len(mounts)} joint(s) to a world link, not one fixed joint; a '
                             f"{VIRTUAL[0]}/{VIRTUAL[1]}/{VIRTUAL[2]} base needs the robot's own root link free. "
                             "Remove the world link and its joints, or use base kind fixed.")
        if MOUNT in names:
            raise InputError(f'"{where}" already names {MOUNT}; a moving base adds a link of this name. '
                             "Rename it in the URDF, or use base kind fixed.")
        # a stock arm fixed to the world (example-robot-data's xArm, Z1): its mount rides the base instead
        mounts[0].find("parent").set("link", MOUNT)
        for link in tree.findall("link"):
            if link.get("name") == "world":
                tree.remove(link)
        root, mounted = MOUNT, [ET.Element("link", name=MOUNT)]
    if not root:
        raise InputError(f'"{where}" has no single root link to put on a moving base.')
    parents = ["world", "base_x_link", "base_y_link"]
    children = ["base_x_link", "base_y_link", root]
    axes = ["1 0 0", "0 1 0", "0 0 1"]
    kinds = ["prismatic", "prismatic", "revolute"]
    added = [ET.Element("link", name=n) for n in parents] + mounted
    for name, parent, child, axis, kind in zip(VIRTUAL, parents, children, axes, kinds):
        joint = ET.Element("joint", name=name, type=kind)
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=child)
        ET.SubElement(joint, "axis", xyz=axis)
        ET.SubElement(joint, "limit", lower=str(-TRAVEL), upper=str(TRAVEL), effort="0", velocity="0")
        added.append(joint)
    for k, element in enumerate(added):
        tree.insert(k, element)
    return ET.tostring(tree, encoding="unicode")


@dataclass
class DiffDrive:
    """The two driven wheels of a differential drive, in the root link's frame.

    Attributes:
        wheels: (right, left) wheel joint names.
        radius: Wheel radius r [m].
        lateral: Each wheel's y in the root frame [m] (right negative).
        sense: Each wheel joint's axis along the root's y (+1 or -1): a positive spin drives forward.
        axle_x: The axle's x in the root frame [m] (where the no-slip constraint acts).
        idle: The URDF's other continuous joints named like a wheel, held with the arm's unlisted joints
            (a four-wheeled base named as a differential drive: :meth:`note`).
        spin_inertia: Each wheel's moment of inertia about its axle [kg*m^2], with what turns with it.
        overridden: One line on the task's radius or track where it differs from the URDF's, or ''.
    """

    wheels: tuple[str, str]
    radius: float
    lateral: np.ndarray
    sense: np.ndarray
    axle_x: float
    idle: tuple[str, ...] = ()
    spin_inertia: np.ndarray = field(default_factory=lambda: np.zeros(2))
    overridden: str = ""

    @property
    def track(self) -> float:
        return float(abs(self.lateral[0] - self.lateral[1]))

    def describe(self) -> dict:
        return {"kind": "diff_drive", "wheels": list(self.wheels), "radius": self.radius, "track": self.track}

    def notes(self) -> list[str]:
        """The lines the solve prints about the drive: the wheels it leaves out, the task's geometry."""
        return [line for line in (self.note(), self.overridden) if line]

    def note(self) -> str:
        """One line on the wheels the drive leaves out, or ''."""
        if not self.idle:
            return ""
        return (f"base: a differential drive on {self.wheels[0]} and {self.wheels[1]}; the URDF's other wheel "
                f"joints ({', '.join(self.idle)}) are held and carry no torque. A base whose wheels all drive "
                "(mecanum or omni wheels) moves sideways too: model it as kind: planar, with K1 and K2 for "
                "base_x, base_y and base_yaw under actuators.")

    # -- kinematics, batched over knots: Q, V hold the virtual joints at their first three places --

    def forward_speed(self, Q, V):
        yaw = Q[..., 2]
        return np.cos(yaw) * V[..., 0] + np.sin(yaw) * V[..., 1]

    def slip(self, Q, V):
        """Lateral velocity of the axle [m/s] (eq 3; zero when the wheels do not skid)."""
        yaw = Q[..., 2]
        return -np.sin(yaw) * V[..., 0] + np.cos(yaw) * V[..., 1] + self.axle_x * V[..., 2]

    def wheel_speeds(self, Q, V):
        """Spin rates [rad/s] of the (right, left) wheels, shape (..., 2)."""
        v = self.forward_speed(Q, V)[..., None]
        return self.sense * (v - self.lateral * V[..., 2:3]) / self.radius

    def wheel_speed_jacobian(self, Q, V):
        """d(wheel speeds)/d(yaw, xd, yd, yawd), shape (..., 2, 4)."""
        yaw = Q[..., 2]
        lat = -np.sin(yaw) * V[..., 0] + np.cos(yaw) * V[..., 1]
        row = np.stack([lat, np.cos(yaw), np.sin(yaw)], -1)[..., None, :]
        g = self.sense[:, None] / self.radius
        out = np.concatenate([np.broadcast_to(row, row.shape[:-2] + (2, 3)),
                              np.broadcast_to(-self.lateral[:, None], row.shape[:-2] + (2, 1))], -1)
        return out * g

    def spin_rate_change(self, Q, V):
        """d/dt of the wheels' spins at zero base acceleration [rad/s^2], shape (..., 2): the heading
        turns under the lateral velocity, ``s_k / r * yawd * (-sin yaw xd + cos yaw yd)``."""
        yaw = Q[..., 2]
        lat = -np.sin(yaw) * V[..., 0] + np.cos(yaw) * V[..., 1]
        return self.sense / self.radius * (V[..., 2] * lat)[..., None]

    def input_map(self, yaw):
        """Generalized forces on (x, y, yaw) per unit torque of each wheel, shape (..., 3, 2)."""
        c, s = np.cos(yaw)[..., None], np.sin(yaw)[..., None]
        g = self.sense / self.radius
        return np.stack([c * g, s * g, np.broadcast_to(-self.lateral * g, c.shape[:-1] + (2,))], -2)


def _wheel_candidates(tree: ET.Element) -> list[str]:
    return [j.get("name") for j in tree.findall("joint") if j.get("type") == "continuous"
            and "wheel" in j.get("name", "").lower() and "caster" not in j.get("name", "").lower()]


def _collision_radius(tree: ET.Element, link: str) -> float | None:
    for element in tree.findall("link"):
        if element.get("name") == link:
            for geom in element.findall("collision/geometry/cylinder") + element.findall("visual/geometry/cylinder"):
                if geom.get("radius"):
                    return float(geom.get("radius"))
    return None


def diff_drive_geometry(spec: BaseSpec, urdf: str, full_model, where: str) -> DiffDrive:
    """The drive's wheels, radius and track: the task's, else read from the URDF.

    Args:
        spec: The task's base entry.
        urdf: The URDF text (with or without the virtual joints).
        full_model: Pinocchio model of it with every joint, at which the wheels are placed.
    """
    import pinocchio as pin

    tree = ET.fromstring(urdf)
    wheels = spec.wheels
    if wheels is None:
        found = _wheel_candidates(tree)
        if not found:
            raise InputError(f'"{where}": base kind diff_drive needs its two driven wheels, and the URDF has no '
                             "continuous joint named like a wheel (its wheels or casters may be fixed joints). "
                             "Name the two driven wheels under base.wheels if they have other names; otherwise "
                             "model the base as kind: planar, with K1 and K2 for base_x, base_y and base_yaw "
                             "under actuators.")
        if len(found) != 2:
            raise InputError(f'"{where}": base kind diff_drive needs its two driven wheels; the URDF has '
                             f"{len(found)} continuous joints named like a wheel ({', '.join(found)}). If two of "
                             "them are a differential drive's, name them under base.wheels: [right_wheel_joint, "
                             "left_wheel_joint]; an omnidirectional base (mecanum or omni wheels, powered "
                             "casters) is kind: planar, with K1 and K2 for base_x, base_y and base_yaw under "
                             "actuators.")
        wheels = tuple(found)
    idle = tuple(w for w in _wheel_candidates(tree) if w not in wheels)
    kinds = {j.get("name"): j.get("type") for j in tree.findall("joint")}
    for w in wheels:
        if kinds.get(w) == "fixed":
            raise InputError(f'base.wheels: "{w}" is a fixed joint of "{where}": a driven wheel turns. A base '
                             "whose wheels the URDF welds is kind: planar, with K1 and K2 for base_x, base_y "
                             "and base_yaw under actuators.")
        if not full_model.existJointName(w):
            raise InputError(f'base.wheels: "{w}" is not a joint of "{where}".')
    data = full_model.createData()
    q = pin.neutral(full_model)
    pin.forwardKinematics(full_model, data, q)
    root = full_model.getJointId(VIRTUAL[2]) if full_model.existJointName(VIRTUAL[2]) else 0
    oMroot = data.oMi[root]
    pos, sense = [], []
    axes = {j.get("name"): j.find("axis") for j in tree.findall("joint")}
    for w in wheels:
        jid = full_model.getJointId(w)
        M = oMroot.actInv(data.oMi[jid])  # the URDF joint frame, in the root's
        element = axes.get(w)
        axis = np.array([float(a) for a in (element.get("xyz") if element is not None else "1 0 0").split()])
        axis = M.rotation @ (axis / np.linalg.norm(axis))
        if abs(abs(axis[1]) - 1.0) > 1e-6:
            raise InputError(f'base.wheels: the axis of "{w}" is {np.round(axis, 4).tolist()} in the root frame, '
                             "not along its y: a differential drive's wheels turn about the lateral axis.")
        pos.append(M.translation.copy())
        sense.append(np.sign(axis[1]))
    pos = np.array(pos)
    order = np.argsort(pos[:, 1])  # right wheel: the lower y
    if spec.wheels is None:
        wheels, pos, sense = tuple(np.array(wheels)[order]), pos[order], np.array(sense)[order]
    elif pos[0, 1] > pos[1, 1]:
        raise InputError(f"base.wheels: list the right wheel first; {wheels[0]} is at y = {pos[0, 1]:.4f} m and "
                         f"{wheels[1]} at y = {pos[1, 1]:.4f} m in the root frame.")
    if abs(pos[0, 0] - pos[1, 0]) > 1e-6:
        raise InputError(f"base.wheels: the wheels are not coaxial (x = {pos[0, 0]:.4f} and {pos[1, 0]:.4f} m).")
    lateral = pos[:, 1]
    if spec.track is not None:
        lateral = pos[:, 1].mean() + np.array([-0.5, 0.5]) * spec.track
    child = {j.get("name"): j.find("child").get("link") for j in tree.findall("joint")}
    links = [child[w] for w in wheels]
    radii = [_collision_radius(tree, link) for link in links]
    radius = spec.radius
    if radius is None:
        if None in radii:
            height = float(pos[:, 2].mean())
            hint = (f" (the axles are {height:.4g} m above the root link's origin: the radius, if that origin "
                    "lies on the floor)" if height > 0 else "")
            raise InputError(f"base: the wheel radius is not in the URDF (no cylinder on the links of "
                             f"{', '.join(links)}); give base.radius in the task{hint}.")
        radius = float(np.mean(radii))
    urdf = {"radius": None if None in radii else float(np.mean(radii)), "track": float(abs(pos[0, 1] - pos[1, 1]))}
    M = pin.crba(full_model, data, q)  # a wheel's diagonal: its subtree's inertia about the axle
    spin = np.array([M[i, i] for i in (full_model.joints[full_model.getJointId(w)].idx_v for w in wheels)])
    return DiffDrive(tuple(wheels), float(radius), np.asarray(lateral, float), np.asarray(sense, float),
                     float(pos[:, 0].mean()), idle, spin, overridden_geometry(spec, urdf))


GEOMETRY_AGREES = 0.01  # relative: a task's radius or track this close to the URDF's says the same


def overridden_geometry(spec: BaseSpec, urdf: dict) -> str:
    """One line naming the task's radius and track that differ from the URDF's (``urdf``: its values, None
    where it has none) by more than GEOMETRY_AGREES, and that the task's are used; '' if none do."""
    read = {"radius": "its wheel links' cylinders", "track": "its wheel joints' positions"}
    differ = [key for key, given in (("radius", spec.radius), ("track", spec.track))
              if given is not None and urdf[key] is not None and abs(given - urdf[key]) > GEOMETRY_AGREES * urdf[key]]
    if not differ:
        return ""
    given = " and ".join(f"{key} {getattr(spec, key):.4g} m" for key in differ)
    said = " and ".join(f"{urdf[key]:.4g} m ({read[key]})" for key in differ)
    return (f"base: the task's wheel {given} {'is' if len(differ) == 1 else 'are'} used; the URDF says {said}")



def turn_drive_turn(t: np.ndarray, T: float, start, goal, track: float, least: float = 0.0):
    """A rest-to-rest base motion that meets the rolling constraints: turn on the spot towards the
    goal (or away from it, to drive backwards, whichever turns less), drive straight, turn to the
    goal's yaw. Each phase is a quintic; the time is shared by the square root of each phase's
    wheel travel, and each phase that moves lasts at least ``least`` (a short turn, e.g. to a goal
    slightly aside, would otherwise fall between two knots, which then miss its torques).

    Args:
        t: Knot times (m+1,) [s].
        start, goal: (x, y, yaw) of the base [m, m, rad].
        track: Distance between the wheels [m] (turning moves each wheel by track/2 per rad).
        least: Shortest phase [s] (a few knot intervals); ignored when the phases cannot all have it.

    Returns:
        Q, V, A of the virtual joints, each (m+1, 3).
    """
    from .kinematics import rest_to_rest

    x0, y0, a0 = start
    x1, y1, a1 = goal
    dx, dy = x1 - x0, y1 - y0
    length = float(np.hypot(dx, dy))
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi
    if length > 1e-9:
        heading = np.arctan2(dy, dx)
        options = [a0 + wrap(h - a0) for h in (heading, heading + np.pi)]
        heading = min(options, key=lambda h: abs(h - a0) + abs(a1 - h))
    else:
        heading = a0
    turns = (heading - a0, a1 - heading)
    effort = np.sqrt([abs(turns[0]) * track / 2, length, abs(turns[1]) * track / 2])
    if effort.sum() < 1e-12:
        effort = np.ones(3)
    spans = phase_spans(effort, T, least)
    ends = np.r_[0.0, np.cumsum(spans)]
    Q, V, A = np.zeros((len(t), 3)), np.zeros((len(t), 3)), np.zeros((len(t), 3))
    Q[:] = [x0, y0, a0]
    moves = [np.array([0.0, 0.0, turns[0]]), np.array([dx, dy, 0.0]), np.array([0.0, 0.0, turns[1]])]
    for k, move in enumerate(moves):
        span = ends[k + 1] - ends[k]
        if span <= 0:
            continue
        s, sd, sdd = rest_to_rest((t - ends[k]) / span, "quintic")
        inside = (t > ends[k]) & (t < ends[k + 1])
        Q += np.outer(s, move)
        V += np.outer(np.where(inside, sd, 0.0) / span, move)
        A += np.outer(np.where(inside, sdd, 0.0) / span**2, move)
    return Q, V, A


def phase_spans(effort, T: float, least: float) -> np.ndarray:
    """Durations of phases shared in proportion to ``effort``, each nonzero one at least ``least``."""
    effort = np.asarray(effort, float)
    spans = effort / effort.sum() * T
    moving = effort > 0
    if least * moving.sum() >= T:
        return spans
    short = np.zeros(len(spans), bool)
    while True:  # pin the short phases at ``least``, share the rest of the time among the others
        short |= moving & (spans < least)
        free = ~short & moving
        spans = np.where(short, least, 0.0)
        spans[free] = effort[free] / effort[free].sum() * (T - least * short.sum())
        if not (free & (spans < least)).any():
            return spans


def contact_velocities(robot, Q, V) -> dict:
    """Velocity of each driven wheel's contact point with the floor, from the URDF's own kinematics.

    The model is rebuilt with its wheel joints free; each wheel spins at the rate the drive gives
    it (:meth:`DiffDrive.wheel_speeds`), and Pinocchio moves the wheel's centre and frame. The
    contact point is the wheel's lowest point (centre minus r along the world's z); its velocity
    along the base's heading is the rolling error, across it the slip.

    Args:
        robot: A :class:`dlcc.robot.Robot` on a differential drive.
        Q, V: Configurations (N, nq) and velocities (N, nv) of ``robot.model``.

    Returns:
        ``{"slip_m_s": (N, 2), "rolling_m_s": (N, 2)}`` for the (right, left) wheels.
    """
    import pinocchio as pin

    from .robot import full_coordinates

    drive, model, full = robot.drive, robot.model, robot.full_model
    data = full.createData()
    wheel_ids = [full.getJointId(w) for w in drive.wheels]
    q_from, q_to, v_from, v_to = full_coordinates(model, full)
    Qf, Vf = np.tile(robot.full_q, (len(Q), 1)), np.zeros((len(Q), full.nv))
    Qf[:, q_to], Vf[:, v_to] = np.asarray(Q)[:, q_from], np.asarray(V)[:, v_from]
    Vf[:, [full.joints[jid].idx_v for jid in wheel_ids]] = drive.wheel_speeds(Q, V)
    slip, rolling = np.zeros((len(Q), 2)), np.zeros((len(Q), 2))
    for k, (q, v) in enumerate(zip(Qf, Vf)):
        pin.forwardKinematics(full, data, q, v)
        yaw = Q[k, model.joints[model.getJointId(VIRTUAL[2])].idx_q]
        heading, across = np.array([np.cos(yaw), np.sin(yaw), 0.0]), np.array([-np.sin(yaw), np.cos(yaw), 0.0])
        for w, jid in enumerate(wheel_ids):
            twist = pin.getVelocity(full, data, jid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            contact = twist.linear + np.cross(twist.angular, [0.0, 0.0, -drive.radius])
            slip[k, w], rolling[k, w] = contact @ across, contact @ heading
    return {"slip_m_s": slip, "rolling_m_s": rolling}
