"""The task file: a YAML description of what to carry where, validated with clear errors.

A task names the payload frame, the role of each joint, the start and goal of the end
effector, the motion time and knots, the actuator constants, and the ILP's tolerances.
See ``tasks/puma_paper.yaml`` for a commented example of every field.
"""

from __future__ import annotations

import ast
import math
import operator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .errors import InputError, read_user_text, require_file
from .optimize import MAX_KNOTS, TRANSCRIPTIONS, check_knots  # noqa: F401  (the command line's, re-exported)

if TYPE_CHECKING:
    from .base import BaseSpec

AXES = ("x", "y", "z")
PROFILES = ("quintic", "cubic")
MAX_MAGNITUDE = 1e9   # no time, torque, weight or position of a task comes near it
MIN_TIME = 1e-3       # s: shorter is no motion a drive makes
MIN_STALL = 1e-6      # N*m or N: a smaller stall torque is no motor
TOP_KEYS = {"description", "xacro_args", "payload_frame", "time", "knots", "joints", "start", "goal",
            "actuators", "limits", "tolerances", "weights", "max_iterations", "trust_region",
            "initial_guess", "transcription", "max_knots", "base", "velocity_limits"}


@dataclass
class Orientation:
    """The payload frame's orientation at a rest state: a full rotation, or one axis kept.

    Attributes:
        rpy: Roll, pitch, yaw [rad] of the full rotation (world frame), or None.
        axis: For one axis kept: the frame's own axis ("x", "y" or "z") ...
        along: ... and the world direction it points along (a unit vector).
    """

    rpy: tuple[float, float, float] | None = None
    axis: str | None = None
    along: tuple[float, float, float] | None = None


@dataclass
class Endpoint:
    """A rest state: a Cartesian pose of the payload frame, joint values, or a pose with some joints held.

    Attributes:
        position: ``axis: value`` [m] for the axes the task constrains (None for joint-space).
        joints: ``name: value`` of planned joints: every one in joint space; with a position, the
            ones held at these values while the others reach the pose.
        guess: ``name: value`` of planned joints to start the IK from (picks the branch).
        orientation: The payload frame's orientation, if the task constrains it.
    """

    position: dict[str, float] | None
    joints: dict[str, float]
    guess: dict[str, float]
    orientation: Orientation | None = None


@dataclass
class Prescribed:
    """A joint that follows a rest-to-rest profile from ``start`` to ``goal`` (eq 6, eq 50)."""

    start: float
    goal: float
    profile: str = "quintic"


@dataclass
class Tolerances:
    """Termination tolerances of eq 47-49 and of the dynamics defects."""

    eps1: float = 1e-4   # eq 47: final position [m, rad] / velocity error
    eps2: float = 1e-3   # eq 48: largest change of the state trajectory
    eps3: float = 1e-3   # eq 49: change of the payload [kg]
    defect: float = 1e-6  # largest residual of the discretized dynamics


@dataclass
class Task:
    """A validated task; see the module docstring."""

    payload_frame: str
    time: float
    knots: int
    planned: list[str]
    prescribed: dict[str, Prescribed]
    locked: dict[str, float]
    start: Endpoint
    goal: Endpoint
    actuators: dict[str, tuple[float, float | None]] = field(default_factory=dict)  # K2 None: K1 / URDF velocity
    unbounded: list[str] = field(default_factory=list)  # prescribed joints whose torque-speed line is not enforced
    limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    xacro_args: dict[str, str] = field(default_factory=dict)
    tolerances: Tolerances = field(default_factory=Tolerances)
    end_weight: float | list = 1e4   # W of eq 46, per unit of end-state error (or one per component)
    defect_weight: float = 1e2       # penalty on dynamics defects in the merit
    max_iterations: int = 300
    initial_radius: float = 0.25
    initial_guess: str = "joint_quintic"
    transcription: str = "rk4"
    max_knots: int | None = None   # knot cap of the refinement of a result that does not verify
    description: str = ""
    source: str = ""
    base: BaseSpec | None = None  # the mobile base; None: fixed
    velocity_limits: bool = False  # the planned joints' URDF velocity limits bound their speeds too


_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv, ast.Pow: operator.pow, ast.USub: operator.neg, ast.UAdd: operator.pos}


def number(value, where: str) -> float:
    """A float from a YAML scalar: a number or an arithmetic expression in ``pi`` ("2*pi/5 - pi")."""
    if isinstance(value, bool):
        raise InputError(f"{where}: expected a number, found {value!r}.")
    if isinstance(value, (int, float)):
        x = float(value)
    elif isinstance(value, str):
        x = _eval(value, where)
    else:
        raise InputError(f"{where}: expected a number, found {value!r}.")
    if not math.isfinite(x):
        raise InputError(f"{where}: expected a finite number, found {value!r}; give a real value.")
    if abs(x) > MAX_MAGNITUDE:
        raise InputError(f"{where}: {value!r} is beyond any physical value this task can hold (at most "
                         f"{MAX_MAGNITUDE:g} in SI units); give the real value.")
    return x


