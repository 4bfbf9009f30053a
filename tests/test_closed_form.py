"""Small problems with known answers: a cart pushed by a bounded force, a pendulum at rest."""

import io

import numpy as np
import pytest

from dlcc import solve

from conftest import MODELS, write_task

G = 9.81


def cart_task(force, distance, T, knots):
    return {"payload_frame": "deck", "time": T, "knots": knots,
            "joints": {"planned": ["rail"]},
            "start": {"joints": {"rail": 0.0}}, "goal": {"joints": {"rail": distance}},
            "actuators": {"rail": {"K1": force, "K2": 0.0}}}


@pytest.mark.parametrize("force,distance,T", [(20.0, 1.0, 2.0), (35.0, 1.5, 1.6)])
def test_cart_carries_bang_bang_payload(tmp_path, force, distance, T):
    """A cart of mass M moved d in T by |F| <= F carries F*T^2/(4d) - M (within 1%)."""
    M = 10.0
    result = solve(MODELS / "cart.urdf", write_task(tmp_path, cart_task(force, distance, T, 100)), log=None)
    expected = force * T**2 / (4 * distance) - M
    assert result.converged
    assert result.payload_kg == pytest.approx(expected, rel=0.01)
    tau = result.trajectory["tau_rail"][:-1]
    assert np.abs(tau).max() <= force * (1 + 1e-6)           # the bound holds
    assert np.mean(np.abs(tau) > 0.99 * force) > 0.9         # and is used: bang-bang


def test_pendulum_held_at_rest_reaches_static_capacity(tmp_path):
    """A horizontal pendulum held still carries (K1 - m g l_c) / (g L), its static capacity."""
    K1, m_rod, lc, L = 20.0, 2.0, 0.25, 0.5
    task = {"payload_frame": "tip", "time": 1.0, "knots": 20, "joints": {"planned": ["pivot"]},
            "start": {"joints": {"pivot": np.pi / 2}}, "goal": {"joints": {"pivot": np.pi / 2}},
            "actuators": {"pivot": {"K1": K1, "K2": 0.5}}}
    result = solve(MODELS / "pendulum.urdf", write_task(tmp_path, task), log=None)
    expected = (K1 - m_rod * G * lc) / (G * L)
    assert result.converged
    assert result.static_capacity_kg["start"] == pytest.approx(expected, rel=1e-9)
    assert result.payload_kg == pytest.approx(expected, rel=1e-6)


def test_cart_too_slow_is_diagnosed(tmp_path):
    """20 N cannot move the bare 10 kg cart 1 m in 1 s (it needs 40 N): exit 1, rail named, 20 N short."""
    from dlcc.cli import main

    path = write_task(tmp_path, cart_task(20.0, 1.0, 1.0, 40))
    code = main(["solve", str(MODELS / "cart.urdf"), str(path), "--out", str(tmp_path / "o"), "--quiet",
                 "--no-plots", "--no-html"])
    result = __import__("json").loads((tmp_path / "o" / "result.json").read_text())
    assert code == 1 and not result["converged"] and result["payload_kg"] == 0.0
    # The least force that moves it: 4 d M / T^2 = 40 N, so the rail lacks 20 N (rk4's linear
    # torque ramp at the switch costs a little more).
    assert result["status"] == "infeasible"
    assert result["diagnosis"]["torque_needed"]["rail"] == pytest.approx(20.0, rel=0.01)
    assert "rail joint gets 20 N more" in result["message"]


def test_a_repair_that_fails_from_the_last_iterate_is_tried_from_the_start(tmp_path, monkeypatch):
    """Where the least widening of the lines cannot be found from the failed run's last iterate (one
    stuck far from the goal), it is sought from the run's start: still exit 1, the rail 20 N short."""
    import importlib

    from dlcc.optimize import diagnosis

    pipeline = importlib.import_module("dlcc.solve")  # the module (dlcc.solve is the function)
    calls = []

    def first_fails(problem, formulation, traj, log=None):
        calls.append(traj)
        return None if len(calls) == 1 else least_widening(problem, formulation, traj, log)

    least_widening = diagnosis.least_widening
    monkeypatch.setattr(diagnosis, "least_widening", first_fails)
    task = write_task(tmp_path, cart_task(20.0, 1.0, 1.0, 40))
    result = pipeline.solve(str(MODELS / "cart.urdf"), task, log=None)
    assert len(calls) == 2 and calls[0] is not calls[1]
    assert result.status == "infeasible" and result.exit_code == 1
    assert result.diagnosis["torque_needed"]["rail"] == pytest.approx(20.0, rel=0.01)


