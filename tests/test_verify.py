"""Verification re-simulates a result with an accurate integrator and checks its torques."""

import copy

import pytest

from dlcc import solve
from dlcc.verify import verify

from conftest import MODELS, write_task
from test_closed_form import cart_task


@pytest.fixture(scope="module")
def cart(tmp_path_factory):
    """The bang-bang cart of test_closed_form (10 kg, 20 N, 1 m in 2 s: 10 kg payload)."""
    task = dict(cart_task(20.0, 1.0, 2.0, 100), transcription="trapezoidal")
    path = write_task(tmp_path_factory.mktemp("cart"), task)
    return solve(MODELS / "cart.urdf", path, log=None)


def test_trapezoidal_cart_resimulates_to_the_goal(cart):
    """The returned force profile (trapezoidal rule) drives the loaded cart to rest at the goal."""
    v = cart.verification
    assert cart.problem["transcription"] == "trapezoidal"
    assert v["max_position_error"] < 1e-3 and v["max_velocity_error"] < 1e-3
    assert v["torque_violation"]["percent_of_K1"] < 0.5
    assert v["interval_position_error"] < 1e-4  # only the switching interval errs, by about h^3 a'/12
    assert v["open_loop_growth"] == pytest.approx(1.0)  # a cart is not unstable


def test_overstated_payload_is_caught(cart):
    """The same forces moving 15 kg instead of 10 fall short by d*(1 - 20/25) = 0.2 m."""
    wrong = copy.deepcopy(cart)
    wrong.payload_kg = 15.0
    v = verify(wrong)
    assert abs(v["final_position_error"]["rail"]) == pytest.approx(0.2, rel=0.02)
    # The returned motion itself needs 25% more force than 20 N to move the heavier cart.
    assert v["interpolated_torque_violation"]["max"] > 0.2 * 20.0


def test_default_transcription_meets_the_paper_task(solved):
    """RK4 shooting on the feasible paper task: each interval's flow meets the next knot within a tenth
    of the verification's tolerances, the open-loop end (errors grow 2e5-fold) within 2 cm, the
    torque within 0.5% of K1."""
    import json

    from dlcc.verify import DRIFT_RATE_TOLERANCE, DRIFT_TOLERANCE

    r = json.loads((solved / "result.json").read_text())
    v = r["verification"]
    assert r["problem"]["transcription"] == "rk4"
    assert v["interval_position_drift"] < 0.1 * DRIFT_TOLERANCE
    assert v["interval_velocity_drift"] < 0.1 * DRIFT_RATE_TOLERANCE
    assert v["max_position_error"] < 2e-2 and v["payload_position_error_m"] < 2e-2
    assert v["torque_violation"]["percent_of_K1"] < 0.5


def test_exit_zero_only_for_a_verified_result(solved):
    """The feasible paper task verifies (verified, no failed check); dlcc verify exits 0 on it."""
    import json

    from dlcc.cli import main

    r = json.loads((solved / "result.json").read_text())
    assert r["verified"] is True and r["failed_checks"] == [] and r["status"] == "converged"
    assert main(["verify", str(solved)]) == 0


def test_a_result_that_does_not_verify_exits_one(tmp_path):
    """Explicit Euler on the paper task at 25 knots converges, but the torques it returns do not
    produce its own knots (each interval's flow misses the next knot): with the knot cap at 25 (no
    refinement), exit 1, the check named."""
    from dlcc.cli import main

    from conftest import PUMA, TASKS

    code = main(["solve", str(PUMA), str(TASKS / "puma_shoulder_origin.yaml"), "--transcription", "euler",
                 "--knots", "25", "--max-knots", "25", "--out", str(tmp_path), "--quiet", "--no-plots", "--no-html"])
    import json

    r = json.loads((tmp_path / "result.json").read_text())
    assert code == 1 and r["converged"] and r["status"] == "not_verified" and r["verified"] is False
    assert any(c.startswith("dynamics:") for c in r["failed_checks"])
    assert r["verification"]["interval_position_error"] > 1e-3
    assert main(["verify", str(tmp_path)]) == 1


