"""Wheeled bases: the differential drive's geometry, its constrained dynamics, and solves with known answers."""

import json

import numpy as np
import pinocchio as pin
import pytest
import yaml

from conftest import MODELS, ROOT, write_task

from dlcc import solve
from dlcc.base import contact_velocities, turn_drive_turn
from dlcc.errors import InputError
from dlcc.problem import resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task

CART = MODELS / "diff_cart.urdf"
SOLID = MODELS / "diff_cart_solid_wheels.urdf"  # the cart on wheels of spin inertia 0.0025 kg*m^2
TIAGO = "example-robot-data/robots/tiago_description/robots/tiago_no_hand.urdf"
K1, R, MASS = 5.0, 0.1, 20.0  # the cart's wheel torque [N*m], wheel radius [m], mass [kg]


def cart_task(goal, time=1.0, knots=40, **extra):
    return {"payload_frame": "deck", "time": time, "knots": knots, "base": {"kind": "diff_drive"},
            "joints": {"planned": []},
            "actuators": {w: {"K1": K1, "K2": 0.0} for w in ("wheel_right_joint", "wheel_left_joint")},
            "start": {"joints": {"base_x": 0.0, "base_y": 0.0, "base_yaw": 0.0}},
            "goal": {"joints": dict(zip(("base_x", "base_y", "base_yaw"), goal))}, **extra}


def test_geometry_from_urdf():
    """Wheels, radius and track are read from the URDF: the cart's and TIAGo's stock model."""
    robot = load_robot(CART, parse_task(cart_task((1, 0, 0))))
    d = robot.drive
    assert d.wheels == ("wheel_right_joint", "wheel_left_joint")
    assert d.radius == pytest.approx(0.1) and d.track == pytest.approx(0.4) and d.axle_x == pytest.approx(0.0)
    assert robot.planned == ["base_x", "base_y", "base_yaw"]
    task = parse_task({**cart_task((1, 0, 0)), "payload_frame": "arm_tool_link", "actuators": {},
                       "joints": {"planned": ["arm_1_joint"]},
                       "start": {"joints": {"base_x": 0, "base_y": 0, "base_yaw": 0, "arm_1_joint": 0.5}},
                       "goal": {"joints": {"base_x": 1, "base_y": 0, "base_yaw": 0, "arm_1_joint": 0.5}}})
    tiago = load_robot(TIAGO, task)
    assert tiago.drive.radius == pytest.approx(0.0985) and tiago.drive.track == pytest.approx(0.4044)
    assert tiago.actuator("base_x").K1 == pytest.approx(6.0)
    assert tiago.actuator("base_x").K2 == pytest.approx(6.0 / 10.152284264)


def test_wheels_without_cylinders_ask_for_the_radius_and_say_the_axles_height(tmp_path):
    """Wheels drawn as meshes or boxes give no radius: exit 2 asks for base.radius, saying how high the
    axles sit above the root link's origin (0.1 m here, the radius when that origin is on the floor)."""
    urdf = CART.read_text().replace('<cylinder length="0.03" radius="0.1"/>', '<box size="0.2 0.03 0.2"/>')
    path = tmp_path / "boxed.urdf"
    path.write_text(urdf)
    with pytest.raises(InputError, match=r"give base.radius in the task \(the axles are 0.1 m above the root "
                                         r"link's origin"):
        load_robot(path, parse_task(cart_task((1, 0, 0))))
    assert load_robot(path, parse_task(cart_task((1, 0, 0), base={"kind": "diff_drive", "radius": 0.1}))
                      ).drive.radius == 0.1


def test_a_drive_asked_beyond_its_no_load_speed_is_told_at_the_start():
    """The cart's wheels (r = 0.1 m, K1 = 5 N*m, K2 = 0.5 N*m*s/rad: 10 rad/s, 1 m/s at no load) carry it at most
    r T (K1_R + K1_L) / (K2_R + K2_L) = 0.9 m in 0.9 s while it keeps its heading: a 1 m task gets the note with
    those figures, a 0.8 m one none."""
    from dlcc.optimize.diagnosis import drive_speed_note

    lines = {w: {"K1": 5.0, "K2": 0.5} for w in ("wheel_right_joint", "wheel_left_joint")}

    def note(goal):
        task = parse_task(cart_task(goal, time=0.9, actuators=lines))
        return drive_speed_note(resolve(load_robot(CART, task), task))

    assert note((0.6, 0.8, 0.0)).startswith("base: it must cover 1 m in T = 0.9 s, and while it keeps its heading its "
                                            "wheels' no-load speed lets it average at most 1 m/s (0.9 m;")
    assert "A time longer than 1 s" in note((1.0, 0.0, 0.0))
    assert note((0.8, 0.0, 0.0)) == ""


