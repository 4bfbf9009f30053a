"""The methods on the dynamics-limited PUMA task: smooth torques that verify, and a run stopped
early that reports the best motion it found that meets the dynamics (never 0 kg)."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp

from dlcc import solve
from dlcc.errors import InputError
from dlcc.optimize import make_method
from dlcc.optimize.lp import LP, solve_lp
from dlcc.optimize.qp import torque_rate_terms
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.verify import DRIFT_TOLERANCE
from dlcc.task import load_task
from dlcc.verify import verify

from conftest import PUMA, ROOT, TASKS

UR5 = ROOT / "models" / "ur5_track.urdf.xacro"


@pytest.fixture(scope="module")
def dynamics_limited():
    return solve(str(PUMA), TASKS / "puma_dynamics.yaml", log=None)


def test_torques_do_not_chatter_and_verify_between_knots(dynamics_limited):
    """Each planned joint's torque changes sum to at most 8 K1, and the torque the motion needs
    between the knots stays within 0.5% of K1 of its torque-speed line."""
    r = dynamics_limited
    assert r.converged and r.problem["method"] == "qp"
    changes = r.torque_changes()
    assert sorted(changes) == sorted(r.problem["planned"])
    for joint, total in changes.items():
        assert total <= 8.0, joint
    assert r.verification["torque_violation"]["percent_of_K1"] <= 0.5
    assert r.verification["interval_position_drift"] < 0.1 * DRIFT_TOLERANCE


def test_the_torque_rate_price_costs_little_payload(dynamics_limited):
    """The regularized method's payload is within 0.5% of the paper's ILP's on the same task,
    and the track still decides it: the payload stays below the static capacity."""
    ilp = solve(str(PUMA), TASKS / "puma_dynamics.yaml", log=None, check=False, method="ilp")
    assert ilp.converged
    assert dynamics_limited.payload_kg == pytest.approx(ilp.payload_kg, rel=5e-3)
    assert dynamics_limited.payload_kg < 0.8 * min(dynamics_limited.static_capacity_kg.values())


def test_torque_rate_terms_match_the_function():
    """Gradient and Hessian of R against finite differences of R itself."""
    rng = np.random.default_rng(3)
    tau, K1, w = rng.normal(size=(6, 2)), np.array([2.0, 5.0]), 0.7
    R = lambda t: 0.5 * w * np.sum((np.diff(t, axis=0) / K1) ** 2)
    g, H = torque_rate_terms(tau, K1, w, 3, 3 + tau.size + 2)
    step = rng.normal(size=tau.shape)
    x = np.zeros(H.shape[0])
    x[3: 3 + tau.size] = step.ravel()
    assert g @ x == pytest.approx((R(tau + 1e-6 * step) - R(tau - 1e-6 * step)) / 2e-6, rel=1e-6)
    assert x @ (H @ x) == pytest.approx(2 * (R(tau + step) - R(tau) - g @ x), rel=1e-9)


def test_the_torque_variation_rows_model_it_exactly():
    """The QP's variation variables come out as the new torques' variation, ``|diff(tau + dtau)| / K1``
    (computed from the step, outside the QP), so its objective holds the merit's price of it; and its
    rows are inequalities after the defect rows, which keep their indices (their multipliers price the
    merit)."""
    task = load_task(TASKS / "puma_dynamics.yaml")
    task.knots = 12
    problem = resolve(load_robot(str(PUMA), task), task)
    method = make_method(problem)
    guess = quintic_guess(problem).trajectory
    traj = replace(guess, tau=guess.tau[: method.layout.tau_knots], mass=1.0)
    lin = method.transcription.linearize(traj)
    program, _ = method.subproblem(traj, lin, method.bounds(traj), 0.5)
    sol = method.lp_solver.solve(program)
    assert sol.ok
    size, layout = method.layout.size, method.layout
    dtau = sol.x[layout.tau: layout.mass].reshape(traj.tau.shape)
    new = np.abs(np.diff(traj.tau + dtau, axis=0)) / method.K1
    np.testing.assert_allclose(sol.x[size:].reshape(new.shape), new, atol=1e-6)
    assert method.torque_variation_cost(traj.tau + dtau) == pytest.approx(
        method.torque_variation_weight * sol.x[size:].sum(), rel=1e-6)
    assert program.defect_rows.stop <= program.n_eq  # the variation's rows are inequalities, after them


@pytest.mark.parametrize("method, cap", [("qp", 15), ("ilp", 20)])
def test_a_capped_run_reports_its_best_feasible_payload(method, cap):
    """Stopped by the iteration cap, a run is not converged (exit 1) and reports at least the
    largest payload among its iterates that meet the dynamics and the goal (more when its last
    iterate, moved onto the dynamics, carries more), verified by re-simulation."""
    task = load_task(TASKS / "puma_dynamics.yaml")
    task.max_iterations = cap
    r = solve(str(PUMA), task, log=None, method=method)
    assert r.status == "not_converged" and not r.converged and r.exit_code == 1
    tol = task.tolerances
    accepted = [it["payload_kg"] for it in r.iterations if it["accepted"]]
    feasible = [it["payload_kg"] for it in r.iterations
                if it["accepted"] and it["max_defect"] <= tol.defect and it["end_error"] <= tol.eps1]
    assert r.payload_kg >= max(feasible, default=0.0) - 1e-12 and r.payload_kg > 5.0
    assert r.payload_kg <= max(accepted) + 1e-12  # no more than the iteration reached
    assert not any(c.startswith("dynamics:") for c in r.failed_checks)  # the flow meets its knots
    assert r.verification["torque_violation"]["percent_of_K1"] <= 1.0
    assert "not converged" in r.message and f"{r.payload_kg:.4f} kg" in r.message
    assert "more iterations (max_iterations) may carry more" in r.message  # below the capacity, stopped by the cap
    again = verify(r)  # the saved trajectory carries that payload
    assert again["torque_violation"]["percent_of_K1"] <= 1.0


def test_a_capped_run_whose_best_motion_carries_the_static_capacity_has_converged(monkeypatch):
    """The static capacity bounds every motion's payload (the final constraint of section 4): a run stopped by
    the cap whose best motion on the dynamics carries it has its answer (the Newton steps that settle a run at
    the capacity made to fail, so only the cap ends it), exit 0, verified; stopped before it has not."""
    from dlcc.optimize import method as methods

    monkeypatch.setattr(methods.Method, "settled", lambda self, *a, **k: (None, False))
    capacity = None
    for cap, converged in ((1, False), (5, True)):
        task = load_task(TASKS / "puma_shoulder_origin.yaml")
        task.max_iterations = cap
        r = solve(str(PUMA), task, log=None)
        capacity = min(r.static_capacity_kg.values())
        assert r.converged is converged and r.exit_code == (0 if converged else 1), r.message
        assert r.verified
        if converged:
            assert r.payload_kg == pytest.approx(capacity, abs=1e-9) and methods.AT_CAPACITY in r.message
        else:
            assert r.payload_kg < capacity - 0.5 and "1 iteration (" in r.message


def test_a_converged_run_reports_no_less_than_its_best_iterate(dynamics_limited):
    """Converged, a run reports at least the largest payload among its iterates that meet the dynamics
    and the goal: the regularization trades a converged iterate's last 1e-5 for smoother torques, and
    the iterate it passed on the way is kept."""
    r = dynamics_limited
    tol = load_task(TASKS / "puma_dynamics.yaml").tolerances
    feasible = [it["payload_kg"] for it in r.iterations
                if it["accepted"] and it["max_defect"] <= tol.defect and it["end_error"] <= tol.eps1]
    assert r.converged and len(feasible) >= 3
    assert r.payload_kg >= max(feasible) - 1e-12


def test_eq_49_ends_a_run_whose_payload_stalls_on_the_dynamics():
    """Eq 49 on the payload: a window of iterates that all meet the dynamics (nan: one that does not)
    and gain less than eps3 over the first of them stalls, whatever the merit does meanwhile."""
    from dlcc.optimize.method import PAYLOAD_WINDOW, _payload_stalled

    flat = [39.2222] + [39.2222 + 4e-5 * (k % 2) for k in range(PAYLOAD_WINDOW)]
    assert _payload_stalled(flat, 1e-3)
    assert _payload_stalled([1.0, 5.0] + flat, 1e-3)          # only the last window counts
    assert not _payload_stalled(flat[1:], 1e-3)                # shorter than the window
    assert not _payload_stalled(flat[:-1] + [39.2233], 1e-3)   # gains eps3 at the end
    assert not _payload_stalled(flat[:4] + [np.nan] + flat[5:], 1e-3)  # one misses the dynamics
    assert _payload_stalled(flat[:-1] + [39.0], 1e-3)          # a loss is no gain


def test_a_payload_settled_near_the_dynamics_is_read_over_two_windows():
    """The payload has settled near the dynamics over PAYLOAD_WINDOW iterations within NEAR_DEFECT defect
    tolerances, or over STALL_WINDOW within HOVER_DEFECT (free ends at their static capacity hover at 10
    to 50 tolerances for dozens of iterations); not where it still climbs, nor farther off."""
    from dlcc.optimize.method import HOVER_DEFECT, NEAR_DEFECT, PAYLOAD_WINDOW, STALL_WINDOW, _settled_near

    near = [(16.619, 0.5 * NEAR_DEFECT)] * (PAYLOAD_WINDOW + 1)
    assert _settled_near(near, 1e-3)
    hovering = [(16.619 + 1e-5 * (k % 2), 0.5 * HOVER_DEFECT) for k in range(STALL_WINDOW + 1)]
    assert _settled_near(hovering, 1e-3)
    assert not _settled_near(hovering[1:], 1e-3)                                   # shorter than its window
    assert not _settled_near(hovering[:-1] + [(16.619, 2 * HOVER_DEFECT)], 1e-3)  # one too far off
    climbing = [(16.5 + 3e-3 * k, 0.5 * HOVER_DEFECT) for k in range(STALL_WINDOW + 1)]
    assert not _settled_near(climbing, 1e-3)


def test_newton_steps_that_give_up_less_than_eps3_of_the_capacity_are_lifted_back_onto_it():
    """A UR5 on its track reaches its goal's static capacity in three steps, far off the dynamics; the Newton
    steps onto them from a later iterate give up 1e-4 kg of it. Lifted back to the capacity, the payload
    pinned, one more Newton step meets the dynamics there: the run ends at the capacity itself, on the
    dynamics (before, 5 iterations later); and every iterate the steps leave on the dynamics counts toward
    the best one."""
    task = load_task(ROOT / "tasks" / "study" / "ur5_10.yaml")
    r = solve(str(ROOT / "models" / "ur5_track.urdf.xacro"), task, log=None, check=False)
    capacity = min(r.static_capacity_kg.values())
    tol = task.tolerances
    assert r.converged and "reached the static capacity" in r.message
    assert r.payload_kg == pytest.approx(capacity, rel=1e-9)
    assert capacity - tol.eps3 < r.iterations[-2]["payload_kg"] < capacity - 1e-6  # the Newton steps' payload
    assert r.iterations[-1]["max_defect"] <= tol.defect
    on_dynamics = [it["payload_kg"] for it in r.iterations
                   if it["max_defect"] <= tol.defect and it["end_error"] <= tol.eps1]
    assert r.payload_kg >= max(on_dynamics) - 1e-12
    assert len(r.iterations) < 23


def test_a_diagnosis_ends_where_its_widening_falls_by_less_than_a_share_of_itself():
    """The search for the least widening of the lines stops once, over STALL_WINDOW iterations all on the
    dynamics, its merit falls by less than WIDENING_STALL of the widening's cost; not while it falls
    faster, nor over a window with an iterate off the dynamics (nan), nor before the window is full."""
    from dlcc.optimize.method import STALL_WINDOW, WIDENING_STALL, _widening_stalled

    cost = 3.4
    slow = [cost + 0.5 * WIDENING_STALL * cost * (1 - k / STALL_WINDOW) for k in range(STALL_WINDOW + 1)]
    on = [0.0] * (STALL_WINDOW + 1)
    assert _widening_stalled(slow, on, cost)
    fast = [cost + 2 * WIDENING_STALL * cost * (1 - k / STALL_WINDOW) for k in range(STALL_WINDOW + 1)]
    assert not _widening_stalled(fast, on, cost)
    assert not _widening_stalled(slow, on[:-1] + [np.nan], cost)
    assert not _widening_stalled(slow[1:], on[1:], cost)


def test_a_diagnosis_that_meets_no_motion_for_long_gives_up(monkeypatch):
    """A search for the least widening whose iterates have met the dynamics and the goal at none of its
    first DIAGNOSIS_PATIENCE iterations ends there, unconverged (no answer, where it ran to the cap)."""
    from dlcc.optimize import method as methods
    from dlcc.optimize.qp import RegularizedQP

    monkeypatch.setattr(methods, "DIAGNOSIS_PATIENCE", 2)
    task = load_task(TASKS / "puma_dynamics.yaml")
    problem = resolve(load_robot(str(PUMA), task), task)
    guess = replace(quintic_guess(problem).trajectory, mass=0.0)
    repair = RegularizedQP(problem, relax=True)
    guess = replace(guess, tau=guess.tau * 0.0)  # far off the dynamics
    out = repair.run(guess, log=None)
    assert all(r.max_defect > task.tolerances.defect for r in out.iterations)
    assert not out.converged and len(out.iterations) == 2
    assert "no iterate has met the dynamics and the goal in 2 iterations" in out.reason


def test_unknown_method_is_refused():
    """A method name that does not exist is an input error naming the ones that do."""

    task = load_task(TASKS / "puma_shoulder_origin.yaml")
    problem = resolve(load_robot(str(PUMA), task), task)
    with pytest.raises(InputError, match="qp, ilp"):
        make_method(problem, "newton")


def test_a_diverged_flow_is_named_as_such():
    """A defect no torque could close (the flow diverged over too long an interval) is reported as a
    divergence with the fix, not as an astronomical torque shortfall; a real shortfall keeps its figure."""
    from dlcc.optimize.diagnosis import describe_shortfall
    from dlcc.robot import load_robot
    from dlcc.task import load_task

    task = load_task(TASKS / "puma_dynamics.yaml")
    robot = load_robot(PUMA, task)
    d = {"kind": "dynamics", "joint": "shoulder", "time_s": 1.0, "short_by": 1.3e37, "max_defect": 2e37,
         "end_error": 0.0, "end_joint": "track", "end_error_kind": "position"}
    text = describe_shortfall(robot, d, 1e-4)
    assert "diverges near the shoulder joint" in text and "more knots" in text and "e+37" not in text.split("(")[0]
    text = describe_shortfall(robot, {**d, "short_by": 2.5, "max_defect": 0.01}, 1e-4)
    assert "would need 2.5 N*m more" in text


def test_highs_solves_the_ilp_to_the_same_payload():
    """HiGHS's warm-started simplex and Clarabel give the ILP the same answer on the dynamics-limited
    task (20 knots): converged, verified, the payloads within 1e-3; the paper's task reaches its
    static capacity (in more iterations than with Clarabel: the simplex's vertex steps wander along
    the flat optimal faces that the interior point crosses at their centre); the QP method refuses
    HiGHS."""
    task = load_task(TASKS / "puma_dynamics.yaml")
    task.knots = 20
    runs = {s: solve(str(PUMA), task, log=None, method="ilp", lp_solver=s) for s in ("clarabel", "highs")}
    for r in runs.values():
        assert r.converged and r.verified and r.problem["lp_solver"] in ("clarabel", "highs")
    assert runs["highs"].payload_kg == pytest.approx(runs["clarabel"].payload_kg, rel=1e-3)
    paper = solve(str(PUMA), TASKS / "puma_shoulder_origin.yaml", log=None, method="ilp", lp_solver="highs")
    assert paper.converged and paper.verified
    assert paper.payload_kg == pytest.approx(2.8635, abs=1e-4)
    with pytest.raises(InputError, match="--method ilp"):
        solve(str(PUMA), TASKS / "puma_dynamics.yaml", log=None, lp_solver="highs")


def test_a_defect_weight_below_the_multipliers_is_steered_up():
    """With the defect weight at 1, far below the track's multiplier (about the robot's mass per m/s),
    the step buys payload by keeping defects that a step minding only the dynamics removes: the
    steering rule raises the weight at once, and the run ends at the default weight's answer or a
    better local optimum, in about as many iterations (before the rule, and the torque-variation
    price: 145 iterations)."""
    import io

    task = load_task(TASKS / "puma_dynamics.yaml")
    task.knots = 20
    default = solve(str(PUMA), task, log=None, check=False)
    task.defect_weight = 1.0
    log = io.StringIO()
    low = solve(str(PUMA), task, log=log, check=False)
    assert "defect weight raised to 10: the step kept defects" in log.getvalue()
    assert low.converged and low.status == "converged"
    assert low.payload_kg >= default.payload_kg * (1 - 1e-4)
    assert len(low.iterations) <= 1.5 * len(default.iterations)


def test_an_infeasible_subproblem_grows_the_trust_region():
    """Interpolated onto twice the knots, the 20-knot answer breaks the torque-speed lines at the new
    knots by more than a trust region of 1e-4 lets it move, so the first subproblem is infeasible.
    A smaller region only shrinks the feasible set: the run grows it and ends at the answer from the
    default region (it used to halve the region down to 1e-6 and give up)."""
    from dlcc.refine import at_knots, interpolate

    task = load_task(TASKS / "puma_dynamics.yaml")
    task.knots = 20
    problem = resolve(load_robot(str(PUMA), task), task)
    coarse = make_method(problem, "qp").run(quintic_guess(problem).trajectory, log=None)
    assert coarse.converged
    finer = at_knots(problem, 40)
    seed = interpolate(coarse.trajectory, problem, finer)
    default = make_method(finer, "qp").run(seed, log=None)
    finer.task.initial_radius = 1e-4
    small = make_method(finer, "qp").run(seed, log=None)
    assert small.iterations[0].lp_status == "PrimalInfeasible"
    assert small.iterations[1].radius == pytest.approx(4e-4)
    assert default.converged and small.converged
    assert small.trajectory.mass == pytest.approx(default.trajectory.mass, rel=1e-4)


def test_grid_sequencing_reaches_the_direct_answer_in_fewer_fine_steps():
    """tasks/puma_dynamics.yaml on 100 knots: solved first on 50, the run on 100 knots ends at the
    payload the iteration reaches from the quintic guess on 100 knots directly, in fewer steps on 100
    knots (14 against 21)."""
    task = load_task(TASKS / "puma_dynamics.yaml")
    task.knots = 100
    problem = resolve(load_robot(str(PUMA), task), task)
    direct = make_method(problem, "qp").run(quintic_guess(problem).trajectory, log=None)
    sequenced = solve(str(PUMA), TASKS / "puma_dynamics.yaml", knots=100, log=None, check=False)
    assert direct.converged and sequenced.converged
    assert [h["knots"] for h in sequenced.refinement] == [50, 100]
    fine = [i for i in sequenced.iterations if i["knots"] == 100]
    assert len(fine) < len(direct.iterations)
    assert sequenced.payload_kg == pytest.approx(direct.trajectory.mass, rel=1e-4)
    coarse = sequenced.refinement[0]["payload_kg"]  # the run on 100 knots says it started from that one's motion
    assert f"; started from the last run's motion ({coarse:.4f} kg), static capacity" in sequenced.message


def test_a_sequenced_solves_coarse_run_stops_at_looser_tolerances_and_the_answer_stays(monkeypatch):
    """The coarse run of a grid-sequenced solve is solved to COARSE_TOLERANCE times eps2 and eps3 and
    COARSE_DEFECT times the defects' tolerance: on puma_02 at 200 knots it takes fewer iterations than to the
    task's own, and the answer on 200 knots is the same to 1e-4."""
    from dlcc import refine

    task = load_task(ROOT / "tasks" / "study" / "puma_02.yaml")
    loose = solve(str(PUMA), task, knots=200, log=None, check=False)
    monkeypatch.setattr(refine, "COARSE_TOLERANCE", 1.0)
    monkeypatch.setattr(refine, "COARSE_DEFECT", 1.0)
    tight = solve(str(PUMA), task, knots=200, log=None, check=False)
    coarse = [[i for i in r.iterations if i["knots"] == 50] for r in (loose, tight)]
    assert loose.converged and tight.converged
    assert len(coarse[0]) < len(coarse[1])
    assert max(i["max_defect"] for i in coarse[0][-1:]) <= refine.COARSE_DEFECT * task.tolerances.defect
    assert loose.payload_kg == pytest.approx(tight.payload_kg, rel=1e-4)