def test_the_least_widening_from_several_starts_is_the_smallest_or_none_needed(monkeypatch):
    """The search is local: from each start in turn, the smallest widening (summed over K1) is kept,
    and a start from which no widening is needed ends the search with that motion."""
    from types import SimpleNamespace

    from dlcc.optimize import diagnosis

    problem = SimpleNamespace(robot=SimpleNamespace(actuators={"rail": SimpleNamespace(K1=20.0),
                                                               "arm": SimpleNamespace(K1=2.0)}))
    answers = {"a": diagnosis.Widening({"rail": 30.0}, {"rail": 0.1}, "a"), "b": None,
               "c": diagnosis.Widening({"rail": 8.0, "arm": 3.0}, {}, "c"),
               "d": diagnosis.Widening({}, {}, "d"), "e": diagnosis.Widening({"rail": 1.0}, {}, "e")}
    monkeypatch.setattr(diagnosis, "least_widening", lambda problem, formulation, start, log=None: answers[start])
    assert diagnosis.least_widening_from(problem, "sparse", dict(zip("cba", "cba")))[2] == "a"   # 1.5 against 0.4 + 1.5
    assert diagnosis.least_widening_from(problem, "sparse", dict(zip("cde", "cde")))[2] == "d"   # none needed: found
    assert diagnosis.least_widening_from(problem, "sparse", dict(zip("ce", "ce")))[2] == "e"    # 1.9 against 0.05
    assert diagnosis.least_widening_from(problem, "sparse", dict(zip("b", "b"))) is None


def test_a_run_that_meets_no_motion_for_long_asks_whether_one_exists(tmp_path, monkeypatch):
    """A run that has met the dynamics and the goal at no iterate for FEASIBILITY_PATIENCE iterations
    asks whether any motion with no payload can: for the cart that 20 N cannot move 1 m in 1 s the
    lines widened as little as possible say no, and the run ends there (not at its cap) with the
    rail 20 N short (4 d M / T^2 = 40 N), needed most at the start or the end of the motion (the
    push and the brake)."""
    from dlcc.optimize import method

    monkeypatch.setattr(method, "FEASIBILITY_PATIENCE", 3)
    task = write_task(tmp_path, cart_task(20.0, 1.0, 1.0, 40))
    log = io.StringIO()
    result = solve(MODELS / "cart.urdf", task, log=log)
    out = log.getvalue()
    assert len(result.iterations) == 3 and result.status == "infeasible" and result.exit_code == 1
    assert "no iterate has met the dynamics and the goal in 3 iterations" in out and "it cannot" in out
    assert result.diagnosis["torque_needed"]["rail"] == pytest.approx(20.0, rel=0.01)
    most = result.diagnosis["torque_needed_at_s"]["rail"]
    assert most < 0.1 or most > 0.9
    assert "20 N more than its torque-speed line allows (K1 20 -> 40" in result.message


def test_a_motion_found_with_no_payload_is_where_the_run_goes_on(tmp_path, monkeypatch):
    """Where the check finds that a motion with no payload meets every line, that motion is the answer
    so far (and the iterate, where the merit prefers it), and the run still reaches the cart's
    bang-bang payload F T^2 / (4 d) - M. (The iterate's own Newton steps onto the dynamics, tried
    first, are made to fail here.)"""
    from dlcc.optimize import method

    monkeypatch.setattr(method, "FEASIBILITY_PATIENCE", 1)
    monkeypatch.setattr(method.Method, "restored", lambda self, traj, lin, radius, on_step=None: None)
    force, distance, T, M = 20.0, 1.0, 2.0, 10.0
    log = io.StringIO()
    result = solve(MODELS / "cart.urdf", write_task(tmp_path, cart_task(force, distance, T, 40)), log=log)
    out = log.getvalue()
    assert "it can" in out and "going on from" in out
    assert result.converged and result.verified
    assert result.payload_kg == pytest.approx(force * T**2 / (4 * distance) - M, rel=0.01)