def test_the_urdfs_joint_losses_are_named_with_their_units(tmp_path):
    """A wheel's ``<dynamics damping friction>`` is not in the rigid-body dynamics: the solve's note names it
    with its units and how to fold it into the line; a URDF without losses gets no note."""
    assert load_robot(CART, parse_task(cart_task((1, 0, 0)))).losses() == ""
    urdf = CART.read_text().replace('<limit effort="5.0" velocity="100.0"/>',
                                    '<limit effort="5.0" velocity="100.0"/><dynamics damping="0.5" friction="0.2"/>', 1)
    path = tmp_path / "lossy.urdf"
    path.write_text(urdf)
    note = load_robot(path, parse_task(cart_task((1, 0, 0)))).losses()
    assert note.startswith("joint losses: the URDF gives wheel_right_joint (damping 0.5 N*m*s/rad, friction 0.2 N*m);")
    assert "K2 plus the damping and K1 less the friction" in note and "wheel_left_joint" not in note


def test_task_limits_bound_a_differential_drives_base(tmp_path, capsys):
    """A task's limits on base_x, base_y and base_yaw hold on a differential drive as on a planar base:
    they bound the planned base, and a goal beyond them is refused (exit 2) instead of solved."""
    from dlcc.cli import main

    limits = {"base_x": [-0.1, 0.5], "base_yaw": [-1.0, 1.0]}
    robot = load_robot(CART, parse_task(cart_task((0.4, 0, 0), limits=limits)))
    assert robot.limits["base_x"] == (-0.1, 0.5) and robot.limits["base_yaw"] == (-1.0, 1.0)
    assert "base_y" not in robot.limits
    out = tmp_path / "out"
    code = main(["solve", str(CART), str(write_task(tmp_path, cart_task((1.0, 0, 0), limits=limits))),
                 "--out", str(out), "--quiet", "--no-plots", "--no-html"])
    err = capsys.readouterr().err
    assert code == 2 and "base_x" in err and "0.5" in err and not out.exists(), err


def test_task_radius_and_track_override():
    """A task's radius and track replace the URDF's."""
    robot = load_robot(CART, parse_task(cart_task((1, 0, 0), base={"kind": "diff_drive", "radius": 0.12,
                                                                  "track": 0.5})))
    assert robot.drive.radius == 0.12 and robot.drive.track == pytest.approx(0.5)
    with pytest.raises(InputError, match="base.kind"):
        parse_task(cart_task((1, 0, 0), base={"kind": "omni"}))


def test_a_task_geometry_unlike_the_urdf_is_noted_and_used():
    """A task's radius or track more than 1% off the URDF's (the cart's cylinders of radius 0.1 m and wheels
    at y = -0.2 and 0.2 m, read here from its XML) gets one line in the solve's log naming both values, and
    the task's value is used; within 1% (0.1009 m, 0.397 m) no line."""
    import io
    import xml.etree.ElementTree as ET

    urdf = ET.parse(CART)
    radius = float(urdf.find("link[@name='wheel_right_link']/collision/geometry/cylinder").get("radius"))
    ys = [float(urdf.find(f"joint[@name='{w}']/origin").get("xyz").split()[1]) for w in ("wheel_right_joint",
                                                                                       "wheel_left_joint")]
    track = abs(ys[1] - ys[0])
    assert (radius, track) == (0.1, 0.4)
    log = io.StringIO()
    task = cart_task((1, 0, 0), base={"kind": "diff_drive", "radius": 0.12, "track": 0.5}, max_iterations=1)
    result = solve(CART, parse_task(task), log=log, check=False)
    line = (f"base: the task's wheel radius 0.12 m and track 0.5 m are used; the URDF says {radius:g} m (its wheel "
            f"links' cylinders) and {track:g} m (its wheel joints' positions)")
    assert log.getvalue().splitlines().count(line) == 1, log.getvalue()
    assert result.problem["base"]["radius"] == 0.12 and result.problem["base"]["track"] == pytest.approx(0.5)
    only = load_robot(CART, parse_task(cart_task((1, 0, 0), base={"kind": "diff_drive", "track": 0.5}))).drive
    assert only.notes() == [(f"base: the task's wheel track 0.5 m is used; the URDF says {track:g} m (its wheel "
                             "joints' positions)")]
    close = {"kind": "diff_drive", "radius": 1.009 * radius, "track": 0.9925 * track}
    assert load_robot(CART, parse_task(cart_task((1, 0, 0), base=close))).drive.notes() == []


