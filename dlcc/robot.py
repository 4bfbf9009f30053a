"""xacro/URDF -> Pinocchio model, joint roles, payload frame and actuator constants."""

from __future__ import annotations

import functools
import os
import xml.dom.minidom
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import InputError, read_user_text, require_file
from .urdf import build_model, declare_world, frame_id, reduced_model

if TYPE_CHECKING:
    import pinocchio as pin

    from .base import DiffDrive

#: Scale of the unused torque slot of a wheeled base's yaw (the LP pins it at zero; this sizes its
#: trust region and never bounds it).
UNUSED_SLOT_K1 = 1.0

#: Joint types whose configuration is a plain scalar (so a box limit is linear in it).
SCALAR_JOINTS = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned",
                 "JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


def render_urdf(path: str | os.PathLike, xacro_args: dict | None = None) -> str:
    """Return the URDF text of ``path``, running xacro first when the file is a xacro.

    A process reads each file once (while it is unchanged): a sweep's worker solves many points of
    one model.

    Args:
        path: A ``.urdf`` or ``.xacro`` (``.urdf.xacro``) file.
        xacro_args: ``name: value`` mappings for xacro ``<xacro:arg>`` (ignored for plain URDF).
    """
    path = model_file(path)
    require_file(path, "model", "a .urdf or .xacro file")
    args = tuple(sorted((str(k), str(v)) for k, v in (xacro_args or {}).items()))
    return _rendered(str(path.resolve()), path.stat().st_mtime_ns, args)


@functools.lru_cache(maxsize=16)
def _rendered(path: str, mtime_ns: int, xacro_args: tuple) -> str:
    """The URDF text of one version of a model file (see :func:`render_urdf`)."""
    path = Path(path)
    xacro_args = dict(xacro_args)
    if path.suffix == ".xacro":
        import xacro  # imported here: it is slow to import and only xacro files need it

        mappings = {str(k): str(v) for k, v in (xacro_args or {}).items()}
        try:
            doc = xacro.process_file(str(path), mappings=dict(mappings))
        except Exception as exc:  # xacro raises many kinds; all are the user's file
            raise InputError(f'xacro could not process "{path}": {exc}. Fix the xacro file or the '
                             f'xacro_args of the task ({mappings or "none given"}).') from None
        if mappings:
            check_xacro_args(path, [path, *map(Path, xacro.all_includes)], mappings)
        return doc.toxml()
    text = read_user_text(path, "model", "URDF")
    try:
        xml.dom.minidom.parseString(text)
    except Exception as exc:
        raise InputError(f'"{path}" is not well-formed XML ({exc}); fix the URDF file.') from None
    return text


def check_xacro_args(path: Path, files: list[Path], mappings: dict) -> None:
    """Refuse xacro_args that the xacro file and the files it includes neither declare
    (``<xacro:arg name=...>``) nor read (``$(arg ...)``): xacro ignores them without a word."""
    import difflib
    import re

    declared: set[str] = set()
    for f in files:
        try:
            text = f.read_text(errors="replace")
        except OSError:
            continue
        declared.update(re.findall(r"<xacro:arg\b[^>]*?\bname\s*=\s*[\"']([^\"']+)[\"']", text))
        declared.update(re.findall(r"\$\(arg\s+([^\s)]+)\s*\)", text))
        declared.update(re.findall(r"xacro\.arg\(\s*[\"']([^\"']+)[\"']", text))
    unknown = [n for n in mappings if n not in declared]
    if not unknown:
        return
    names = ", ".join(f'"{n}"' for n in unknown)
    close = [(n, m[0]) for n in unknown if (m := difflib.get_close_matches(n, sorted(declared), n=1))]
    guess = (f' Did you mean "{close[0][1]}"?' if len(unknown) == 1 else
             " Did you mean " + ", ".join(f'"{m}" for "{n}"' for n, m in close) + "?") if close else ""
    own = f"its arguments: {', '.join(sorted(declared))}" if declared else "it declares none"
    raise InputError(f"xacro_args: {names} {'is not an argument' if len(unknown) == 1 else 'are not arguments'} "
                     f'of "{path.name}" or the files it includes ({own}), so xacro would ignore '
                     f"{'it' if len(unknown) == 1 else 'them'}.{guess} Fix the name, or remove it from xacro_args.")