def test_near_the_dynamics_the_step_is_solved_without_its_virtual_controls():
    """Once an iterate meets the dynamics, the subproblem drops its virtual controls and the bounds
    they leave empty (2 m * 2n columns and rows fewer). Where the elastic program's penalty is exact
    (its virtual controls vanish) that is the same step, with the same multipliers on the dynamics'
    rows, which price the merit. Clarabel without iterative refinement reaches the objective it
    reaches with it."""
    task = load_task(TASKS / "puma_dynamics.yaml")
    task.knots, task.max_iterations = 12, 8
    problem = resolve(load_robot(str(PUMA), task), task)
    method = make_method(problem)
    guess = quintic_guess(problem).trajectory
    traj = method.run(replace(guess, tau=guess.tau[: method.layout.tau_knots]), log=None).trajectory
    lin = method.transcription.linearize(traj)
    assert np.abs(lin[0]).max() <= task.tolerances.defect
    program, _ = method.subproblem(traj, lin, method.bounds(traj), 0.5)
    layout, virtual = method.layout, slice(method.layout.nu_pos, method.layout.sigma)
    elastic = method.lp_solver.solve(program)  # Clarabel without iterative refinement, as by default
    assert elastic.ok and np.abs(elastic.x[virtual]).max() < 1e-8
    assert solve_lp(program, refine=True).objective == pytest.approx(elastic.objective, abs=1e-8)
    reduced, _ = program.without(virtual)
    count = 2 * layout.m * layout.nx
    assert reduced.shape == (program.shape[0] - count, program.shape[1] - count)
    method.strict = True
    strict = method.solve(program)
    assert strict.ok and len(strict.x) == len(elastic.x) and not strict.x[virtual].any()
    assert strict.objective == pytest.approx(elastic.objective, abs=1e-8)
    assert strict.x[layout.mass] == pytest.approx(elastic.x[layout.mass], abs=1e-6)
    np.testing.assert_allclose(strict.x, elastic.x, atol=1e-4)  # flat directions: to the solvers' tolerance
    rows = program.defect_rows
    np.testing.assert_allclose(strict.duals[rows], elastic.duals[rows],
                               atol=1e-6 * np.abs(elastic.duals[rows]).max())