def test_a_base_without_a_differential_drive_is_pointed_to_planar(tmp_path):
    """Welded wheels (the cart's wheels made fixed), four wheels, a fixed joint named as a wheel and a
    planar base without its constants: each refused with what to write instead."""
    welded = tmp_path / "welded.urdf"
    welded.write_text(CART.read_text().replace('type="continuous"', 'type="fixed"'))
    with pytest.raises(InputError, match="no continuous joint named like a wheel.*kind: planar"):
        load_robot(welded, parse_task(cart_task((1, 0, 0))))
    four = tmp_path / "four.urdf"
    text = CART.read_text()
    wheels = text[text.index('  <link name="wheel_right_link"'): text.index('  <link name="caster_link"')]
    four.write_text(text.replace('  <link name="caster_link"', wheels.replace("wheel_", "wheel_rear_")
                                 + '  <link name="caster_link"'))
    with pytest.raises(InputError, match="4 continuous joints named like a wheel.*omnidirectional base"):
        load_robot(four, parse_task(cart_task((1, 0, 0))))
    # two of the four named: a differential drive, with a note on the two it leaves out
    named = load_robot(four, parse_task(cart_task((1, 0, 0), base={"kind": "diff_drive",
                                                               "wheels": ["wheel_right_joint", "wheel_left_joint"]})))
    assert named.drive.idle == ("wheel_rear_right_joint", "wheel_rear_left_joint")
    assert "(wheel_rear_right_joint, wheel_rear_left_joint) are held" in named.drive.note()
    assert "kind: planar" in named.drive.note()
    assert "wheel_right_joint" not in named.held() and "wheel_rear_right_joint" in named.held()
    assert load_robot(CART, parse_task(cart_task((1, 0, 0)))).drive.note() == ""
    with pytest.raises(InputError, match='"caster_joint" is a fixed joint.*kind: planar'):
        load_robot(CART, parse_task(cart_task((1, 0, 0), base={"kind": "diff_drive",
                                                               "wheels": ["wheel_right_joint", "caster_joint"]})))
    typo = cart_task((1, 0, 0))
    typo["actuators"] = {**typo.get("actuators", {}), "wheel_rigth_joint": {"K1": 3.0, "K2": 0.2}}
    with pytest.raises(InputError, match="actuators: 'wheel_rigth_joint' is not a moving joint of the model"):
        load_robot(CART, parse_task(typo))
    base = cart_task((1, 0, 0))
    base["actuators"] = {**base.get("actuators", {}), "base_x": {"K1": 100.0, "K2": 10.0}}
    with pytest.raises(InputError, match="diff_drive base is driven by its wheels .* would be ignored"):
        load_robot(CART, parse_task(base))
    with pytest.raises(InputError, match='planar base.s joint "base_x" has no actuator constants.*base_yaw'):
        load_robot(CART, parse_task({**cart_task((1, 0, 0)), "base": {"kind": "planar"}, "actuators": {}}))


@pytest.mark.parametrize("model", [CART, SOLID], ids=["light_wheels", "solid_wheels"])
def test_constrained_dynamics_jacobians_match_finite_differences(model):
    """The KKT accelerations' Jacobians (state, wheel torques, payload) match central differences."""
    problem = resolve(load_robot(model, parse_task(cart_task((1, 0, 0)))), parse_task(cart_task((1, 0, 0))))
    dyn = problem.dynamics
    rng = np.random.default_rng(3)
    Q = rng.normal(size=(2, 3))
    V = rng.normal(size=(2, 3))
    U = rng.normal(size=(2, 3))
    f, fq, fv, fu, fm = dyn.linearize(Q, V, U, np.zeros((2, 0)), 2.0)
    eps = 1e-6
    for k in range(3):
        e = np.zeros(3)
        e[k] = eps
        num = lambda Qa, Va, Ua, m=2.0: dyn.accelerations(Qa, Va, Ua, None, m)
        assert np.allclose((num(Q + e, V, U) - num(Q - e, V, U)) / (2 * eps), fq[:, :, k], atol=1e-6)
        assert np.allclose((num(Q, V + e, U) - num(Q, V - e, U)) / (2 * eps), fv[:, :, k], atol=1e-6)
        assert np.allclose((num(Q, V, U + e) - num(Q, V, U - e)) / (2 * eps), fu[:, :, k], atol=1e-6)
    assert np.allclose((num(Q, V, U, 2.0 + eps) - num(Q, V, U, 2.0 - eps)) / (2 * eps), fm, atol=1e-6)