def test_an_iterate_just_off_the_dynamics_is_moved_onto_them_before_any_diagnosis(tmp_path, monkeypatch):
    """A run that has met the dynamics at no iterate for FEASIBILITY_PATIENCE iterations first moves its
    last iterate onto them by Newton steps at no more payload; where that meets them, no diagnosis
    runs, the motion found is the answer so far, and the run goes on to the bang-bang payload."""
    from dlcc.optimize import method

    monkeypatch.setattr(method, "FEASIBILITY_PATIENCE", 1)
    force, distance, T, M = 20.0, 1.0, 2.0, 10.0
    log = io.StringIO()
    result = solve(MODELS / "cart.urdf", write_task(tmp_path, cart_task(force, distance, T, 40)), log=log)
    out = log.getvalue()
    assert "its defects removed at" in out and "asking whether" not in out
    assert result.converged and result.verified
    assert result.payload_kg == pytest.approx(force * T**2 / (4 * distance) - M, rel=0.01)


def _cart_with_back_emf(K1, K2, d, T):
    """The largest total mass a drive with the line |F + K2 v| <= K1 moves d in T, rest to rest:
    bang-bang in ``u = F + K2 v`` (M v' = u - K2 v), full ahead then full astern, in closed form
    per arc; returns (mass, switch time)."""
    from scipy.optimize import fsolve

    def ends(z):
        M, ts = z
        a, c = K2 / M, K1 / K2
        vs, xs = c * (1 - np.exp(-a * ts)), c * (ts - (1 - np.exp(-a * ts)) / a)
        r = T - ts
        v = -c + (vs + c) * np.exp(-a * r)
        return [v, xs - c * r + (vs + c) * (1 - np.exp(-a * r)) / a - d]

    return fsolve(ends, [K1 * T**2 / (4 * d), T / 2])


def test_a_drive_on_its_line_meets_it_between_the_knots(tmp_path):
    """A cart whose drive rides |F + K2 v| <= K1 while it speeds up: the velocity bends away from its
    chord, so at 10 knots the torque between them breaks the line by about (K2/M h)^2/8 of K1 though
    every knot meets it. The solve then bounds the line at the RK4 substeps too, on the same knots:
    the re-simulation (DOP853) finds the motion within 0.1% of K1, and its payload lies below the
    continuous optimum (within the 10 knots' discretization, 6%)."""
    M_cart, K1, K2, d, T = 10.0, 30.0, 30.0, 0.8, 1.5
    total, _ = _cart_with_back_emf(K1, K2, d, T)
    task = cart_task(K1, d, T, 10)
    task["actuators"]["rail"]["K2"] = K2
    result = solve(MODELS / "cart.urdf", write_task(tmp_path, task), log=None)
    knots_only, between = result.refinement
    assert (knots_only["knots"], knots_only["verified"]) == (10, False)
    assert (between["knots"], between["verified"]) == (10, True)
    assert knots_only["excess"] > 2.0                        # over 1% of K1 between the knots
    assert result.verified and result.verification["torque_violation"]["percent_of_K1"] < 0.1
    assert 0.94 * (total - M_cart) < result.payload_kg <= knots_only["payload_kg"] <= total - M_cart