def model_file(path) -> Path:
    """A model's file; ``example-robot-data/...`` that is not a local path means the installed
    example-robot-data's file (``example-robot-data/robots/tiago_description/robots/tiago.urdf``)."""
    from .packages import ERD, example_robot_data_share

    path = Path(path)
    if not path.exists() and path.parts and path.parts[0] == ERD:
        share = example_robot_data_share()
        if share is not None and (share / path).is_file():
            return share / path
    return path


@dataclass
class Actuator:
    """DC-motor torque-speed line of one joint (eq 36-37): ``|tau + K2*qd| <= K1``."""

    K1: float
    K2: float


@dataclass
class Robot:
    """A Pinocchio model reduced to its moving (planned and prescribed) joints.

    Attributes:
        model: Reduced model; locked joints are welded at their values.
        planned: Names of the joints the LP plans, in model order.
        prescribed: Names of the joints that follow a given profile, in model order.
        locked: ``name: value`` of the joints welded in place.
        payload_frame: Frame whose origin carries the point-mass payload.
        actuators: ``name: Actuator`` for every moving joint.
        limits: ``name: (lower, upper)`` for every scalar moving joint with finite limits.
        speeds: ``name: velocity limit`` of the planned joints whose URDF gives one, [rad/s or m/s];
            bounds only where the task asks (``velocity_limits: true``).
        urdf: The URDF text the model was built from (for viewers).
        model_path: The file the URDF came from.
        defaulted: Names of the locked joints the task does not list (held at their default).
        held_lines: ``name: Actuator`` of the held (locked or defaulted) joints whose motors hold them,
            their torque bounded by K1 (:mod:`dlcc.held`): each with an effort in the URDF or constants in
            the task, but for a differential drive's wheels and ``bounded: false``.
        full_model, full_q: The URDF's model before the held joints were welded, and its configuration
            with them at their values.
    """

    model: pin.Model
    planned: list[str]
    prescribed: list[str]
    locked: dict[str, float]
    payload_frame: str
    actuators: dict[str, Actuator]
    limits: dict[str, tuple[float, float]]
    urdf: str
    model_path: str
    defaulted: list[str] = field(default_factory=list)
    base_kind: str = "fixed"
    drive: DiffDrive | None = None  # the differential drive's wheels (base_kind "diff_drive")
    speeds: dict[str, float] = field(default_factory=dict)
    held_lines: dict[str, Actuator] = field(default_factory=dict)
    full_model: pin.Model | None = None
    full_q: np.ndarray | None = None
    payload_frame_id: int = field(init=False)
    vp: np.ndarray = field(init=False)
    vr: np.ndarray = field(init=False)

    def __post_init__(self):
        self.payload_frame_id = frame_id(self.model, self.payload_frame)
        self.vp = np.array([self.v_index(n) for n in self.planned], dtype=int)
        self.vr = np.array([self.v_index(n) for n in self.prescribed], dtype=int)

    def joint_id(self, name: str) -> int:
        return self.model.getJointId(name)

    def v_index(self, name: str) -> int:
        return self.model.joints[self.joint_id(name)].idx_v

    def q_index(self, name: str) -> int:
        return self.model.joints[self.joint_id(name)].idx_q

    def is_scalar(self, name: str) -> bool:
        return self.model.joints[self.joint_id(name)].shortname() in SCALAR_JOINTS

    @property
    def n(self) -> int:
        """Number of planned joints."""
        return len(self.planned)

    @property
    def lined(self) -> np.ndarray:
        """Indices into ``planned`` of the slots bounded by their own joint's torque-speed line (all
        but a differential drive's base slots, whose wheels' lines take their place)."""
        return np.arange(3 if self.drive is not None else 0, self.n)

    def held(self) -> str:
        """One line naming the locked joints and the values they are held at (a differential drive's
        wheels, welded in the model, are its actuators, not held)."""
        driving = self.drive.wheels if self.drive is not None else ()
        held = {n: v for n, v in self.locked.items() if n not in driving}
        if not held:
            return "held joints: none"
        tag = lambda n: " (default)" if n in self.defaulted else ""
        return "held joints: " + ", ".join(f"{n} {v:.4g}{tag(n)}" for n, v in held.items())

    def losses(self) -> str:
        """One line naming the moving joints (and a differential drive's wheels) whose URDF gives
        ``<dynamics damping friction>``, which the rigid-body dynamics (eq 10) leave out; '' if none."""
        full = self.full_model
        if full is None:
            return ""
        named = []
        for n in [*self.planned, *self.prescribed, *(self.drive.wheels if self.drive is not None else ())]:
            if not full.existJointName(n):
                continue
            j = full.joints[full.getJointId(n)]
            damping, friction = float(full.damping[j.idx_v]), float(full.friction[j.idx_v])
            if damping > 0.0 or friction > 0.0:
                wheel = self.drive is not None and n in self.drive.wheels
                linear = j.shortname().startswith("JointModelP") and not wheel
                parts = ([f"damping {damping:g} {'N*s/m' if linear else 'N*m*s/rad'}"] if damping > 0.0 else []) + \
                    ([f"friction {friction:g} {'N' if linear else 'N*m'}"] if friction > 0.0 else [])
                named.append(f"{n} ({', '.join(parts)})")
        if not named:
            return ""
        shown = ", ".join(named[:4]) + (f" and {len(named) - 4} more" if len(named) > 4 else "")
        return (f"joint losses: the URDF gives {shown}; the dynamics are the rigid bodies' (eq 10), so the torques "
                "and lines leave these out. Where they are the drive's, fold them into its line: K2 plus the "
                "damping and K1 less the friction (exact for the damping, safe for the friction)")

    def actuator(self, name: str) -> Actuator:
        """The torque-speed line of a torque slot: a joint's own, or on a differential drive the
        right and left wheels' for the slots of base_x and base_y (base_yaw's slot is unused)."""
        if self.drive is not None and name in ("base_x", "base_y", "base_yaw"):
            if name == "base_yaw":
                return Actuator(UNUSED_SLOT_K1, 0.0)
            return self.actuators[self.drive.wheels[0 if name == "base_x" else 1]]
        return self.actuators[name]

    def K1(self, names) -> np.ndarray:
        return np.array([self.actuator(n).K1 for n in names])

    def K2(self, names) -> np.ndarray:
        return np.array([self.actuator(n).K2 for n in names])

    def label(self, name: str) -> str:
        """The actuator a torque slot stands for (a wheel on a differential drive), for messages."""
        if self.drive is not None and name in ("base_x", "base_y"):
            return self.drive.wheels[0 if name == "base_x" else 1]
        return name