def test_dlcc_verify_exits_one_on_an_overstated_payload(cart, tmp_path):
    """A saved cart result whose payload was raised from 10 to 15 kg fails dlcc verify (exit 1)."""
    from dlcc.cli import main

    wrong = copy.deepcopy(cart)
    wrong.payload_kg = 15.0
    wrong.save(tmp_path)
    saved = (tmp_path / "result.json").read_bytes()
    assert main(["verify", str(tmp_path)]) == 1
    assert (tmp_path / "result.json").read_bytes() == saved  # reported, the result left as it was


def test_a_continuous_joint_turning_past_pi_verifies(tmp_path):
    """A swing of a continuous joint from 2.6 to 3.7 rad crosses pi: read wrapped into [-pi, pi], the
    verification took that for a 2 pi miss of the next knot ("dynamics: ... by 6.3 m or rad").
    The table holds the angle unwrapped, and the swing verifies."""
    from conftest import write_task

    model = tmp_path / "pendulum.urdf"
    model.write_text((MODELS / "pendulum.urdf").read_text().replace('type="revolute"', 'type="continuous"'))
    task = {"payload_frame": "tip", "time": 1.0, "knots": 12, "joints": {"planned": ["pivot"]},
            "start": {"joints": {"pivot": 2.6}}, "goal": {"joints": {"pivot": 3.7}}}
    r = solve(model, write_task(tmp_path, task), log=None, max_knots=12)
    assert r.trajectory["q_pivot"][0] == pytest.approx(2.6) and r.trajectory["q_pivot"][-1] == pytest.approx(3.7)
    assert r.verified and r.status == "converged", r.failed_checks
    assert r.verification["interval_position_drift"] < 1e-3


def test_an_open_loop_run_that_leaves_the_motion_is_not_followed_further(tmp_path):
    """The pendulum's swing from upright (0) to 1.2 rad with its torques zeroed: at rest upright and
    unforced, the pendulum stays there, so the open loop leaves the returned motion by the returned
    angle itself; it stops at the first knot beyond OPEN_LOOP_DEPARTURE, and the per-interval check,
    which is the verdict, still fails."""
    import numpy as np

    from dlcc.verify import OPEN_LOOP_DEPARTURE, failed_checks

    task = {"payload_frame": "tip", "time": 1.0, "knots": 20, "joints": {"planned": ["pivot"]},
            "start": {"joints": {"pivot": 0.0}}, "goal": {"joints": {"pivot": 1.2}}}
    result = solve(MODELS / "pendulum.urdf", write_task(tmp_path, task), log=None)
    assert result.verified
    unforced = copy.deepcopy(result)
    unforced.trajectory["tau_pivot"] = [0.0] * len(result.trajectory["tau_pivot"])
    v = verify(unforced)
    angle, t = np.asarray(result.trajectory["q_pivot"]), np.asarray(result.trajectory["time"])
    first = int(np.argmax(np.abs(angle) > OPEN_LOOP_DEPARTURE))
    assert v["open_loop_stopped_at_s"] == pytest.approx(t[first])
    assert v["max_position_error"] == pytest.approx(abs(angle[first]), rel=1e-6)
    assert any(c.startswith("dynamics:") for c in failed_checks(v))
    assert result.verification["open_loop_stopped_at_s"] is None


def test_a_joint_at_its_limit_by_round_off_holds_it():
    """The summary calls a limit held within LIMIT_TOLERANCE (a joint driven onto its limit ends 1e-15
    past it) and exceeded beyond, naming the joint either way."""
    from dlcc.verify import LIMIT_TOLERANCE, summary

    def line(past):
        v = {"torque_violation": {"max": 0.0, "percent_of_K1": 0.0, "joint": None, "time_s": None},
             "joint_limit_violation": {"max": past, "joint": "wrist", "time_s": 1.0}, "open_loop_growth": 1.0,
             "max_position_error": 0.0, "max_velocity_error": 0.0, "payload_position_error_m": 0.0,
             "interval_position_error": 0.0, "interval_velocity_error": 0.0,
             "interval_position_drift": 0.0, "interval_velocity_drift": 0.0}
        return summary(v).splitlines()[2]

    assert "joint limits hold (the wrist joint reaches its limit" in line(5.3e-15)
    assert "joint limits exceeded by 0.01 at the wrist joint" in line(0.01)
    assert line(0.0).endswith("joint limits hold") and 2 * LIMIT_TOLERANCE < 0.01