def test_a_velocity_limit_caps_the_cart_to_a_trapezoid(tmp_path):
    """With velocity_limits, a cart of mass M moved d in T by |F| <= F at most v_max (the URDF's
    velocity limit) speeds up at a = v_max / (T - d / v_max), cruises and brakes: it carries
    F / a - M (8.75 kg where the bang-bang motion, 1 m/s at its peak, carries 10). The knots keep the
    limit, the re-simulation finds it kept between them, and `dlcc verify` reads it back."""
    from dlcc.verify import verify

    M, force, d, T, top = 10.0, 20.0, 1.0, 2.0, 0.8
    model = tmp_path / "cart.urdf"
    model.write_text((MODELS / "cart.urdf").read_text().replace('velocity="10"', f'velocity="{top}"'))
    task = {**cart_task(force, d, T, 100), "velocity_limits": True}
    result = solve(model, write_task(tmp_path, task), log=None)
    a = top / (T - d / top)
    assert result.converged and result.verified, result.message
    assert result.payload_kg == pytest.approx(force / a - M, rel=0.01)
    assert np.abs(result.trajectory["qd_rail"]).max() <= top * (1 + 1e-6)
    assert result.problem["velocity_limits"] == {"rail": top}
    assert result.verification["speed_violation"]["percent"] < 0.5
    assert "speed_violation" in verify(result)  # read back from result.json's problem
    free = solve(model, write_task(tmp_path, cart_task(force, d, T, 100), "free.yaml"), log=None)
    assert free.payload_kg == pytest.approx(force * T**2 / (4 * d) - M, rel=0.01)  # the line alone: 10 kg
    assert np.abs(free.trajectory["qd_rail"]).max() > 1.2 * top


def test_a_motion_beyond_the_urdfs_velocity_limit_is_noted_where_the_task_does_not_bound_speeds(tmp_path):
    """Without velocity_limits the bang-bang cart peaks near 1 m/s against its URDF's 0.8: one line after the
    verification's names the joint, its top speed and the limit, and says velocity_limits: true bounds it.
    Within the limit (the stock cart's 10 m/s), or with velocity_limits: true, nothing is said."""
    model = tmp_path / "cart.urdf"
    model.write_text((MODELS / "cart.urdf").read_text().replace('velocity="10"', 'velocity="0.8"'))
    task = cart_task(20.0, 1.0, 2.0, 20)
    log = io.StringIO()
    result = solve(model, write_task(tmp_path, task), log=log)
    lines = log.getvalue().splitlines()
    top = np.abs(result.trajectory["qd_rail"]).max()
    assert result.verified and top > 1.15 * 0.8
    assert lines[-2].startswith("verification passed") and lines[-1] == (
        f"velocity limits: the motion runs rail at up to {top:.3g} m/s against 0.8, beyond the URDF's velocity limit: "
        "only the torque-speed lines bound the speeds here, and velocity_limits: true bounds it too")
    for given, path in ((task, MODELS / "cart.urdf"), ({**task, "velocity_limits": True}, model)):
        log = io.StringIO()
        solve(path, write_task(tmp_path, given), log=log)
        assert "velocity limits:" not in log.getvalue()


def _speed_limited_grid_optimum(force, d, T, top, knots, M, points=16):
    """The largest payload a cart of mass M carries d in T from rest to rest, its force |F| <= force
    linear between ``knots`` + 1 evenly spaced knots and its speed at most ``top`` at ``points`` per
    interval: one LP in the accelerations u_j = F_j / (M + m_L), whose least largest |u_j| = U gives
    m_L = force / U - M (the motion's kinematics are linear in u; scipy's HiGHS solves it)."""
    from scipy.optimize import linprog

    h, n = T / knots, knots + 1
    s = np.linspace(0.0, h, points + 1)[1:]
    # v at t_j + s and x at T, as linear maps of u (the force linear between knots, so u too)
    rows_v, v_knot, x_end = [], np.zeros(n), np.zeros(n)
    for j in range(knots):
        for si in s:
            row = v_knot.copy()
            row[j] += si - si**2 / (2 * h)
            row[j + 1] += si**2 / (2 * h)
            rows_v.append(row)
        x_end = x_end + h * v_knot
        x_end[j] += h**2 / 3
        x_end[j + 1] += h**2 / 6
        v_knot = rows_v[-1]
    A_v = np.array(rows_v)
    c = np.r_[np.zeros(n), 1.0]                                       # minimize U
    A_ub = np.block([[A_v, np.zeros((len(A_v), 1))], [-A_v, np.zeros((len(A_v), 1))],
                     [np.eye(n), -np.ones((n, 1))], [-np.eye(n), -np.ones((n, 1))]])
    b_ub = np.r_[np.full(2 * len(A_v), top), np.zeros(2 * n)]
    A_eq = np.vstack([np.r_[v_knot, 0.0], np.r_[x_end, 0.0]])
    lp = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=[0.0, d], bounds=(None, None), method="highs")
    assert lp.status == 0, lp.message
    return force / lp.x[-1] - M