def urdf_actuator(effort: float, velocity: float) -> Actuator:
    """A joint's line from its URDF: the effort as stall torque K1, the velocity as no-load speed K1 / K2
    (no speed bound, K2 = 0, where the URDF gives none)."""
    return Actuator(effort, effort / velocity if np.isfinite(velocity) and velocity > 0 else 0.0)


def task_actuator(name: str, constants: tuple, velocity: float) -> Actuator:
    """A joint's line from the task's K1 and K2; without K2, K1 over the URDF's velocity limit (the
    no-load speed the URDF's own constants have), refused where the URDF gives none."""
    K1, K2 = constants
    if K2 is None:
        if not (np.isfinite(velocity) and velocity > 0):
            raise InputError(f"actuators.{name}: K1 is given without K2, and the model gives \"{name}\" no velocity "
                             "limit to take its no-load speed from (K2 = K1 / velocity, as without constants). "
                             "Give K2 (K1 over the no-load speed), or K2: 0 for no speed limit.")
        K2 = K1 / velocity
    return Actuator(K1, K2)


def full_coordinates(reduced: pin.Model, full: pin.Model):
    """Where a reduced model's coordinates sit in the full model it was reduced from (the same joints, by
    name): index arrays (q_from, q_to, v_from, v_to), ``q_full[..., q_to] = q[..., q_from]``."""
    q_from, q_to, v_from, v_to = [], [], [], []
    for name in moving_joints(reduced):
        r, f = reduced.joints[reduced.getJointId(name)], full.joints[full.getJointId(name)]
        q_from += range(r.idx_q, r.idx_q + r.nq)
        q_to += range(f.idx_q, f.idx_q + f.nq)
        v_from += range(r.idx_v, r.idx_v + r.nv)
        v_to += range(f.idx_v, f.idx_v + f.nv)
    return tuple(np.array(i, dtype=int) for i in (q_from, q_to, v_from, v_to))


def moving_joints(model: pin.Model) -> list[str]:
    """Names of the joints with at least one degree of freedom, in model order."""
    return [model.names[i] for i in range(1, model.njoints) if model.joints[i].nv > 0]