def _eval(text: str, where: str) -> float:
    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
            return _OPS[type(node.op)](ev(node.operand))
        raise ValueError
    try:
        return ev(ast.parse(text.strip(), mode="eval"))
    except (SyntaxError, ValueError, ZeroDivisionError):
        raise InputError(f"{where}: {text!r} is not a number; write a number or an expression in pi "
                         'such as "2*pi/5 - pi".') from None


def _mapping(value, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise InputError(f"{where}: expected a mapping (name: value), found {type(value).__name__}.")
    return value


def _names(value, where: str) -> list[str]:
    if value is None:
        return []
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise InputError(f"{where}: expected a list of joint names, found {value!r}.")
    return list(value)


def _vector3(value, where: str) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise InputError(f"{where}: expected three numbers [x, y, z], found {value!r}.")
    return tuple(number(v, f"{where}[{k}]") for k, v in enumerate(value))


def _orientation(raw, where: str) -> Orientation:
    raw = _mapping(raw, where)
    if set(raw) == {"rpy"}:
        rpy = _vector3(raw["rpy"], f"{where}.rpy")
        for k, (axis, value) in enumerate(zip(("roll", "pitch", "yaw"), rpy)):
            if abs(value) > 2 * math.pi:  # a full turn and more about one axis: almost surely degrees
                from .robot import degrees_refusal

                raise degrees_refusal(f"{where}.rpy[{k}]", "", value, f"the {axis} of the payload frame")
        return Orientation(rpy=rpy)
    if set(raw) == {"axis", "along"}:
        if raw["axis"] not in AXES:
            raise InputError(f"{where}.axis: the payload frame's axis must be x, y or z, found {raw['axis']!r}.")
        along = _vector3(raw["along"], f"{where}.along")
        norm = math.hypot(*along)
        if norm < 1e-9:
            raise InputError(f"{where}.along: the direction must not be zero, found {list(along)}.")
        return Orientation(axis=raw["axis"], along=tuple(a / norm for a in along))
    raise InputError(f"{where}: give either 'rpy: [roll, pitch, yaw]' (the full rotation of the payload "
                     "frame in the world, rad) or 'axis: z' with 'along: [0, 0, 1]' (one axis of the frame "
                     f"kept along a world direction, e.g. a load kept upright); found {sorted(raw)}.")


def _endpoint(raw, where: str) -> Endpoint:
    raw = _mapping(raw, where)
    extra = set(raw) - {"position", "orientation", "joints", "guess"}
    if extra:
        raise InputError(f"{where}: unknown key(s) {sorted(extra)}; allowed: position, orientation, joints, "
                         "guess.")
    if "position" not in raw and "joints" not in raw:
        raise InputError(f"{where}: give 'position' (Cartesian [x, y, z] of the payload frame, or a mapping "
                         "of some axes such as {x: 1.0, z: 0.5}; optionally with 'orientation'), 'joints' "
                         "(planned joint values), or both (the listed joints held, the others reaching the "
                         "position).")
    if "orientation" in raw and "position" not in raw:
        raise InputError(f"{where}: 'orientation' goes with a Cartesian 'position'; with 'joints' the "
                         "orientation follows from the joint values.")
    position = None
    if "position" in raw:
        p = raw["position"]
        if isinstance(p, list):
            if len(p) != 3:
                raise InputError(f"{where}.position: expected [x, y, z], found {len(p)} values.")
            p = dict(zip(AXES, p))
        p = _mapping(p, f"{where}.position")
        bad = set(p) - set(AXES)
        if bad or not p:
            raise InputError(f"{where}.position: axes must be among x, y, z; found {sorted(p)}.")
        position = {a: number(p[a], f"{where}.position.{a}") for a in AXES if a in p}
    joints = {k: number(v, f"{where}.joints.{k}") for k, v in _mapping(raw.get("joints"), where).items()}
    guess = {k: number(v, f"{where}.guess.{k}") for k, v in _mapping(raw.get("guess"), where).items()}
    orientation = _orientation(raw["orientation"], f"{where}.orientation") if "orientation" in raw else None
    return Endpoint(position, joints, guess, orientation)


def parse_task(raw, source: str = "<task>") -> Task:
    """Validate a task given as a mapping (parsed YAML) and return a :class:`Task`."""
    import numpy as np  # here, not at the top: the command line imports this module to parse arguments

    if not isinstance(raw, dict):
        raise InputError(f"{source}: a task file must be a YAML mapping, found {type(raw).__name__}.")
    extra = set(raw) - TOP_KEYS
    if extra:
        raise InputError(f"{source}: unknown key(s) {sorted(extra)}; allowed keys: {sorted(TOP_KEYS)}.")
    for key in ("payload_frame", "time", "knots", "joints", "start", "goal"):
        if key not in raw:
            raise InputError(f"{source}: missing required key '{key}'; see tasks/puma_paper.yaml for an "
                             "example of every field.")
    if not isinstance(raw["payload_frame"], str):
        raise InputError(f"{source}: payload_frame must be a frame name, found {raw['payload_frame']!r}.")
    T = number(raw["time"], "time")
    if T < MIN_TIME:
        raise InputError(f"time: the motion time must be at least {MIN_TIME:g} s (a real motion), found {T} s.")
    knots = raw["knots"]
    check_knots(knots, "knots")

    joints = _mapping(raw["joints"], "joints")
    bad = set(joints) - {"planned", "prescribed", "locked"}
    if bad:
        raise InputError(f"joints: unknown key(s) {sorted(bad)}; allowed: planned, prescribed, locked.")
    planned = _names(joints.get("planned"), "joints.planned")
    moving_base = isinstance(raw.get("base"), (dict, str)) and (raw["base"] if isinstance(raw["base"], str)
                                                                else raw["base"].get("kind", "fixed")) != "fixed"
    if not planned and not moving_base:  # a moving base plans its own x, y and yaw
        raise InputError("joints.planned: list at least one joint for the LP to plan.")
    prescribed = {}
    for name, spec in _mapping(joints.get("prescribed"), "joints.prescribed").items():
        spec = _mapping(spec, f"joints.prescribed.{name}")
        if "start" not in spec or "goal" not in spec:
            raise InputError(f"joints.prescribed.{name}: give 'start' and 'goal' values of the profile.")
        profile = spec.get("profile", "quintic")
        if profile not in PROFILES:
            raise InputError(f"joints.prescribed.{name}.profile: {profile!r} is not one of {PROFILES}.")
        prescribed[name] = Prescribed(number(spec["start"], f"joints.prescribed.{name}.start"),
                                      number(spec["goal"], f"joints.prescribed.{name}.goal"), profile)
    locked = {k: number(v, f"joints.locked.{k}")
              for k, v in _mapping(joints.get("locked"), "joints.locked").items()}
    seen: dict[str, str] = {}
    for role, names in (("planned", planned), ("prescribed", prescribed), ("locked", locked)):
        for n in names:
            if n in seen:
                raise InputError(f'joint "{n}" is both {seen[n]} and {role}; give each joint one role.')
            seen[n] = role

    actuators, unbounded = {}, []
    for name, spec in _mapping(raw.get("actuators"), "actuators").items():
        spec = _mapping(spec, f"actuators.{name}")
        extra = set(spec) - {"K1", "K2", "bounded"}
        if extra:
            raise InputError(f"actuators.{name}: unknown key(s) {sorted(extra)}; allowed: K1, K2, bounded.")
        bounded = spec.get("bounded", True)
        if not isinstance(bounded, bool):
            raise InputError(f"actuators.{name}.bounded: expected true or false, found {bounded!r}.")
        if not bounded:
            if name in planned:
                raise InputError(f"actuators.{name}.bounded: only a prescribed joint's torque-speed line may be "
                                 f"left unenforced, and {name} is planned; remove 'bounded: false' (the LP "
                                 "bounds every planned joint).")
            unbounded.append(name)
            if "K1" not in spec:  # the URDF's constants, reported but not enforced
                continue
        if "K1" not in spec:
            raise InputError(f"actuators.{name}: give K1 (stall torque [N*m] or force [N]) and K2.")
        K1 = number(spec["K1"], f"actuators.{name}.K1")
        K2 = number(spec["K2"], f"actuators.{name}.K2") if "K2" in spec else None  # None: from the URDF
        if K1 < MIN_STALL or (K2 is not None and K2 < 0):
            raise InputError(f"actuators.{name}: need K1 >= {MIN_STALL:g} (a real motor's stall torque or force) "
                             f"and K2 >= 0, found K1={K1}, K2={K2}.")
        actuators[name] = (K1, K2)
    limits = {}
    for name, spec in _mapping(raw.get("limits"), "limits").items():
        if not isinstance(spec, list) or len(spec) != 2:
            raise InputError(f"limits.{name}: expected [lower, upper], found {spec!r}.")
        lo, hi = number(spec[0], f"limits.{name}[0]"), number(spec[1], f"limits.{name}[1]")
        if hi <= lo:
            raise InputError(f"limits.{name}: upper {hi} must exceed lower {lo}.")
        limits[name] = (lo, hi)

    tol_raw = _mapping(raw.get("tolerances"), "tolerances")
    bad = set(tol_raw) - {"eps1", "eps2", "eps3", "defect"}
    if bad:
        raise InputError(f"tolerances: unknown key(s) {sorted(bad)}; allowed: eps1, eps2, eps3, defect.")
    tol = Tolerances(**{k: number(v, f"tolerances.{k}") for k, v in tol_raw.items()})
    if min(vars(tol).values()) <= 0:
        raise InputError(f"tolerances: every tolerance must be positive, found {vars(tol)}.")

    weights = _mapping(raw.get("weights"), "weights")
    bad = set(weights) - {"W", "defect"}
    if bad:
        raise InputError(f"weights: unknown key(s) {sorted(bad)}; allowed: W (eq 46), defect.")
    W_raw = weights.get("W", 1e4)
    if isinstance(W_raw, list):  # eq 46: one weight per end-state component
        W = [number(w, f"weights.W[{k}]") for k, w in enumerate(W_raw)]
        if len(W) != 2 * len(planned):
            raise InputError(f"weights.W: give one number, or {2 * len(planned)} (the planned joints' end "
                             f"positions, then their end velocities), found {len(W)}.")
    else:
        W = number(W_raw, "weights.W")
    Wd = number(weights.get("defect", 1e2), "weights.defect")
    if min(np.atleast_1d(W)) <= 0 or Wd <= 0:
        raise InputError("weights: W and defect must be positive.")
    iters = raw.get("max_iterations", 300)
    if isinstance(iters, bool) or not isinstance(iters, int) or iters < 1:
        raise InputError(f"max_iterations: expected a whole number of at least 1, found {iters!r}.")
    radius = number(raw.get("trust_region", 0.25), "trust_region")
    if radius <= 0:
        raise InputError("trust_region: the initial trust-region radius must be positive.")
    guess = raw.get("initial_guess", "joint_quintic")
    if guess not in ("joint_quintic", "cartesian_line"):
        raise InputError(f"initial_guess: {guess!r} is not known; use joint_quintic or cartesian_line.")
    transcription = raw.get("transcription", "rk4")
    if transcription not in TRANSCRIPTIONS:
        raise InputError(f"transcription: {transcription!r} is not known; use one of {TRANSCRIPTIONS}.")
    max_knots = raw.get("max_knots")
    if max_knots is not None:
        check_knots(max_knots, "max_knots")
    xargs = {str(k): str(v) for k, v in _mapping(raw.get("xacro_args"), "xacro_args").items()}
    from .base import parse_base

    base = parse_base(raw.get("base"), number)
    speeds = raw.get("velocity_limits", False)
    if not isinstance(speeds, bool):
        raise InputError(f"velocity_limits: expected true or false, found {speeds!r}. True bounds each planned "
                         "joint's speed by its URDF velocity limit as well as by its torque-speed line.")
    return Task(base=base, velocity_limits=speeds, payload_frame=raw["payload_frame"], time=T, knots=knots, planned=planned,
                prescribed=prescribed, locked=locked, start=_endpoint(raw["start"], "start"),
                goal=_endpoint(raw["goal"], "goal"), actuators=actuators, unbounded=unbounded, limits=limits,
                xacro_args=xargs, tolerances=tol, end_weight=W, defect_weight=Wd, max_iterations=iters,
                initial_radius=radius, initial_guess=guess, transcription=transcription,
                max_knots=max_knots, description=str(raw.get("description", "")), source=source)


def load_task_mapping(path) -> dict:
    """Read a task YAML file as a mapping, unvalidated (sweeps vary its fields before validating)."""
    import yaml  # here, not at the top: the command line imports this module to parse arguments

    path = Path(path)
    require_file(path, "task", "a task YAML file")
    text = read_user_text(path, "task", "YAML")
    try:
        return _safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise InputError(f'task file "{path}" is not valid YAML{at}: '
                         f'{getattr(exc, "problem", exc)}. Fix the syntax (indentation, colons).') from None


def _safe_load(text: str):
    """``yaml.safe_load(text)``, parsed by libyaml where PyYAML was built with it (1.4 ms instead of 13 on
    tasks/puma_shoulder_origin.yaml; the same constructor and resolver, so the same values). A text
    libyaml refuses is parsed again by PyYAML's own parser, whose messages name the problem better
    ("found character '\\t' that cannot start any token")."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", None)
    if loader is not None:
        try:
            return yaml.load(text, Loader=loader)
        except yaml.YAMLError:
            pass
    return yaml.safe_load(text)


def load_task(path) -> Task:
    """Read and validate a task YAML file."""
    return parse_task(load_task_mapping(path), str(path))