def test_a_speed_limited_task_infeasible_on_the_coarse_grid_is_solved_on_its_own_knots(tmp_path):
    """1 m in T = 1.27 s at most 0.8 m/s by 500 N on 100 knots: on the 50 knots that grid sequencing
    solves first, the speed ramps over intervals of 25 ms and cannot make it, while 100 knots can (the
    coarse run, to its looser tolerances, ends infeasible or on a motion that does not verify). The
    answer is the task's knots': converged, verified, below the trapezoid's F / a - M with
    a = v_max / (T - d / v_max) (2.5 kg), which no discretized motion can beat, and within 0.1% of the
    best motion on those knots (an LP of its own, its speed bounded at 16 points an interval), where
    the same LP on 50 knots moves not even the bare cart."""
    M, force, d, T, top = 10.0, 500.0, 1.0, 1.27, 0.8
    model = tmp_path / "cart.urdf"
    model.write_text((MODELS / "cart.urdf").read_text().replace('velocity="10"', f'velocity="{top}"'))
    result = solve(model, write_task(tmp_path, {**cart_task(force, d, T, 100), "velocity_limits": True}), log=None)
    coarse, fine = result.refinement[:2]
    assert coarse["knots"] == 50 and coarse["status"] in ("infeasible", "not_verified") and not coarse["verified"]
    assert (fine["knots"], fine["status"]) == (100, "converged")
    assert result.converged and result.verified, result.message
    assert result.payload_kg <= force / (top / (T - d / top)) - M
    assert result.payload_kg == pytest.approx(_speed_limited_grid_optimum(force, d, T, top, 100, M), rel=1e-3)
    assert _speed_limited_grid_optimum(force, d, T, top, 50, M) < 0  # the bare cart cannot on 50 knots


def test_velocity_limits_must_be_a_boolean(tmp_path):
    from dlcc.errors import InputError
    from dlcc.task import parse_task

    with pytest.raises(InputError, match="velocity_limits: expected true or false"):
        parse_task({**cart_task(20.0, 1.0, 2.0, 10), "velocity_limits": "urdf"})


def test_a_speed_that_keeps_its_limit_only_at_the_knots_is_caught_and_bounded_between_them(tmp_path):
    """A pendulum swung 2 rad in 1.5 s at most 1.6 rad/s on 9 knots: its speed peaks between two knots
    that keep the limit, the verification's speed check catches it, and the solves with the limit at
    the RK4 substeps (then on more knots) return a motion that keeps it between the knots too."""
    top = 1.6
    model = tmp_path / "pendulum.urdf"
    model.write_text((MODELS / "pendulum.urdf").read_text().replace('velocity="5"', f'velocity="{top}"'))
    task = {"payload_frame": "tip", "time": 1.5, "knots": 9, "joints": {"planned": ["pivot"]},
            "start": {"joints": {"pivot": -1.0}}, "goal": {"joints": {"pivot": 1.0}}, "velocity_limits": True,
            "actuators": {"pivot": {"K1": 20.0, "K2": 0.0}}}
    result = solve(model, write_task(tmp_path, task), log=None)
    first = result.refinement[0]
    assert not first["verified"] and first["failed_checks"][0].startswith("speed: the pivot joint runs")
    assert any(h["lines_between_knots"] for h in result.refinement)
    assert result.converged and result.verified, result.message
    assert result.verification["speed_violation"]["percent"] <= 0.5
    assert np.abs(result.trajectory["qd_pivot"]).max() <= top * (1 + 1e-6)