def load_robot(model_path, task) -> Robot:
    """Build the :class:`Robot` a task asks for from a URDF/xacro file.

    Args:
        model_path: Path of the ``.urdf`` or ``.xacro`` file.
        task: A validated :class:`dlcc.task.Task`.
    """
    import pinocchio as pin  # here: the viewers read URDFs through this module without Pinocchio

    from .base import VIRTUAL, diff_drive_geometry, add_planar_root

    model_path = model_file(model_path)
    urdf = declare_world(render_urdf(model_path, task.xacro_args))
    kind = task.base.kind if task.base is not None else "fixed"
    planned_names = list(task.planned)
    if kind != "fixed":  # the base's virtual joints are planned; a diff drive's wheels are its actuators
        urdf = add_planar_root(urdf, str(model_path))
    full = build_model(urdf, str(model_path))
    drive = diff_drive_geometry(task.base, urdf, full, str(model_path)) if kind == "diff_drive" else None
    if kind != "fixed":
        planned_names = [n for n in VIRTUAL if n not in planned_names] + planned_names
        if drive is not None:
            planned_names = [n for n in planned_names if n not in drive.wheels]
            if any(w in task.prescribed or w in task.locked for w in drive.wheels):
                raise InputError(f"the wheels {', '.join(drive.wheels)} drive the base; leave them out of "
                                 "joints.prescribed and joints.locked.")
    names = moving_joints(full)
    if not names:
        raise InputError(f'"{model_path}" has no moving joint; a mobile manipulator needs at least '
                         "its base joint and one arm joint.")
    roles = {**{n: "planned" for n in planned_names}, **{n: "prescribed" for n in task.prescribed},
             **{n: "locked" for n in task.locked}}
    unknown = [n for n in roles if n not in names]
    if unknown:
        raise InputError(f"joint(s) {', '.join(repr(u) for u in unknown)} named in the task are not "
                         f"moving joints of the model; moving joints: {', '.join(names)}.")
    if not full.existFrame(task.payload_frame):
        frames = ", ".join(dict.fromkeys(f.name for f in full.frames if f.name != "universe"))
        raise InputError(f'payload frame "{task.payload_frame}" not in model; frames: {frames}.')
    for n, bounds in task.limits.items():
        if n in names:
            check_limit_angles(full, n, bounds, virtual=kind != "fixed" and n in VIRTUAL)

    # Locked joints are welded at the task's value; unlisted ones at the neutral pose within limits.
    held = [n for n in names if roles.get(n, "locked") == "locked"]
    if drive is not None and any(n in VIRTUAL for n in task.prescribed):
        raise InputError("a diff_drive base rolls where its wheels drive it: plan base_x, base_y and "
                         "base_yaw rather than prescribe them.")
    locked = {n: held_value(full, n, task) for n in held}
    q_ref = pin.neutral(full)
    for n, value in locked.items():
        set_value(full, q_ref, n, value)
    lock_ids = [full.getJointId(n) for n in locked]
    model = reduced_model(full, lock_ids, q_ref) if lock_ids else full

    order = moving_joints(model)
    planned = [n for n in order if roles.get(n) == "planned"]
    prescribed = [n for n in order if roles.get(n) == "prescribed"]
    from .model_check import check_model

    check_model(model, model_path, planned)

    actuators, limits, speeds = {}, {}, {}
    if drive is not None:  # the wheels' lines: the task's constants, else the URDF's effort and velocity
        for w in drive.wheels:
            j = full.joints[full.getJointId(w)]
            effort, speed = float(full.effortLimit[j.idx_v]), float(full.velocityLimit[j.idx_v])
            if w in task.actuators:
                actuators[w] = task_actuator(w, task.actuators[w], speed)
            elif np.isfinite(effort) and effort > 0:
                actuators[w] = urdf_actuator(effort, speed)
            else:
                raise InputError(f'wheel joint "{w}" has no actuator constants: give K1 and K2 under actuators '
                                 "in the task, or an effort limit in the URDF.")
    for n in planned + prescribed:
        if drive is not None and n in VIRTUAL:  # no motor: the wheels drive them; the floor bounded by the task
            lo, hi = task.limits.get(n, (-np.inf, np.inf))
            if np.isfinite(lo) and np.isfinite(hi) and hi > lo:
                limits[n] = (float(lo), float(hi))
            continue

        jid = model.getJointId(n)
        j = model.joints[jid]
        if j.nv != 1 and n in prescribed:
            raise InputError(f'prescribed joint "{n}" must have one degree of freedom.')
        effort = float(model.effortLimit[j.idx_v]) if j.nv == 1 else np.inf
        speed = float(model.velocityLimit[j.idx_v]) if j.nv == 1 else np.inf
        if n in planned and np.isfinite(speed) and speed > 0:
            speeds[n] = speed
        if n in task.actuators:
            actuators[n] = task_actuator(n, task.actuators[n], speed)
        elif np.isfinite(effort) and effort > 0:
            actuators[n] = urdf_actuator(effort, speed)
        elif n in planned and n in VIRTUAL:  # the planar base's own joints: no URDF to take them from
            raise InputError(f'the planar base\'s joint "{n}" has no actuator constants: give K1 and K2 for '
                             f'each of {", ".join(VIRTUAL)} under actuators in the task (K1 the largest force in N, '
                             'or torque in N*m for base_yaw; K2 = K1 over the top speed).')
        elif n in planned:
            raise InputError(f'planned joint "{n}" has no actuator constants: give K1 and K2 under '
                             "actuators in the task, or an effort limit in the URDF.")
        if j.shortname() in SCALAR_JOINTS:
            lo, hi = float(model.lowerPositionLimit[j.idx_q]), float(model.upperPositionLimit[j.idx_q])
            lo, hi = task.limits.get(n, (lo, hi))
            if n in VIRTUAL and n not in task.limits and kind != "fixed":
                continue  # the floor is unlimited unless the task bounds it
            if np.isfinite(lo) and np.isfinite(hi) and hi > lo:
                limits[n] = (float(lo), float(hi))
    unknown = [n for n in task.actuators if n not in names]
    if unknown:
        raise InputError(f"actuators: {', '.join(repr(u) for u in unknown)} {'is not a moving joint' if len(unknown) == 1 else 'are not moving joints'} "
                         f"of the model, so {'its' if len(unknown) == 1 else 'their'} constants would be ignored; "
                         f"moving joints: {', '.join(names)}.")
    if drive is not None and any(n in VIRTUAL for n in task.actuators):
        raise InputError(f"actuators: a diff_drive base is driven by its wheels ({', '.join(drive.wheels)}), so "
                         "constants for base_x, base_y or base_yaw would be ignored; give the wheels' K1 and K2 "
                         "instead.")
    return Robot(model=model, planned=planned, prescribed=prescribed, locked=locked,
                 payload_frame=task.payload_frame, actuators=actuators, limits=limits,
                 urdf=urdf, model_path=str(model_path), defaulted=[n for n in held if n not in task.locked],
                 base_kind=kind, drive=drive, speeds=speeds, held_lines=held_lines(full, locked, task, drive),
                 full_model=full, full_q=q_ref)