def test_corrections_repeat_while_they_converge(monkeypatch):
    """The first step of tasks/puma_dynamics.yaml leaves second-order defects that one correction
    does not remove. Corrected again from each correction, the defects' cost falls at least twofold
    per correction and the step's merit is lower than after one."""
    from itertools import pairwise

    from dlcc.optimize import method as methods

    task = load_task(TASKS / "puma_dynamics.yaml")
    problem = resolve(load_robot(str(PUMA), task), task)
    method = make_method(problem)
    traj = quintic_guess(problem).trajectory
    lin = method.transcription.linearize(traj)
    phi, bounds, radius = method.merit(traj, lin[0]), method.bounds(traj), problem.task.initial_radius
    program, expand = method.subproblem(traj, lin, bounds, radius)
    sol = expand(method.solve(program))
    predicted = method.predicted(phi, traj, sol)
    step = method.trial(traj, sol)
    costs = []
    original = method._correction

    def counted(*args):
        better, spent = original(*args)
        costs.append(method.defect_cost(better.defects))
        return better, spent

    monkeypatch.setattr(method, "_correction", counted)
    steps = {}
    for most in (1, methods.SOC_MAX):
        monkeypatch.setattr(methods, "SOC_MAX", most)
        costs.clear()
        steps[most] = method.corrected(traj, lin, bounds, radius, step, phi, predicted, (program, expand))
    converging = costs[:-1]  # each correction but the last halved the cost, or there were no more
    assert len(costs) > 1 and all(b <= methods.SOC_CONTRACTION * a for a, b in pairwise(converging))
    assert steps[methods.SOC_MAX].merit < steps[1].merit


