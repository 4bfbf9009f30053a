"""Tip-over: the zero-moment point against closed forms, and the margin it leaves bounding the payload."""

import numpy as np
import pinocchio as pin
import pytest

from conftest import MODELS, write_task

from dlcc import solve
from dlcc.problem import resolve
from dlcc.robot import load_robot
from dlcc.task import parse_task
from dlcc.tipover import contact_points, zmp

CART = MODELS / "diff_cart.urdf"
G = 9.81


def cart_task(goal=(1.0, 0.0, 0.0), time=1.0, knots=40, tipover=None, frame="deck", **extra):
    base = {"kind": "diff_drive", **({"tipover": tipover} if tipover is not None else {})}
    return {"payload_frame": frame, "time": time, "knots": knots, "base": base, "joints": {"planned": []},
            "actuators": {w: {"K1": 5.0, "K2": 0.0} for w in ("wheel_right_joint", "wheel_left_joint")},
            "start": {"joints": {"base_x": 0.0, "base_y": 0.0, "base_yaw": 0.0}},
            "goal": {"joints": dict(zip(("base_x", "base_y", "base_yaw"), goal))}, **extra}


def cart_problem(**kw):
    task = parse_task(cart_task(**kw))
    return resolve(load_robot(CART, task), task)


def test_support_polygon_from_the_urdf():
    """The cart stands on its two wheels and its caster: three contacts on the floor at z = 0."""
    problem = cart_problem(tipover={"margin": 0.01})
    points = contact_points(problem.robot)
    assert sorted(map(tuple, np.round(points, 9).tolist())) == [(-0.2, 0.0, 0.0), (0.0, -0.2, 0.0), (0.0, 0.2, 0.0)]
    s = problem.support
    assert len(s.vertices) == 3 and s.z == pytest.approx(0.0, abs=1e-12)
    assert s.margins(np.array([-0.1, 0.0])) == pytest.approx(0.1 / np.sqrt(2))


def test_driven_wheels_without_cylinders_touch_the_radius_below_their_axles(tmp_path):
    """Wheels drawn as boxes (or meshes, as Hello Robot's Stretch has) give no contact of their own: the drive's
    wheels touch the floor the task's radius below their axles, the same points their 0.1 m cylinders give."""
    model = tmp_path / "boxed.urdf"
    model.write_text(CART.read_text().replace('<cylinder length="0.03" radius="0.1"/>', '<box size="0.2 0.03 0.2"/>'))
    task = parse_task(cart_task(base={"kind": "diff_drive", "radius": 0.1, "tipover": {"margin": 0.01}}))
    points = contact_points(load_robot(model, task))
    assert sorted(map(tuple, np.round(points, 9).tolist())) == [(-0.2, 0.0, 0.0), (0.0, -0.2, 0.0), (0.0, 0.2, 0.0)]


def test_zmp_at_rest_is_the_centre_of_mass():
    """At rest the ZMP is the horizontal projection of the centre of mass, payload included."""
    problem = cart_problem()
    dyn = problem.dynamics
    q = np.array([0.3, -0.2, 0.8])
    for m in (0.0, 7.0):
        dyn.set_payload(m)
        com = pin.centerOfMass(dyn.model, dyn.data, q)
        c, s = np.cos(0.8), np.sin(0.8)
        local = np.array([[c, s], [-s, c]]) @ (com[:2] - q[:2])
        p = zmp(dyn, q[None], np.zeros((1, 3)), np.zeros((1, 3)), m, 0.0)[0]
        assert np.allclose(p, local, atol=1e-12)


def test_zmp_of_an_accelerating_cart():
    """A cart of mass M accelerating at a along its heading, its centre of mass at height h, has its
    ZMP at -h a / g from the centre of mass's projection, whichever way it faces."""
    problem = cart_problem()
    dyn = problem.dynamics
    m, a, yaw = 3.0, 1.7, 0.6
    q = np.array([1.0, 2.0, yaw])
    dyn.set_payload(m)
    com = pin.centerOfMass(dyn.model, dyn.data, q)
    h = com[2]
    acc = np.array([a * np.cos(yaw), a * np.sin(yaw), 0.0])
    vel = np.array([0.5 * np.cos(yaw), 0.5 * np.sin(yaw), 0.0])  # a speed changes nothing
    p = zmp(dyn, q[None], vel[None], acc[None], m, 0.0)[0]
    c, s = np.cos(yaw), np.sin(yaw)
    local = np.array([[c, s], [-s, c]]) @ (com[:2] - q[:2])
    assert p == pytest.approx(local + [-h * a / G, 0.0], abs=1e-12)