PASSIVE = ("wheel", "caster", "suspension")  # joints so named roll or spring: no motor holds them


def held_lines(full: pin.Model, locked: dict, task, drive) -> dict[str, Actuator]:
    """The held joints whose motors must hold them (:attr:`Robot.held_lines`): K1 from the task, else
    the URDF's effort; none for a joint named like a wheel, caster or suspension unless the task gives
    its K1 (TIAGo's casters and suspension are passive), nor for ``bounded: false``."""
    out = {}
    for n in locked:
        j = full.joints[full.getJointId(n)]
        passive = any(word in n.lower() for word in PASSIVE) and n not in task.actuators
        if passive or n in task.unbounded or j.nv != 1 or (drive is not None and n in drive.wheels):
            continue
        effort = task.actuators[n][0] if n in task.actuators else float(full.effortLimit[j.idx_v])
        if np.isfinite(effort) and effort > 0:
            out[n] = Actuator(float(effort), 0.0)  # held still: the line at rest
    return out


def set_value(model: pin.Model, q: np.ndarray, name: str, value) -> None:
    """Write one joint's value (distance, or angle also for a continuous joint's cos/sin) into
    configurations ``q`` (..., nq), in place."""
    value_writer(model, name)(q, value)


def value_writer(model: pin.Model, name: str):
    """``write(q, value)``, which does what :func:`set_value` does for this joint, the joint looked up
    once (the re-simulation writes the prescribed joints at every evaluation)."""
    j = model.joints[model.getJointId(name)]
    i = j.idx_q
    if j.nq == 1:
        def write(q, value):
            q[..., i] = value
    elif j.nq == 2 and j.nv == 1:  # continuous: (cos, sin) of the angle
        def write(q, value):
            q[..., i], q[..., i + 1] = np.cos(value), np.sin(value)
    else:
        raise InputError(f'joint "{name}" has {j.nq} configuration coordinates and cannot be held at '
                         "a single value; make it planned instead.")
    return write


