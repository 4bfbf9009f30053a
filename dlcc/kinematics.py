"""Augmented Jacobian (eq 5), inverse kinematics of the endpoints, singularities (eq 7, 52), and
the pose of the payload frame at a free end (its residual and Jacobian)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import InputError
from .robot import Robot, beyond_a_turn, degrees_refusal, set_value
from .task import AXES, Endpoint, Orientation

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
SINGULAR_RATIO = 1e-6  # smallest / largest singular value of J_a below which an endpoint is refused


def set_joint(robot: Robot, q: np.ndarray, name: str, value) -> None:
    """Write one joint's value (angle or distance) into configurations ``q`` (..., nq), in place."""
    set_value(robot.model, q, name, value)


def joint_values(robot: Robot, Q: np.ndarray, name: str) -> np.ndarray:
    """One scalar joint's values along configurations ``Q`` (..., nq); angles for continuous joints."""
    j = robot.model.joints[robot.joint_id(name)]
    if j.nq == 1:
        return Q[..., j.idx_q]
    return np.arctan2(Q[..., j.idx_q + 1], Q[..., j.idx_q])


def payload_position(robot: Robot, q: np.ndarray) -> np.ndarray:
    """World position [m] of the payload frame at configuration ``q``."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.payload_frame_id].translation.copy()


def augmented_jacobian(robot: Robot, q: np.ndarray, axes, held=()) -> np.ndarray:
    """``J_a = (J; J_z)`` of eq 5 over all moving joints, columns in velocity order.

    ``J`` is the payload frame's linear Jacobian on ``axes``; ``J_z`` holds one selector row per
    prescribed joint (the redundancy variable of eq 6 is the joint itself, e.g. eq 50) and per
    planned joint ``held`` at the end.
    """
    model, data = robot.model, robot.model.createData()
    J = pin.computeFrameJacobian(model, data, q, robot.payload_frame_id, LWA).reshape(6, -1)[:3]
    rows = [J[[AXES.index(a) for a in axes]]]
    selected = list(robot.vr) + [robot.v_index(n) for n in held]
    Jz = np.zeros((len(selected), model.nv))
    Jz[np.arange(len(selected)), selected] = 1.0
    rows.append(Jz)
    return np.vstack(rows)


def check_singularity(robot: Robot, q: np.ndarray, axes, where: str, held=()) -> float:
    """Return ``det(J_a)`` at ``q``; refuse a (near-)singular endpoint, naming the lost motion."""
    Ja = augmented_jacobian(robot, q, axes, held)
    names = [robot.model.names[i] for i in range(1, robot.model.njoints)]
    if Ja.shape[0] != Ja.shape[1]:
        raise InputError(
            f"the augmented Jacobian at the {where} is {Ja.shape[0]}x{Ja.shape[1]}: {len(axes)} task "
            f"axes plus {len(robot.prescribed) + len(held)} prescribed or held joint(s) must equal the "
            f"{Ja.shape[1]} moving joints; prescribe or lock joints, or constrain more axes.")
    U, s, Vt = np.linalg.svd(Ja)
    if s[-1] <= SINGULAR_RATIO * s[0]:
        null = Vt[-1]
        big = np.argsort(-np.abs(null))
        moving = ", ".join(f"{names[i]} {null[i]:+.2f}" for i in big if abs(null[i]) > 0.05)
        raise InputError(
            f"the {where} pose is singular: det(J_a) = {np.linalg.det(Ja):.3g} (eq 7), smallest singular "
            f"value {s[-1]:.2e}. The joint motion ({moving}) does not move the payload frame along "
            f"{'/'.join(axes)} nor the prescribed or held joints. Move the {where} point or choose another "
            "branch with 'guess'.")
    return float(np.linalg.det(Ja))


def newton_ik(robot: Robot, q: np.ndarray, axes, target: np.ndarray, iterations: int = 200, held=()):
    """Planned joints moving the payload frame to ``target`` on ``axes`` from ``q`` (eq 9, damped
    Newton on the manifold), the ``held`` ones kept where they are; returns the configuration and
    the remaining distance [m]."""
    model, data = robot.model, robot.model.createData()
    rows = [AXES.index(a) for a in axes]
    vp = np.array([robot.v_index(n) for n in robot.planned if n not in held], dtype=int)
    dq = np.zeros(model.nv)
    for _ in range(iterations):
        pin.framesForwardKinematics(model, data, q)
        r = data.oMf[robot.payload_frame_id].translation[rows] - target
        if np.linalg.norm(r) < 1e-12:
            break
        J = pin.computeFrameJacobian(model, data, q, robot.payload_frame_id, LWA).reshape(6, -1)[rows][:, vp]
        step = -np.linalg.solve(J.T @ J + 1e-10 * np.eye(len(vp)), J.T @ r)
        dq[:] = 0.0
        dq[vp] = step * min(1.0, 0.5 / max(np.abs(step).max(), 1e-300))
        q = pin.integrate(model, q, dq)
    pin.framesForwardKinematics(model, data, q)
    return q, float(np.linalg.norm(data.oMf[robot.payload_frame_id].translation[rows] - target))


class PoseTarget:
    """The payload frame's pose at a free rest state: a position on some axes, and optionally a
    rotation or one axis kept along a world direction; and the planned joints ``held`` there.

    Its residual vanishes on the pose with the held joints at their values; with more planned
    joints than task rows the end configuration is left to the optimizer, tied to the pose by the
    residual's linearization.
    """

    def __init__(self, position: dict[str, float], orientation: Orientation | None,
                 held: dict[str, float] | None = None):
        self.axes = [AXES.index(a) for a in position]
        self.position = np.array(list(position.values()), float)
        self.rotation = pin.rpy.rpyToMatrix(*orientation.rpy) if orientation and orientation.rpy else None
        self.axis = AXES.index(orientation.axis) if orientation and orientation.axis else None
        self.along = np.array(orientation.along) if self.axis is not None else None
        self.held = dict(held or {})

    @property
    def turns(self) -> int:
        """Rows of the orientation."""
        return 3 if self.rotation is not None or self.axis is not None else 0

    @property
    def rows(self) -> int:
        return len(self.axes) + self.turns + len(self.held)

    @property
    def rank(self) -> int:
        """Independent rows: an axis kept along a direction fixes two of the three rotations."""
        return len(self.axes) + (3 if self.rotation is not None else 2 if self.axis is not None else 0) \
            + len(self.held)

    def distance(self, robot: Robot, q: np.ndarray) -> tuple[float, float]:
        """How far the payload frame at ``q`` is from the pose: in position [m], and in orientation [rad],
        the angle of the rotation left, or between the kept axis and its direction (0 without either)."""
        r = self.residual_and_jacobian(robot, q)[0]
        npos = len(self.axes)
        turn = np.linalg.norm(r[npos: npos + self.turns])
        if self.axis is not None:  # |R e - along| = 2 sin(angle / 2)
            turn = 2.0 * np.arcsin(min(turn / 2.0, 1.0))
        return float(np.linalg.norm(r[:npos])), float(turn)

    def residual_and_jacobian(self, robot: Robot, q: np.ndarray):
        """The residual (rows,) at ``q`` and its Jacobian (rows, nv) over all velocity coordinates."""
        model, data = robot.model, robot.model.createData()
        pin.framesForwardKinematics(model, data, q)
        J = pin.computeFrameJacobian(model, data, q, robot.payload_frame_id, LWA)
        pose = data.oMf[robot.payload_frame_id]
        r, G = [pose.translation[self.axes] - self.position], [J[:3][self.axes]]
        if self.rotation is not None:   # log3(R_t^T R); its rate is Jlog3 times the local angular rate
            error = self.rotation.T @ pose.rotation
            r.append(pin.log3(error))
            G.append(pin.Jlog3(error) @ pose.rotation.T @ J[3:])
        elif self.axis is not None:      # u = R e_axis - along; u' = omega x u
            u = pose.rotation[:, self.axis]
            r.append(u - self.along)
            G.append(-pin.skew(u) @ J[3:])
        if self.held:  # each held joint's offset from its value (angles wrapped), a selector row
            off = np.array([float(joint_values(robot, q, n)) - v for n, v in self.held.items()])
            wrap = np.array([not robot.is_scalar(n) for n in self.held])
            off[wrap] = np.angle(np.exp(1j * off[wrap]))
            S = np.zeros((len(self.held), model.nv))
            S[np.arange(len(self.held)), [robot.v_index(n) for n in self.held]] = 1.0
            r.append(off)
            G.append(S)
        return np.concatenate(r), np.vstack(G)


def is_free(robot: Robot, end: Endpoint) -> bool:
    """A Cartesian end leaves its configuration free when the pose does not fix every planned joint
    it does not hold (more of them than position axes, or an orientation given)."""
    return end.position is not None and (end.orientation is not None
                                         or len(end.position) != robot.n - len(end.joints))


def pose_ik(robot: Robot, q: np.ndarray, target: PoseTarget, iterations: int = 500):
    """Planned joints bringing the payload frame onto ``target`` from ``q``: damped least squares,
    the redundant joints drawn back towards ``q`` in the null space of the pose, planned joints
    kept inside their limits. Returns the configuration and the remaining residual norm."""
    model = robot.model
    dq = np.zeros(model.nv)
    limited = [n for n in robot.planned if n in robot.limits]
    reference = q.copy()
    for _ in range(iterations):
        r, G = target.residual_and_jacobian(robot, q)
        if np.linalg.norm(r) < 1e-12:
            break
        J = G[:, robot.vp]
        pinv = J.T @ np.linalg.inv(J @ J.T + 1e-10 * np.eye(len(r)))
        step = -pinv @ r
        if np.linalg.norm(r) > 1e-6:  # far from the pose: also draw the redundancy back (null space)
            back = pin.difference(model, q, reference)[robot.vp]
            step += 0.5 * (back - pinv @ (J @ back))
        dq[:] = 0.0
        dq[robot.vp] = step * min(1.0, 0.3 / max(np.abs(step).max(), 1e-300))
        q = pin.integrate(model, q, dq)
        for n in limited:
            lo, hi = robot.limits[n]
            set_joint(robot, q, n, np.clip(joint_values(robot, q, n), lo, hi))
    r, _ = target.residual_and_jacobian(robot, q)
    return q, float(np.linalg.norm(r))


def slide_on_pose(robot: Robot, q: np.ndarray, target: PoseTarget, reference: np.ndarray, steps: int = 50):
    """``q``, on the pose, moved along it towards ``reference``: steps in the null space of the pose,
    each brought back onto the pose, while they shorten the distance and the pose holds (a joint
    stopped at its limit ends the slide)."""
    model = robot.model
    dq = np.zeros(model.nv)
    limits = np.array([robot.limits.get(n, (-np.inf, np.inf)) for n in robot.planned])
    distance = np.linalg.norm(pin.difference(model, reference, q)[robot.vp])
    for _ in range(steps):
        _, G = target.residual_and_jacobian(robot, q)
        back = pin.difference(model, q, reference)[robot.vp]
        # joints at a limit that the pull would push beyond it stay: rows of the projection too
        x = np.array([float(joint_values(robot, q, n)) for n in robot.planned])
        stopped = ((x <= limits[:, 0] + 1e-6) & (back < 0)) | ((x >= limits[:, 1] - 1e-6) & (back > 0))
        J = np.vstack([G[:, robot.vp], np.eye(robot.n)[stopped]])
        along = back - J.T @ np.linalg.solve(J @ J.T + 1e-10 * np.eye(len(J)), J @ back)
        if np.abs(along).max() < 1e-9:
            break
        room = np.where(along < 0, x - limits[:, 0], limits[:, 1] - x) / np.maximum(np.abs(along), 1e-300)
        dq[:] = 0.0  # at most 0.3 per joint, and no joint past its limit
        dq[robot.vp] = along * min(1.0, 0.3 / np.abs(along).max(), max(room.min(), 0.0))
        trial, miss = pose_ik(robot, pin.integrate(model, q, dq), target, iterations=50)
        closer = np.linalg.norm(pin.difference(model, reference, trial)[robot.vp])
        if miss > 1e-10 or closer >= distance - 1e-12:
            break
        q, distance = trial, closer
    return q


def closest_miss(robot: Robot, starts, target: PoseTarget, iterations: int = 300) -> tuple[float, np.ndarray]:
    """The smallest residual norm of ``target`` that the planned joints it does not hold reach within
    their limits, descending from each configuration of ``starts`` (projected Levenberg-Marquardt:
    a joint at a limit that the descent pushes outwards is left out of the step), and the configuration
    that reaches it.

    The IK's last iterate is no measure of an unreachable end: chasing the axis it cannot reach,
    its steps are scaled down to almost nothing along the others, and a free base may have drifted
    metres off the point's x and y while the arm stretched up (TIAGo: 3.6 m reported, 1.0 m true).
    """
    free = [n for n in robot.planned if n not in target.held]
    cols = np.array([robot.v_index(n) for n in free], dtype=int)
    bounds = np.array([robot.limits.get(n, (-np.inf, np.inf)) for n in free]).reshape(-1, 2)
    iq = np.array([robot.q_index(n) for n in free], dtype=int)
    turns = np.array([robot.model.joints[robot.joint_id(n)].nq == 2 for n in free])  # (cos, sin) of an angle
    values = lambda q: np.where(turns, np.arctan2(q[np.minimum(iq + 1, len(q) - 1)], q[iq]), q[iq])

    def descend(q: np.ndarray) -> float:
        q = q.copy()
        for n, v in target.held.items():
            set_joint(robot, q, n, v)
        for n, (lo, hi) in zip(free, bounds):
            if np.isfinite(lo) or np.isfinite(hi):
                set_joint(robot, q, n, np.clip(joint_values(robot, q, n), lo, hi))
        r, G = target.residual_and_jacobian(robot, q)
        cost, damping, dq = float(r @ r), 1e-3, np.zeros(robot.model.nv)
        for _ in range(iterations):
            J, x = G[:, cols], values(q)
            g = J.T @ r
            move = ~(((x <= bounds[:, 0] + 1e-12) & (g > 0)) | ((x >= bounds[:, 1] - 1e-12) & (g < 0)))
            if np.linalg.norm(g[move]) < 1e-12 or damping > 1e8:
                break
            A = J[:, move]
            H = A.T @ A
            step = np.zeros(len(free))
            step[move] = -np.linalg.solve(H + damping * np.eye(len(H)), g[move])
            step *= min(1.0, 0.3 / max(np.abs(step).max(), 1e-300))
            step = np.clip(x + step, bounds[:, 0], bounds[:, 1]) - x  # no joint past its limit
            dq[:] = 0.0
            dq[cols] = step
            trial = pin.integrate(robot.model, q, dq)
            r_trial, G_trial = target.residual_and_jacobian(robot, trial)
            trial_cost = float(r_trial @ r_trial)
            if trial_cost < cost:
                settled = np.sqrt(cost) - np.sqrt(trial_cost) < 1e-10
                q, r, G, cost, damping = trial, r_trial, G_trial, trial_cost, max(damping / 3, 1e-9)
                if settled:
                    break
            else:
                damping *= 5
        return float(np.sqrt(cost)), q

    return min((descend(q) for q in starts), key=lambda found: found[0])


IK_RESTARTS = 30  # random starts of a free end's IK when the guess does not reach the pose


def _solve_free_endpoint(robot: Robot, q: np.ndarray, end: Endpoint, where: str) -> np.ndarray:
    """The IK guess of a free end: the pose reached with the least joint motion from ``q``, the
    joints the end lists held."""
    target = PoseTarget(end.position, end.orientation, end.joints)
    moving = [n for n in robot.planned if n not in end.joints]
    if target.rank > robot.n:
        raise InputError(
            f"{where}: the pose fixes {target.rank - len(end.joints)} coordinates of the payload frame but only "
            f"{len(moving)} joints are planned{' and not held' if end.joints else ''} ({', '.join(moving)}); "
            "plan more joints, hold fewer, or constrain fewer axes.")
    guess = q
    q, miss = pose_ik(robot, guess, target)
    misses = [q]  # where the IK ended off the pose: the closest miss descends from each
    if miss > 1e-8:  # stuck from the guess (a joint limit, a fold): restart, keep what lands nearest
        rng = np.random.default_rng(0)  # seeded: the same task gives the same restarts
        ranges = np.array([robot.limits.get(n, (-np.pi, np.pi)) for n in moving])
        for _ in range(IK_RESTARTS):
            start = guess.copy()  # locked, prescribed and held joints as given, the other planned ones drawn
            for n, value in zip(moving, rng.uniform(ranges[:, 0], ranges[:, 1])):
                set_joint(robot, start, n, value)
            other, other_miss = pose_ik(robot, start, target)
            if other_miss > 1e-8:
                misses.append(other)
            else:  # on the pose: the joints it leaves free slide back towards the guess
                other = slide_on_pose(robot, other, target, guess)
            if other_miss <= 1e-8 and (miss > 1e-8 or np.linalg.norm(pin.difference(robot.model, guess, other))
                                       < np.linalg.norm(pin.difference(robot.model, guess, q))):
                q, miss = other, other_miss
    if miss > 1e-8:
        closest, nearest = closest_miss(robot, misses, target)
        position, angle = target.distance(robot, nearest if closest < miss else q)
        away = f"{position:.3g} m" + (f" and {angle:.3g} rad of orientation" if end.orientation else "")
        raise InputError(
            f"the {where} pose (position {_point(end.position)} m{', with its orientation' if end.orientation else ''}) "
            f"is not reachable within the joint limits{held_note(end)}: the closest the payload frame came is "
            f"{away} away. Move the point, {'change the orientation, ' if end.orientation else ''}"
            f"{'change the held joints, ' if end.joints else ''}or give a 'guess' near the intended configuration.")
    _, G = target.residual_and_jacobian(robot, q)
    s = np.linalg.svd(G[:, robot.vp], compute_uv=False)
    if s[target.rank - 1] <= SINGULAR_RATIO * s[0]:
        raise InputError(
            f"the {where} pose is singular: the planned joints move the payload frame in fewer than "
            f"{target.rank} independent directions there (singular values {np.round(s, 6).tolist()}). "
            "Move the point or give a 'guess' for another configuration.")
    return q


def solve_endpoint(robot: Robot, end: Endpoint, prescribed: dict[str, float], where: str) -> np.ndarray:
    """Configuration of a rest endpoint: prescribed joints set, planned joints by IK through J_a.

    Args:
        end: The endpoint; Cartesian ``position``, planned ``joints``, or a position with some
            planned joints held.
        prescribed: ``name: value`` of the prescribed joints at this endpoint.
        where: "start" or "goal", for messages.
    """
    model = robot.model
    q = pin.neutral(model)
    for n, (lo, hi) in robot.limits.items():
        set_joint(robot, q, n, 0.5 * (lo + hi) if not lo <= 0 <= hi else 0.0)
    for key, names in (("joints", end.joints), ("guess", end.guess)):
        unknown = [n for n in names if n not in robot.planned]
        if unknown:
            raise InputError(f"{where}.{key}: {', '.join(unknown)} "
                             f"{'is not a planned joint' if len(unknown) == 1 else 'are not planned joints'}; "
                             f"an end gives values of planned joints only (planned: {', '.join(robot.planned)}).")
    for n, v in end.joints.items():
        check_angle(robot, n, v, f"{where}.joints.{n}")
    for n, v in prescribed.items():
        check_angle(robot, n, v, f"joints.prescribed.{n}.{where}")
    # an end's joints (held ones at a Cartesian end too) and the prescribed profiles' ends (rest to rest,
    # monotone between them) lie within limits
    named = [(f"{where}.joints.{n}", n, v) for n, v in end.joints.items()]
    named += [(f"joints.prescribed.{n}.{where}", n, v) for n, v in prescribed.items()]
    for key, n, v in named:
        lo, hi = robot.limits.get(n, (-np.inf, np.inf))
        if not lo - 1e-9 <= v <= hi + 1e-9:
            raise InputError(f'{key}: {v:g} is outside the joint\'s limits [{lo:g}, {hi:g}] (the '
                             "task's limits, else the URDF's); give it a value within them, or widen them under "
                             "limits in the task.")
    for n, v in {**end.guess, **end.joints}.items():
        set_joint(robot, q, n, v)
    for n, v in prescribed.items():
        set_joint(robot, q, n, v)
    if end.position is None:
        missing = [n for n in robot.planned if n not in end.joints]
        if missing:
            raise InputError(f"{where}.joints: give a value for every planned joint; missing {', '.join(missing)}.")
        return q
    if is_free(robot, end):
        return _solve_free_endpoint(robot, q, end, where)
    axes = list(end.position)
    target = np.array([end.position[a] for a in axes])
    q, miss = newton_ik(robot, q, axes, target, held=end.joints)
    if miss > 1e-9:
        miss = min(miss, closest_miss(robot, [q], PoseTarget(end.position, None, end.joints))[0])
        at = ", ".join(f"{n} at {v:.4g}" for n, v in prescribed.items())
        raise InputError(
            f"the {where} position ({_point(end.position)} m) is not reachable"
            f"{f' with the prescribed joints {at}' if prescribed else ''}{held_note(end)}: the closest "
            f"the payload frame came is {miss:.3g} m away. Move the point, or give a 'guess' near the intended "
            "branch.")
    for n, (lo, hi) in robot.limits.items():
        value = float(joint_values(robot, q, n))
        if not lo - 1e-9 <= value <= hi + 1e-9:
            raise InputError(
                f'the {where} position is reached only with joint "{n}" at {value:.4f}, outside its limits '
                f"[{lo:.4f}, {hi:.4f}]. Give a 'guess' for another branch, move the point, or widen the limit.")
    check_singularity(robot, q, axes, where, held=end.joints)
    return q


def check_angle(robot: Robot, name: str, value: float, where: str) -> None:
    """Refuse an end value of an angle joint beyond a full turn that its limits do not admit either
    (a continuous joint, base_yaw, a prescribed joint): almost surely degrees."""
    if beyond_a_turn(robot.model, name, value, *robot.limits.get(name, (np.inf, -np.inf))):
        raise degrees_refusal(where, name, value)


def _point(position: dict | None) -> str:
    """"x = 1.3, y = 0.9" for messages about an end's constrained axes."""
    return ", ".join(f"{axis} = {value:g}" for axis, value in (position or {}).items())


def held_note(end: Endpoint) -> str:
    """" with ... held at ..." for messages about an end that holds joints, else ""."""
    if end.position is None or not end.joints:
        return ""
    return " with " + ", ".join(f"{n} held at {v:g}" for n, v in end.joints.items())


def rest_to_rest(tau: np.ndarray, profile: str = "quintic"):
    """Normalized rest-to-rest timing ``s(tau)`` and its derivatives for ``tau`` in [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    tau2, tau3 = tau**2, tau**3  # each power once: the re-simulation evaluates this at every stage
    if profile == "cubic":
        return 3 * tau2 - 2 * tau3, 6 * tau - 6 * tau2, 6 - 12 * tau
    tau4, tau5 = tau**4, tau**5
    return (10 * tau3 - 15 * tau4 + 6 * tau5, 30 * tau2 - 60 * tau3 + 30 * tau4,
            60 * tau - 180 * tau2 + 120 * tau3)