def test_a_stationary_step_ends_the_run_where_going_on_gains_less_than_eps3():
    """The study's ur5_06 ends on a step inside the trust region whose model promises less than
    eps3; run on from there with that rule off, the iteration gains less than eps3."""
    from dlcc.optimize.qp import RegularizedQP

    task = load_task(TASKS / "study" / "ur5_06.yaml")
    problem = resolve(load_robot(str(UR5), task), task)
    method = make_method(problem)
    out = method.run(quintic_guess(problem).trajectory, log=None)
    assert out.converged and out.reason.startswith("stationary: a step inside the trust region")
    on = make_method(problem)
    on.stationary = lambda *args: False
    assert isinstance(on, RegularizedQP)
    further = on.run(out.trajectory, log=None)
    assert further.converged and further.trajectory.mass - out.trajectory.mass < task.tolerances.eps3


def test_piqp_solves_the_subproblems_as_clarabel_does():
    """PIQP, the trust region as bounds, solves a subproblem of the dynamics-limited task to
    Clarabel's objective and step, with the defect rows' multipliers (which price the merit) and the
    whole stationarity condition ``P x + c + A'z = 0`` in Clarabel's row order and sign; a program
    whose bounds contradict each other is infeasible to both."""
    from dlcc.optimize.lp import Clarabel
    from dlcc.optimize.piqp import PIQP

    problem = resolve(load_robot(PUMA, load_task(TASKS / "puma_dynamics.yaml")),
                      load_task(TASKS / "puma_dynamics.yaml"))
    qp = make_method(problem, "qp")
    traj = quintic_guess(problem).trajectory
    lin = qp.transcription.linearize(traj)
    program, _ = qp.subproblem(traj, lin, qp.bounds(traj), 0.25)
    a, b = PIQP().solve(program), Clarabel().solve(program)
    assert a.status == b.status == "Solved"
    assert a.objective == pytest.approx(b.objective, rel=1e-7, abs=1e-9)
    np.testing.assert_allclose(a.x, b.x, atol=1e-5 * np.abs(b.x).max())
    rows = program.defect_rows
    np.testing.assert_allclose(a.duals[rows], b.duals[rows], atol=1e-5 * np.abs(b.duals[rows]).max())
    P = program.P + program.P.T - sp.diags(program.P.diagonal())
    assert np.abs(P @ a.x + program.c + program.A.T @ a.duals).max() < 1e-6 * np.abs(program.c).max()
    # x_0 <= -1 and x_0 >= 0
    A = sp.csc_matrix(([1.0, -1.0], ([0, 1], [0, 0])), shape=(2, 2))
    bad = LP(np.zeros(2), A, np.array([-1.0, 0.0]), 0, 2, sp.identity(2, format="csc"))
    assert PIQP().solve(bad).status == Clarabel().solve(bad).status == "PrimalInfeasible"