def test_zmp_rows_match_finite_differences():
    """The rows' Jacobians on the state, the torques and the payload match central differences of
    the ZMP along a perturbed trajectory."""
    from dlcc.optimize.tipover import TipOver
    from dlcc.problem import initial_guess
    from dataclasses import replace

    problem = cart_problem(tipover={"margin": 0.01}, knots=6)
    traj = initial_guess(problem).trajectory
    rng = np.random.default_rng(1)
    traj = replace(traj, tau=rng.normal(size=traj.tau.shape), mass=4.0,
                   V=traj.V + 0.1 * rng.normal(size=traj.V.shape))
    tip = TipOver(problem, len(traj.tau))
    lin = tip.linearize(traj, 1.0)
    base = tip.violation(traj)
    assert np.allclose(lin.value, base)
    eps, n = 1e-5, 3
    for i in range(2 * n):
        Q, V = traj.Q.copy(), traj.V.copy()
        (Q if i < n else V)[:, i % n] += eps
        Qm, Vm = traj.Q.copy(), traj.V.copy()
        (Qm if i < n else Vm)[:, i % n] -= eps
        num = (tip.violation(replace(traj, Q=Q, V=V)) - tip.violation(replace(traj, Q=Qm, V=Vm))) / (2 * eps)
        assert np.allclose(num, lin.dX[:, :, i], atol=1e-5), i
    for i in range(2):
        U, Um = traj.tau.copy(), traj.tau.copy()
        U[:, i] += eps
        Um[:, i] -= eps
        num = (tip.violation(replace(traj, tau=U)) - tip.violation(replace(traj, tau=Um))) / (2 * eps)
        assert np.allclose(num, lin.dtau[:, :, i], atol=1e-5)
    num = (tip.violation(replace(traj, mass=4.0 + eps)) - tip.violation(replace(traj, mass=4.0 - eps))) / (2 * eps)
    assert np.allclose(num, lin.dm, atol=1e-5)


MAST = MODELS / "diff_cart_mast.urdf"


def test_tipover_binds_on_a_tall_mast(tmp_path):
    """A load 1 m up a mast, driven 1 m in 2 s: without tip-over the wheels decide (about
    2*K1/r * T^2/(4d) - M = 80 kg); braking then pitches the ZMP past the axle's edge. With a 2 cm
    margin the cart carries less, the tightest margin along the re-simulated motion is 2 cm to 1 mm,
    and the result reports the ZMP at the knots."""
    free = solve(str(MAST), write_task(tmp_path, cart_task(time=2.0, knots=30, frame="mast_top"), "free.yaml"),
                 log=None)
    tipped = solve(str(MAST), write_task(tmp_path, cart_task(time=2.0, knots=30, frame="mast_top",
                                                             tipover={"margin": 0.02}), "tip.yaml"), log=None)
    assert free.converged and free.verified and tipped.converged and tipped.verified, tipped.message
    assert "zmp_margin" not in free.verification
    assert free.payload_kg == pytest.approx(80.0, rel=0.01)
    assert tipped.payload_kg < free.payload_kg - 5.0
    z = tipped.verification["zmp_margin"]
    assert z["required_m"] == 0.02 and z["min_m"] == pytest.approx(0.02, abs=1e-3)
    assert min(tipped.trajectory["zmp_margin"]) == pytest.approx(0.02, abs=1e-4)
    assert tipped.problem["base"]["tipover"] == {"margin": 0.02}
    # at rest at the ends the ZMP is the centre of mass's projection (Pinocchio's, payload included)
    task = parse_task(cart_task(time=2.0, knots=30, frame="mast_top", tipover={"margin": 0.02}))
    problem = resolve(load_robot(MAST, task), task)
    dyn = problem.dynamics
    dyn.set_payload(tipped.payload_kg)
    rest = [problem.support.margins(pin.centerOfMass(dyn.model, dyn.data, q)[:2] - q[:2])
            for q in (problem.q_start, problem.q_goal)]
    assert tipped.verification["zmp_rest_margin"]["min_m"] == pytest.approx(min(rest), abs=1e-9)
    assert min(rest) >= 0.02


def test_verification_fails_below_the_margin(tmp_path):
    """The same motion checked against a larger margin than it was solved for fails verification."""
    from dlcc.verify import failed_checks

    v = {"zmp_margin": {"min_m": 0.015, "required_m": 0.02, "time_s": 1.0, "zmp_m": [0, 0]},
         "torque_violation": {"percent_of_K1": 0.0, "joint": "x", "time_s": 0.0, "max": 0.0},
         "joint_limit_violation": {"max": 0.0}, "interval_position_drift": 0.0, "interval_velocity_drift": 0.0}
    assert any(c.startswith("tip-over") for c in failed_checks(v))
    v["zmp_margin"]["min_m"] = 0.0195
    assert failed_checks(v) == []
    v["zmp_rest_margin"] = {"min_m": -0.004, "required_m": 0.02, "where": "goal"}  # it tips once it has stopped
    assert failed_checks(v) == [("tip-over: at rest at the goal with its payload the robot's centre of mass lies "
                                 "4.00 mm outside the support polygon's edge (margin 20 mm, tolerance 1 mm)")]