def test_a_travel_beyond_the_velocity_limit_in_t_is_infeasible_at_once(tmp_path, capsys):
    """1 m in 1 s at most 0.8 m/s cannot be done however strong the drive: exit 1 before any
    iteration, naming the joint, the travel, the reach and the time that would do."""
    from dlcc.cli import main

    model = tmp_path / "cart.urdf"
    model.write_text((MODELS / "cart.urdf").read_text().replace('velocity="10"', 'velocity="0.8"'))
    task = {**cart_task(500.0, 1.0, 1.0, 20), "velocity_limits": True}
    out = tmp_path / "out"
    code = main(["solve", str(model), str(write_task(tmp_path, task)), "--out", str(out), "--quiet", "--no-plots",
                 "--no-html"])
    result = __import__("json").loads((out / "result.json").read_text())
    assert code == 1 and result["status"] == "infeasible" and result["iterations"] == []
    assert result["diagnosis"]["kind"] == "speed" and result["diagnosis"]["joint"] == "rail"
    assert result["diagnosis"]["short_by"] == pytest.approx(0.2)
    assert "a time longer than 1.25 s" in result["message"]


def test_a_travel_near_the_velocity_limit_names_the_limit_in_its_diagnosis(tmp_path):
    """1 m in 1.28 s at most 0.8 m/s on 20 knots (intervals of 67 ms, too long to speed up in): no
    motion is found, and the diagnosis names the speed the joint must average (97.7% of its limit),
    which a stronger drive does not change."""
    model = tmp_path / "cart.urdf"
    model.write_text((MODELS / "cart.urdf").read_text().replace('velocity="10"', 'velocity="0.8"'))
    result = solve(model, write_task(tmp_path, {**cart_task(500.0, 1.0, 1.28, 20), "velocity_limits": True}),
                   log=None)
    assert result.exit_code == 1 and not result.verified
    assert result.diagnosis["speed_share"] == {"rail": pytest.approx(1.0 / (0.8 * 1.28))}
    assert "the rail joint must average 97.7% of its velocity limit over T" in result.message


def test_a_rail_beyond_its_no_load_speed_on_average_is_infeasible_at_once(tmp_path):
    """From rest to rest a rail's force has zero impulse, so |F + K2 v| <= K1 gives K2 d <= K1 T: the cart
    (K1/K2 = 1 m/s) asked for 0.8 m in 0.75 s is infeasible before any iteration, whatever it carries. The
    bound is the closed-form limit of the back-EMF bang-bang as the mass vanishes: at T = 0.85 s a
    positive mass can make it, and the task is not refused."""
    from dlcc.cli import main
    from dlcc.optimize.diagnosis import line_speed_infeasibility
    from dlcc.problem import resolve
    from dlcc.robot import load_robot
    from dlcc.task import load_task

    K1 = K2 = 30.0
    task = cart_task(K1, 0.8, 0.75, 20)
    task["actuators"]["rail"]["K2"] = K2
    out = tmp_path / "out"
    code = main(["solve", str(MODELS / "cart.urdf"), str(write_task(tmp_path, task)), "--out", str(out), "--quiet",
                 "--no-plots", "--no-html"])
    result = __import__("json").loads((out / "result.json").read_text())
    assert code == 1 and result["status"] == "infeasible" and result["iterations"] == []
    assert result["diagnosis"]["kind"] == "no_load_speed" and result["diagnosis"]["joint"] == "rail"
    assert result["diagnosis"]["short_by"] == pytest.approx(0.05)
    assert "a time longer than 0.8 s" in result["message"]
    total, _ = _cart_with_back_emf(K1, K2, 0.8, 0.85)
    assert 0 < total < 10.0
    slower = load_task(write_task(tmp_path, {**task, "time": 0.85}, "slower.yaml"))
    assert line_speed_infeasibility(resolve(load_robot(MODELS / "cart.urdf", slower), slower)) is None