def test_the_qp_method_with_piqp_reaches_the_same_answers():
    """``--lp-solver piqp``: the dynamics-limited task's payload as with Clarabel (within 1e-5),
    converged and verified, and the paper's feasible reading at its static capacity."""
    runs = {s: solve(str(PUMA), TASKS / "puma_dynamics.yaml", log=None, lp_solver=s)
            for s in ("clarabel", "piqp")}
    for r in runs.values():
        assert r.converged and r.verified
    assert runs["piqp"].problem["lp_solver"] == "piqp"
    assert runs["piqp"].payload_kg == pytest.approx(runs["clarabel"].payload_kg, rel=1e-5)
    paper = solve(str(PUMA), TASKS / "puma_shoulder_origin.yaml", log=None, lp_solver="piqp")
    assert paper.converged and paper.verified and paper.payload_kg == pytest.approx(2.8635, abs=1e-4)


def test_each_variables_trust_region_follows_the_signs_of_its_steps():
    """After an accepted step a variable's scale shrinks by SCALE_DOWN where its step reverses the last
    one's sign and grows by SCALE_UP where it keeps it, between SCALE_LEAST and its own; a variable
    that either step hardly moves keeps its scale; a rejected step changes nothing; and the region's
    boundary is judged on the own scales."""
    from dlcc.optimize import qp as qp_module

    task = load_task(TASKS / "puma_dynamics.yaml")
    method = make_method(resolve(load_robot(PUMA, task), task), "qp")
    e, own = method.layout.e, method.scale.copy()
    first = np.zeros(e)
    first[:4] = [1.0, -1.0, 1.0, 1e-6]
    second = np.zeros(e)
    second[:4] = [-0.5, -0.5, 0.2, 1.0]   # reversed, kept, kept; the fourth barely moved before
    method.judged(0.5, True, False, first * own)
    np.testing.assert_array_equal(method.trust_scale(), own)     # a first step sets no sign to follow
    method.judged(0.5, True, False, second * own)
    down, up = qp_module.SCALE_DOWN, qp_module.SCALE_UP
    np.testing.assert_allclose(method.trust_scale()[:4] / own[:4], [down, 1.0, 1.0, 1.0])   # kept: capped at 1
    assert np.array_equal(method.trust_scale()[4:], own[4:])
    method.judged(0.5, False, False, first * own)        # a rejected step changes nothing
    np.testing.assert_allclose(method.trust_scale()[:4] / own[:4], [down, 1.0, 1.0, 1.0])
    for k in range(12):                                  # reversing again and again: down to the floor
        method.judged(0.5, True, False, (first if k % 2 == 0 else second) * own)
    assert method.trust_scale()[0] / own[0] == pytest.approx(qp_module.SCALE_LEAST)
    method.judged(0.5, True, False, -second * own)       # the first variable keeps its sign now
    method.judged(0.5, True, False, -second * own)
    assert method.trust_scale()[0] / own[0] == pytest.approx(qp_module.SCALE_LEAST * up)
    np.testing.assert_array_equal(method.scale, own)   # the own scales, against which the boundary is judged


