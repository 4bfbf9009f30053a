"""The paper's condensed LP (eq 20-45) against the sparse LP built from the same linearization."""

from dataclasses import replace

import numpy as np
import pytest

from dlcc.optimize.condensed import build_condensed_lp
from dlcc.optimize.ilp import ILP
from dlcc.optimize.lp import solve_lp
from dlcc.problem import quintic_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import load_task
from dlcc.trajectory import Trajectory
from dlcc.optimize.transcription import TRANSCRIPTIONS, build_lp

from conftest import PUMA, TASKS

RADII = (0.05, 0.25, 1.0)


def _problem(transcription: str, knots: int):
    task = load_task(TASKS / "puma_shoulder_origin.yaml")
    task.knots = knots
    task.transcription = transcription
    return resolve(load_robot(PUMA, task), task)


def _perturbed(problem, ilp: ILP, guess: Trajectory) -> Trajectory:
    """The guess moved off rest-to-rest: generic velocities, torques and payload, torques on their lines."""
    rng = np.random.default_rng(7)
    vp, n, K = problem.robot.vp, problem.robot.n, ilp.layout.tau_knots
    V = guess.V.copy()
    V[1:-1, vp] += rng.normal(scale=0.2, size=(len(V) - 2, n))
    tau = guess.tau[:K] + rng.normal(scale=2.0, size=(K, n))
    tau = np.clip(tau, -ilp.K1 - ilp.K2 * V[:K, vp], ilp.K1 - ilp.K2 * V[:K, vp])
    return Trajectory(guess.Q, V, tau, 1.7)


@pytest.fixture(scope="module", params=sorted(TRANSCRIPTIONS))
def iterates(request):
    problem = _problem(request.param, knots=12)
    ilp = ILP(problem)
    guess = quintic_guess(problem).trajectory
    guess = replace(guess, tau=guess.tau[: ilp.layout.tau_knots])
    return ilp, {"quintic": guess, "perturbed": _perturbed(problem, ilp, guess)}


def _both(ilp: ILP, traj: Trajectory, radius: float):
    lin = ilp.transcription.linearize(traj)
    bounds = ilp.bounds(traj)
    sparse_lp = build_lp(ilp.layout, traj, lin, bounds, radius)
    condensed = build_condensed_lp(ilp.layout, traj, lin, bounds, radius)
    raw = solve_lp(condensed.lp)
    return sparse_lp, solve_lp(sparse_lp), condensed, raw, condensed.expand(raw)


@pytest.mark.parametrize("start", ["quintic", "perturbed"])
@pytest.mark.parametrize("radius", RADII)
def test_same_optimum_as_sparse(iterates, start, radius):
    """Condensed and sparse LPs reach the same objective and payload step, and the expanded point is feasible."""
    ilp, trajectories = iterates
    sparse_lp, sparse, _, raw, expanded = _both(ilp, trajectories[start], radius)
    assert sparse.ok and expanded.ok, (sparse.status, expanded.status)
    assert (expanded.status, expanded.solve_time) == (raw.status, raw.solve_time)
    assert expanded.objective == pytest.approx(sparse.objective, rel=1e-6, abs=1e-9)
    mass = ilp.layout.mass
    assert expanded.x[mass] == pytest.approx(sparse.x[mass], abs=1e-6)
    # A x + s = b, s in {0}^n_eq x R+^n_ineq, for the sparse LP at the expanded point.
    s = sparse_lp.b - sparse_lp.A @ expanded.x
    assert np.abs(s[: sparse_lp.n_eq]).max() <= 1e-6
    assert s[sparse_lp.n_eq:].min() >= -1e-6
    assert expanded.objective == pytest.approx(sparse_lp.c @ expanded.x, rel=1e-12, abs=1e-12)


def test_states_are_eliminated(iterates):
    """The condensed LP has no equality rows and no state columns; its state rows are dense."""
    ilp, trajectories = iterates
    sparse_lp, _, condensed, _, _ = _both(ilp, trajectories["quintic"], 0.25)
    L = ilp.layout
    assert condensed.lp.n_eq == 0
    assert condensed.lp.shape[1] == L.size - (L.m + 1) * L.nx
    assert condensed.lp.nnz > sparse_lp.nnz
    # Causality (eq 20): the state at knot k depends on no input of a later interval.
    # Rows: knots 1..m; columns: the virtual control of intervals 0..m-1.
    nu = condensed.T[:, L.tau_knots * L.n + 1:].reshape(L.m, L.nx, L.m, L.nx).transpose(0, 2, 1, 3)
    k, j = np.meshgrid(np.arange(L.m), np.arange(L.m), indexing="ij")
    assert np.all(nu[k < j] == 0)
    assert np.all(np.abs(nu[k >= j]).max(axis=(1, 2)) > 0)


def test_ilp_condensed_matches_sparse():
    """The ILP on the feasible task ends with the same payload whichever LP formulation it solves."""
    problem = _problem("trapezoidal", knots=25)
    guess = quintic_guess(problem).trajectory
    sparse = ILP(problem).run(guess, log=None)
    condensed = ILP(problem, formulation="condensed").run(guess, log=None)
    assert sparse.converged and condensed.converged
    assert condensed.trajectory.mass == pytest.approx(sparse.trajectory.mass, rel=1e-6)
