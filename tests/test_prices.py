"""The merit's defect prices: a defect row's multiplier is what a unit of defect there is worth."""

import numpy as np
import pytest
from dataclasses import replace

from dlcc.optimize import make_method
from dlcc.optimize.lp import solve_lp
from dlcc.optimize.prices import PRICE_FACTOR, PRICE_FLOOR, DefectPrices
from dlcc.problem import initial_guess, resolve
from dlcc.robot import load_robot
from dlcc.task import load_task

from conftest import PUMA, TASKS


@pytest.fixture(scope="module")
def step_lp():
    """The paper's LP of the first iteration on the dynamics-limited PUMA task (10 knots)."""
    task = load_task(TASKS / "puma_dynamics.yaml")
    task.knots = 10
    problem = resolve(load_robot(PUMA, task), task)
    method = make_method(problem, "ilp")
    traj = initial_guess(problem).trajectory
    traj = replace(traj, tau=traj.tau[: method.layout.tau_knots])
    lin = method.transcription.linearize(traj)
    program, _ = method.subproblem(traj, lin, method.bounds(traj), 0.25)
    return method, program


def test_defect_multipliers_are_the_payload_sensitivities(step_lp):
    """Each defect row's multiplier equals the LP optimum's derivative with respect to that row's
    right-hand side (central differences): -dv/db = z, the payload a unit of defect there buys."""
    method, program = step_lp
    sol = solve_lp(program)
    assert sol.ok and program.defect_rows.stop - program.defect_rows.start == method.m * method.layout.nx
    z = sol.duals[program.defect_rows]
    cap = method.defect_weight  # a row whose virtual control is active is worth its price
    rows = [i for i in np.argsort(-np.abs(z)) if 1e-3 < abs(z[i]) < 0.9 * cap][:6]
    assert len(rows) >= 3
    eps = 1e-4  # the LP is linear in b on its optimal basis; its value is solved to 1e-10
    for i in rows:
        b_plus, b_minus = program.b.copy(), program.b.copy()
        b_plus[program.defect_rows.start + i] += eps
        b_minus[program.defect_rows.start + i] -= eps
        up = solve_lp(replace(program, b=b_plus), tol=1e-10).objective
        down = solve_lp(replace(program, b=b_minus), tol=1e-10).objective
        assert -(up - down) / (2 * eps) == pytest.approx(z[i], rel=1e-3, abs=1e-5)


def test_prices_follow_the_multipliers_between_floor_and_full():
    full = np.array([100.0, 10.0])
    prices = DefectPrices(full, 3)
    d = np.array([[1e-3, 2e-3], [0.0, 1e-3], [1e-3, 0.0]])
    assert prices.cost(d) == pytest.approx(100 * 2e-3 + 10 * 3e-3)
    lam = np.array([[3.0, 20.0], [0.0, -1.0], [-40.0, 0.0]])
    prices.update(lam)
    expected = np.clip(PRICE_FACTOR * np.abs(lam), PRICE_FLOOR * full, full)
    assert np.allclose(prices.by_multiplier, expected)
    assert prices.by_multiplier[0, 1] == 10.0 and prices.by_multiplier[1, 0] == PRICE_FLOOR * 100.0
    assert prices.cost(d) == pytest.approx(float((np.abs(d) * expected).sum()))
    prices.reset(full)
    assert prices.by_multiplier is None and prices.cost(d) == pytest.approx(100 * 2e-3 + 10 * 3e-3)