def test_a_qp_that_needed_equilibration_makes_the_next_ones_start_equilibrated(monkeypatch):
    """Clarabel's QPs: where the plain solve fails and the equilibrated one solves, the next QPs are
    solved equilibrated first; where that fails, plain again (and from then on)."""
    from dlcc.optimize import lp as lps

    calls = []
    outcomes = iter(["AlmostSolved", "Solved",      # plain fails, equilibrated solves
                     "Solved",                      # the next: equilibrated first, solves
                     "AlmostSolved", "Solved",      # equilibrated first fails, plain solves
                     "Solved"])                     # plain first again

    def fake(program, tol, refine, solver=None, max_iter=lps.MAX_ITERATIONS):
        calls.append(program.equilibrate)
        return lps.LPSolution(np.zeros(2), 0.0, next(outcomes), 1e-3), object()

    monkeypatch.setattr(lps, "_clarabel", fake)
    qp = LP(c=np.zeros(2), A=sp.csc_matrix(np.eye(2)), b=np.ones(2), n_eq=0, n_ineq=2,
            P=sp.csc_matrix(np.eye(2)))
    solver = lps.Clarabel()
    statuses = [solver.solve(qp).status for _ in range(4)]
    assert statuses == ["Solved"] * 4
    assert calls == [False, True, True, True, False, False]
    assert not solver.equilibrated