def joint_limits(model: pin.Model, name: str, task) -> tuple[float, float]:
    """Position limits of a joint: the task's, else the URDF's (infinite for continuous joints and
    when the URDF gives no range)."""
    if name in task.limits:
        return task.limits[name]
    j = model.joints[model.getJointId(name)]
    lo, hi = (float(model.lowerPositionLimit[j.idx_q]), float(model.upperPositionLimit[j.idx_q])) \
        if j.shortname() in SCALAR_JOINTS else (-np.inf, np.inf)
    return (lo, hi) if hi > lo else (-np.inf, np.inf)  # no range given: unlimited


def check_limit_angles(model: pin.Model, name: str, bounds, virtual: bool = False) -> None:
    """Refuse a task's limit of an angle joint beyond a full turn that the URDF's own limits do not
    reach (a continuous joint and a moving base's yaw have none): almost surely degrees, as an end's
    value would be. A prismatic joint's limits are lengths, left alone."""
    j = model.joints[model.getJointId(name)]
    lo, hi = np.inf, -np.inf  # none: no value beyond a full turn within them
    if j.shortname() in SCALAR_JOINTS and not virtual:
        lo, hi = float(model.lowerPositionLimit[j.idx_q]), float(model.upperPositionLimit[j.idx_q])
    for k, value in enumerate(bounds):
        if beyond_a_turn(model, name, value, lo, hi):
            raise degrees_refusal(f"limits.{name}[{k}]", name, value)


def beyond_a_turn(model: pin.Model, name: str, value: float, lo: float = np.inf, hi: float = -np.inf) -> bool:
    """Whether ``value`` of joint ``name`` is an angle beyond a full turn that its finite limits [lo, hi]
    (none by default) do not admit: almost surely degrees (:func:`degrees_refusal`)."""
    revolute = model.joints[model.getJointId(name)].shortname().startswith("JointModelR")
    return revolute and abs(value) > 2 * np.pi and not (np.isfinite(lo) and np.isfinite(hi) and lo <= value <= hi)


def degrees_refusal(where: str, name: str, value: float, angle: str | None = None) -> InputError:
    """The refusal of an angle beyond a full turn that the joint's limits do not admit: almost surely
    degrees, given back in radians and, where exact, as an expression in pi. ``angle`` names an angle
    that is not a joint's ("the pitch of the payload frame")."""
    from fractions import Fraction

    fraction = Fraction(value / 180).limit_denominator(12)
    written = {1: "pi", -1: "-pi"}.get(fraction.numerator, f"{fraction.numerator}*pi") + \
        (f"/{fraction.denominator}" if fraction.denominator != 1 else "")
    exact = abs(float(fraction) * 180 - value) < 1e-9
    angle = angle or f'the angle of joint "{name}"'
    return InputError(f'{where}: {value:g} is more than a full turn (2*pi = 6.283 rad) for {angle}, '
                      f"almost surely degrees. Give it in radians: {value:g} degrees is {np.deg2rad(value):.6g} rad"
                      f"{f', written {chr(34)}{written}{chr(34)}' if exact else ''} (expressions in pi are accepted).")


def held_value(model: pin.Model, name: str, task) -> float:
    """The value a locked joint is welded at: the task's, checked against the joint's limits, or
    for an unlisted joint the neutral pose (0) clamped into its limits."""
    lo, hi = joint_limits(model, name, task)
    if name not in task.locked:
        return float(np.clip(0.0, lo, hi))
    value = float(task.locked[name])
    if beyond_a_turn(model, name, value, lo, hi):
        raise degrees_refusal(f"joints.locked.{name}", name, value)
    if not lo - 1e-9 <= value <= hi + 1e-9:
        raise InputError(f'joints.locked.{name}: {value:g} is outside the joint\'s limits [{lo:g}, {hi:g}]; '
                         f"lock it at a value within them, widen them under limits in the task, or leave "
                         f"it out to hold it at {float(np.clip(0.0, lo, hi)):g}.")
    return value