def test_tipover_inputs():
    """base.tipover is checked: a margin that leaves no room, a fixed base, a support given by points."""
    from dlcc.errors import InputError

    with pytest.raises(InputError, match="no room"):
        cart_problem(tipover={"margin": 0.2})
    with pytest.raises(InputError, match="fixed base"):
        from dlcc.base import parse_base

        parse_base({"kind": "fixed", "tipover": {"margin": 0.01}}, lambda v, where: float(v))
    problem = cart_problem(tipover={"margin": 0.0, "support": [[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]]})
    assert len(problem.support.vertices) == 4
    assert problem.support.margins(np.zeros(2)) == pytest.approx(0.1)


def test_a_wheel_level_to_within_rounding_touches_at_its_middle(tmp_path):
    """Wheels turned level by a rounded rpy (-1.5707963 instead of -pi/2: their axes 2.7e-8 rad off level) touch
    the floor under their middles, at y = +-0.2 as with the exact angle, not 1.5 cm sideways at the ends of their
    3 cm cylinders (the lower end sits 4e-10 m below the middle)."""
    text = CART.read_text()
    assert text.count('rpy="-1.5707963267948966 0 0"') == 2
    model = tmp_path / "cart.urdf"
    model.write_text(text.replace('rpy="-1.5707963267948966 0 0"', 'rpy="-1.5707963 0 0"'))
    task = parse_task(cart_task(tipover={"margin": 0.01}))
    points = contact_points(load_robot(model, task))
    wheels = points[np.abs(points[:, 1]) > 0.1]
    np.testing.assert_allclose(sorted(wheels[:, 1]), (-0.2, 0.2), atol=1e-9)
    np.testing.assert_allclose(wheels[:, 2], 0.0, atol=1e-9)


@pytest.mark.parametrize("tilt", [0.3, 1e-3])
def test_a_tilted_cylinder_touches_at_its_lower_rim(tilt):
    """A cylinder (length 0.2, radius 0.1) whose axis is tilted ``tilt`` from level touches the floor at its
    lower end's rim: L/2 sin(tilt) + r cos(tilt) below its centre and L/2 cos(tilt) - r sin(tilt) aside of it
    (closed form); even 1e-3 rad (its end 1e-4 m lower than its middle) is a tilt."""
    import xml.etree.ElementTree as ET

    from dlcc.tipover import _lowest_point

    geometry = ET.fromstring('<geometry><cylinder length="0.2" radius="0.1"/></geometry>')
    R = pin.utils.rotate("x", np.pi / 2 - tilt)  # the cylinder's axis, z, turned to y and back up by tilt
    p = _lowest_point(geometry, pin.SE3(R, np.array([0.0, 0.0, 1.0])))
    assert p[2] == pytest.approx(1.0 - (0.1 * np.sin(tilt) + 0.1 * np.cos(tilt)), abs=1e-12)
    assert abs(p[1]) == pytest.approx(0.1 * np.cos(tilt) - 0.1 * np.sin(tilt), abs=1e-12)


def test_standing_at_rest_bounds_the_static_capacity(tmp_path):
    """A payload on a boom 0.3 m ahead of the mast cart's axle line: at rest its centre of mass, 20 kg at x =
    -0.095 m and the payload at x = 0.3 m, keeps a 2 cm margin behind the axle up to 1.5 / 0.32 = 4.6875 kg (closed
    form; a bisection on Pinocchio's centre of mass agrees), which becomes both ends' static capacity, decided
    by tip-over; asked for 9.7 cm, more than the bare cart keeps (9.5 cm), the task is infeasible at once."""
    from dlcc.problem import TIPOVER
    from dlcc.solve import solve as run

    text = MAST.read_text().replace("</robot>", '  <link name="boom"/>\n  <joint name="boom_joint" type="fixed">\n'
                                    '    <parent link="chassis"/>\n    <child link="boom"/>\n'
                                    '    <origin xyz="0.3 0 0"/>\n  </joint>\n</robot>')
    model = tmp_path / "boom.urdf"
    model.write_text(text)
    task = parse_task(cart_task(frame="boom", tipover={"margin": 0.02}))
    problem = resolve(load_robot(model, task), task)
    dyn, support = problem.dynamics, problem.support

    def keeps(m):
        dyn.set_payload(m)
        return support.margins(pin.centerOfMass(dyn.model, dyn.data, problem.q_start)[:2]) >= support.margin

    lo, hi = 0.0, 100.0
    for _ in range(60):
        lo, hi = ((lo + hi) / 2, hi) if keeps((lo + hi) / 2) else (lo, (lo + hi) / 2)
    for where in ("start", "goal"):
        c = problem.capacity[where]
        assert c.joint == TIPOVER and c.kg == pytest.approx(1.5 / 0.32, abs=1e-9) and c.kg == pytest.approx(lo, abs=1e-9)
    r = run(str(model), write_task(tmp_path, cart_task(frame="boom", tipover={"margin": 0.097})), log=None)
    assert r.status == "infeasible" and r.exit_code == 1 and r.iterations == []
    assert "centre of mass lies 95.0 mm inside the support polygon's nearest edge, against the 97 mm margin" in r.message