def test_the_equilibrated_retry_of_a_qp_is_capped_and_then_refined(monkeypatch):
    """A QP whose plain solve falls short is solved again equilibrated in at most EQUILIBRATED_ITERATIONS
    interior-point iterations; where that does not solve it, plain with the refinement, in the full count."""
    from dlcc.optimize import lp as lps

    calls = []
    outcomes = iter(["AlmostSolved", "MaxIterations", "Solved"])

    def fake(program, tol, refine, solver=None, max_iter=lps.MAX_ITERATIONS):
        calls.append((program.equilibrate, refine, max_iter))
        return lps.LPSolution(np.zeros(2), 0.0, next(outcomes), 1e-3), object()

    monkeypatch.setattr(lps, "_clarabel", fake)
    qp = LP(c=np.zeros(2), A=sp.csc_matrix(np.eye(2)), b=np.ones(2), n_eq=0, n_ineq=2,
            P=sp.csc_matrix(np.eye(2)))
    solver = lps.Clarabel()
    sol = solver.solve(qp)
    assert sol.status == "Solved" and sol.solve_time == pytest.approx(3e-3)
    assert calls == [(False, False, lps.MAX_ITERATIONS), (True, False, lps.EQUILIBRATED_ITERATIONS),
                     (False, True, lps.MAX_ITERATIONS)]
    assert lps.EQUILIBRATED_ITERATIONS < lps.MAX_ITERATIONS
    assert not solver.equilibrated


def test_clarabel_stops_a_subproblem_at_its_iteration_cap():
    """``solve_lp``'s ``max_iter`` reaches Clarabel: a QP that needs more interior-point iterations than
    allowed ends MaxIterations, and solves with the default count."""
    from dlcc.optimize.lp import solve_lp

    n = 30
    qp = LP(c=-np.ones(n), A=sp.csc_matrix(np.vstack([np.eye(n), -np.eye(n)])), b=np.r_[np.ones(n), np.zeros(n)],
            n_eq=0, n_ineq=2 * n, P=sp.csc_matrix(1e-3 * np.eye(n)))
    assert solve_lp(qp, max_iter=1).status == "MaxIterations"
    sol = solve_lp(qp)
    assert sol.status == "Solved"
    np.testing.assert_allclose(sol.x, np.ones(n), atol=1e-7)   # min -sum x + 1e-3/2 |x|^2 on [0, 1]^n