def free_wheel_accelerations(robot, Q, V, U):
    """Accelerations of the reduced model's joints from the URDF's model with its wheels free: the
    wheels spin at their rolling rates, the lateral and both rolling constraints are rows of the KKT
    system, the wheel torques act on the wheel joints, the held joints stay still (payload 0)."""
    from dlcc.urdf import build_model

    model, drive = robot.model, robot.drive
    full = build_model(robot.urdf, robot.model_path)
    data = full.createData()
    wheels = [full.joints[full.getJointId(w)].idx_v for w in drive.wheels]
    held = [full.joints[full.getJointId(n)].idx_v for n in robot.locked
            if n not in drive.wheels and full.joints[full.getJointId(n)].nv == 1]
    pairs = [(model.joints[j].idx_v, full.joints[full.getJointId(model.names[j])].idx_v)
             for j in range(1, model.njoints)]
    out = np.zeros((len(Q), model.nv))
    for k in range(len(Q)):
        q, v, tau = pin.neutral(full), np.zeros(full.nv), np.zeros(full.nv)
        for n, value in robot.locked.items():
            if full.joints[full.getJointId(n)].nq == 1:
                q[full.joints[full.getJointId(n)].idx_q] = value
        for (ir, i), j in zip(pairs, range(1, model.njoints)):  # all scalar joints here: idx_q == idx_v
            q[full.joints[full.getJointId(model.names[j])].idx_q] = Q[k, model.joints[j].idx_q]
            v[i] = V[k, ir]
            tau[i] = U[k, ir] if ir >= 3 else 0.0
        B = drive.input_map(np.array(Q[k, 2]))
        yaw, (xd, yd, wd) = Q[k, 2], V[k, :3]
        A = np.zeros((3 + len(held), full.nv))
        gamma = np.zeros(len(A))
        A[0, :3], gamma[0] = [-np.sin(yaw), np.cos(yaw), drive.axle_x], wd * (np.cos(yaw) * xd + np.sin(yaw) * yd)
        for w, i in enumerate(wheels):
            v[i], tau[i] = B[:, w] @ V[k, :3], U[k, w]
            A[1 + w, i], A[1 + w, :3] = 1.0, -B[:, w]
            gamma[1 + w] = drive.sense[w] / drive.radius * wd * (-np.sin(yaw) * xd + np.cos(yaw) * yd)
        for h, i in enumerate(held):
            A[3 + h, i] = 1.0
        M = pin.crba(full, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        K = np.block([[M, -A.T], [A, np.zeros((len(A), len(A)))]])
        x = np.linalg.solve(K, np.r_[tau - pin.nle(full, data, q, v), gamma])
        out[k] = [x[i] for _, i in pairs]
    return out


@pytest.mark.parametrize("model", [SOLID, TIAGO], ids=["solid_wheels", "tiago"])
def test_the_wheels_spin_inertia_acts_as_in_the_model_with_its_wheels_free(model):
    """The welded model with the wheels' spin inertia projected through the rolling constraints has
    the accelerations of the URDF's own model whose wheels turn, held by the constraints as rows; and
    ``inputs`` gives back the wheel torques of those accelerations."""
    task = parse_task(cart_task((1, 0, 0)) if model == SOLID else yaml.safe_load(
        (ROOT / "tasks" / "tiago_table_shelf.yaml").read_text()))
    robot = load_robot(model, task)
    dyn = resolve(robot, task).dynamics
    assert robot.drive.spin_inertia == pytest.approx([0.0025, 0.0025] if model == SOLID else [0.0083924] * 2)
    rng = np.random.default_rng(5)
    Q, V = 0.3 * rng.normal(size=(3, robot.model.nq)), rng.normal(size=(3, robot.model.nv))
    slip = robot.drive.slip(Q, V)
    V[:, 0] += np.sin(Q[:, 2]) * slip
    V[:, 1] -= np.cos(Q[:, 2]) * slip
    U = 3 * rng.normal(size=(3, robot.model.nv))
    U[:, 2] = 0.0
    A = dyn.accelerations(Q, V, U, None, 0.0)
    free = free_wheel_accelerations(robot, Q, V, U)
    assert np.abs(A - free).max() < 1e-9 * max(1.0, np.abs(free).max())
    assert dyn.inputs(Q, V, A, 0.0)[0][:, :2] == pytest.approx(U[:, :2], abs=1e-7)


def test_the_wheels_spins_between_the_knots_and_their_sensitivities_match_finite_differences():
    """At the points inside the intervals the flow gives each wheel's spin, from the base's yaw and
    rates there, with its Jacobian on (X_j, tau_j, tau_j+1, m_L) (the rows of the wheels' lines
    between the knots): central differences of the flow agree, as they do for the velocities."""
    from dataclasses import replace

    from dlcc.optimize.transcription import Shooting
    from dlcc.problem import initial_guess

    task = parse_task(cart_task((0.6, 0.4, 1.0), time=2.0, knots=8))
    problem = resolve(load_robot(SOLID, task), task)
    traj = initial_guess(problem).trajectory
    traj = replace(traj, tau=traj.tau + np.random.default_rng(2).normal(size=traj.tau.shape))
    inside = Shooting(problem, 4).inside_velocities(traj)
    yaw_flow = Shooting(problem, 4)
    j, n, eps = 3, 3, 1e-6

    def flown(z):  # z: the moves of X_j, tau_j, tau_j+1 and m_L
        Q, V, tau = traj.Q.copy(), traj.V.copy(), traj.tau.copy()
        Q[j] += z[:n]
        V[j] += z[n:2 * n]
        tau[j] += z[2 * n:3 * n]
        tau[j + 1] += z[3 * n:4 * n]
        points = yaw_flow.inside_velocities(replace(traj, Q=Q, V=V, tau=tau, mass=traj.mass + z[-1]),
                                            sensitivities=False)
        return np.concatenate([points.spin[j], points.velocity[j]], -1)    # (p, 2 + n)

    numeric = [(flown(e) - flown(-e)) / (2 * eps) for e in eps * np.eye(4 * n + 1)]
    numeric = np.stack(numeric, -1)                                           # (p, 2 + n, 4n+1)
    analytic = np.concatenate([inside.spin_sensitivity[j], inside.sensitivity[j]], 1)
    assert np.abs(inside.spin).max() > 1.0 and np.abs(numeric).max() > 1.0
    assert np.allclose(numeric, analytic, atol=1e-6 * np.abs(analytic).max())
    assert inside.spin[j] == pytest.approx(flown(np.zeros(4 * n + 1))[:, :2], rel=1e-12)


def test_rolling_check_sees_slip():
    """The contact check, from the URDF's own kinematics, is zero on the constraint and sees a skid."""
    robot = load_robot(CART, parse_task(cart_task((1, 0, 0))))
    t = np.linspace(0, 2, 21)
    Q, V, _ = turn_drive_turn(t, 2.0, (0, 0, 0), (0.0, 1.0, 0.0), robot.drive.track)
    ok = contact_velocities(robot, Q, V)
    assert np.abs(ok["slip_m_s"]).max() < 1e-12 and np.abs(ok["rolling_m_s"]).max() < 1e-12
    skid = V.copy()
    skid[:, 1] += 0.3 * np.cos(Q[:, 2])  # a lateral velocity in the base frame
    skid[:, 0] -= 0.3 * np.sin(Q[:, 2])
    assert np.abs(contact_velocities(robot, Q, skid)["slip_m_s"]).max() == pytest.approx(0.3, rel=1e-9)


def test_straight_run_closed_form(tmp_path):
    """Driven straight over d in T rest-to-rest by wheel torques |u| <= K1 (K2 = 0), the cart carries
    2*K1/r * T^2/(4d) - M (bang-bang on the wheels): the solver is within 1% and verifies."""
    d, T = 1.0, 1.0
    exact = 2 * K1 / R * T**2 / (4 * d) - MASS
    result = solve(str(CART), write_task(tmp_path, cart_task((d, 0.0, 0.0), time=T, knots=40)), log=None)
    assert result.converged and result.verified
    assert result.payload_kg == pytest.approx(exact, rel=0.01)
    tau = np.abs(result.trajectory["tau_wheel_right_joint"])
    assert tau.max() == pytest.approx(K1, rel=1e-6)  # the wheels' torque decides
    assert result.verification["slip_velocity"]["max_m_s"] < 1e-9
    # one switch from +K1 to -K1 on each wheel, counted on the wheels (not the base's slots)
    changes = result.torque_changes()
    assert sorted(changes) == ["wheel_left_joint", "wheel_right_joint"]
    assert all(v == pytest.approx(2.0, rel=1e-3) for v in changes.values())


def test_straight_run_on_solid_wheels_spends_torque_on_their_spin(tmp_path):
    """On wheels of spin inertia I the forward mass is M + 2 I / r^2: the bang-bang carries
    2*K1/r * T^2/(4d) - M - 2 I / r^2 = 4.5 kg, half a kilogram less than on light wheels."""
    d, T, spin = 1.0, 1.0, 0.0025
    exact = 2 * K1 / R * T**2 / (4 * d) - MASS - 2 * spin / R**2
    result = solve(str(SOLID), write_task(tmp_path, cart_task((d, 0.0, 0.0), time=T, knots=40)), log=None)
    assert result.converged and result.verified
    assert result.payload_kg == pytest.approx(exact, rel=0.01)
    assert np.abs(result.trajectory["tau_wheel_right_joint"]).max() == pytest.approx(K1, rel=1e-6)


def test_wheels_riding_their_lines_meet_them_between_the_knots(tmp_path):
    """Driven straight, both wheels ride |u + K2 phid| <= K1: a cart pushed by 2 K1 / r with the
    back-EMF 2 K2 / r^2 of its speed. At 10 knots the knots' solution breaks the wheels' lines between
    them; solved again on the same knots with the wheels' lines at the RK4 substeps (their spins from
    the base's yaw and rates there), it verifies, below the closed-form bang-bang optimum."""
    from test_closed_form import _cart_with_back_emf

    d, T, K2, spin = 1.0, 1.0, 0.2, 0.0025
    total, _ = _cart_with_back_emf(2 * K1 / R, 2 * K2 / R**2, d, T)
    task = cart_task((d, 0.0, 0.0), time=T, knots=10)
    task["actuators"] = {w: {"K1": K1, "K2": K2} for w in ("wheel_right_joint", "wheel_left_joint")}
    result = solve(str(SOLID), write_task(tmp_path, task), log=None)
    knots_only, between = result.refinement
    assert (knots_only["knots"], knots_only["verified"]) == (10, False)
    assert knots_only["excess"] > 0.5 and "wheel" in knots_only["failed_checks"][0]
    assert (between["knots"], between["lines_between_knots"], between["verified"]) == (10, True, True)
    assert result.verified and result.verification["torque_violation"]["percent_of_K1"] < 0.5
    assert 0.6 * (total - MASS - 2 * spin / R**2) < result.payload_kg <= total - MASS - 2 * spin / R**2


def test_a_drive_too_weak_is_diagnosed_on_its_wheels(tmp_path):
    """1 m in 0.8 s rest-to-rest needs the bare cart's wheels to push 4 d M / T^2 together, so each
    wheel lacks 2 d M r / T^2 - K1 = 1.25 N*m: exit 1, the wheels named (not the base's slots)."""
    d, T = 1.0, 0.8
    lacking = 2 * d * MASS * R / T**2 - K1
    result = solve(str(CART), write_task(tmp_path, cart_task((d, 0.0, 0.0), time=T, knots=40)), log=None)
    assert result.status == "infeasible" and result.exit_code == 1
    needed = result.diagnosis["torque_needed"]
    assert sorted(needed) == ["wheel_left_joint", "wheel_right_joint"]
    assert all(v == pytest.approx(lacking, rel=0.01) for v in needed.values())
    assert "the wheel_right_joint joint gets 1.26 N*m more" in result.message


def test_a_base_slot_that_misses_its_dynamics_is_named_as_the_base_not_a_joint():
    """The base's slots have no torque-speed line of their own (the wheels drive them): a shortfall
    there is named as the base's motion and what the wheels do not give."""
    from dlcc.optimize.diagnosis import describe_shortfall

    robot = load_robot(str(CART), parse_task(cart_task((1.0, 0.0, 0.0)), "cart"))
    text = describe_shortfall(robot, {"joint": "base_x", "time_s": 0.36, "short_by": 52.3, "max_defect": 0.1,
                                      "end_error": 0.0, "end_joint": "base_x", "end_error_kind": "position"}, 1e-4)
    assert "the base's x motion at t = 0.360 s, which would need 52.3 N more than the wheels give" in text
    assert "base_x joint" not in text


def test_sideways_goal_is_reached_by_turning(tmp_path):
    """A goal 1 m to the side (y only) is reached by turning; the re-simulated slip stays below 1e-6 m/s."""
    result = solve(str(CART), write_task(tmp_path, cart_task((0.0, 1.0, 0.0), time=2.0, knots=24)), log=None)
    assert result.converged and result.verified, result.message
    assert np.abs(result.trajectory["q_base_yaw"]).max() > 1.0  # it turned
    v = result.verification
    assert v["slip_velocity"]["max_m_s"] < 1e-6 and v["rolling_error"]["max_m_s"] < 1e-6
    assert v["torque_violation"]["percent_of_K1"] < 0.5
    assert result.payload_kg > 10.0


def test_tiago_table_to_shelf(tmp_path):
    """The shipped TIAGo task converges and verifies: every joint, wheels included, within 0.5% of its
    line between the knots, and no slip."""
    result = solve(TIAGO, ROOT / "tasks" / "tiago_table_shelf.yaml", log=None)
    assert result.converged and result.verified, result.message
    v = result.verification
    assert set(v["torque_violation_by_joint"]) >= {"wheel_right_joint", "wheel_left_joint", "arm_1_joint"}
    assert max(v["torque_violation_by_joint"].values()) <= 0.5
    assert v["slip_velocity"]["max_m_s"] < 1e-6
    assert 0.0 < result.payload_kg <= min(result.static_capacity_kg.values()) + 1e-9
    # Decided by a real limit: within 1% of the start's statics (before the wrist's defects were priced
    # by its inertia, the shrinking trust region stopped it at 0.39 kg, 14% of them).
    assert result.payload_kg == pytest.approx(min(result.static_capacity_kg.values()), rel=1e-2)


def test_moving_base_prices_defects_by_inertia():
    """On a moving base each defect row is priced by its joint's inertia (the mass matrix's diagonal
    at the start): base_x and base_y by the robot's mass; a fixed base keeps one price per row."""
    from dlcc.optimize.qp import RegularizedQP

    task = parse_task(cart_task((1.0, 0.0, 0.0)))
    robot = load_robot(CART, task)
    method = RegularizedQP(resolve(robot, task))
    w = method.row_weight
    mass = pin.computeTotalMass(robot.model)
    assert w[0] == pytest.approx(mass) and w[1] == pytest.approx(mass) and 0 < w[2] < mass
    assert np.allclose(w[:3], w[3:])
    defects = np.ones((method.m, 6))
    assert method.defect_cost(defects) == pytest.approx(method.defect_weight * method.m * w.sum())


def test_scene_moves_the_base(tmp_path):
    """The viewer's model carries the base's virtual joints: the cart's root travels 1 m on the floor."""
    from dlcc.viz.meshcat_view import configurations, load_scene

    result = solve(str(CART), write_task(tmp_path, cart_task((1.0, 0.0, 0.0), knots=20)), log=None)
    out = result.save(tmp_path / "out")
    scene = load_scene(out)
    q = configurations(scene, np.array([0.0, 1.0]))
    model = scene.model
    x = model.joints[model.getJointId("base_x")].idx_q
    assert q[0, x] == pytest.approx(0.0) and q[1, x] == pytest.approx(1.0)
    assert {"base_x", "base_y", "payload_x"} <= set(result.trajectory)


def test_dlcc_verify_reads_a_wheeled_result(tmp_path, capsys):
    """`dlcc verify DIR` rebuilds a differential-drive result from result.json alone (the wheels are the
    drive's, not held joints) and reaches the solve's own verdict and slip figure."""
    from dlcc.cli import main

    out = tmp_path / "out"
    task = write_task(tmp_path, cart_task((1.0, 0.0, 0.0), time=1.0, knots=20))
    assert main(["solve", str(CART), str(task), "--out", str(out), "--quiet", "--no-plots", "--no-html"]) in (0, 1)
    solved = json.loads((out / "result.json").read_text())
    capsys.readouterr()
    code = main(["verify", str(out)])
    text = capsys.readouterr().out
    assert code == (0 if solved["verified"] else 1)
    assert f"contact slip at most {solved['verification']['slip_velocity']['max_m_s']:.2e} m/s" in text
