"""LatencyCompensator: the MPC state predicted over the plan latency with committed plans.

Committed plans here move at constant rates (momentum, base position, joints), so the
expected increment over any stretch is rate × duration, whatever the interpolation;
momentum-velocity consistency is checked against pinocchio's centroidal map.
"""

import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.loop.latency_compensation import (
    KEEP,
    CommittedPlan,
    LatencyCompensator,
    LatencyEstimate,
    constant_velocity,
)
from nao_locomotion.model import load_robot_model

DT, N = 0.02, 10


@pytest.fixture(scope="module")
def robot():
    return load_robot_model()


def _plan(robot, arrival, t0, h_rate, x_rate, joint_rate):
    """A plan from the standing pose whose h, base x and joints change at constant rates."""
    times = DT * np.arange(N + 1)
    q = np.tile(robot.nominal_configuration(), (N + 1, 1))
    q[:, 0] += x_rate * times
    q[:, 7:] += joint_rate * times[:, None]
    h = np.asarray(h_rate) * times[:, None]
    v_j = np.full((N, robot.nv - 6), joint_rate)
    return CommittedPlan(arrival, t0, DT, q, h, v_j)


def _measured(robot):
    q = robot.nominal_configuration()
    q[0] += 0.3
    h = np.array([0.5, -0.1, 0.05, 0.01, 0.02, -0.01])
    return np.r_[h, q]


def _centroidal_momentum(robot, q, v):
    return pin.computeCentroidalMap(robot.model, robot.model.createData(), q) @ v


def test_without_a_plan_the_measured_state_holds(robot):
    comp = LatencyCompensator(robot.model)
    x0 = _measured(robot)
    q, v = comp.predict(x0, 1.0, 0.04)
    np.testing.assert_allclose(q, x0[6:], atol=1e-12)
    np.testing.assert_allclose(_centroidal_momentum(robot, q, v), x0[:6], atol=1e-9)


def test_prediction_adds_the_committed_plans_increments(robot):
    t, latency = 1.0, 0.04
    rate_a = (np.array([1.0, 0.0, -2.0, 0.0, 0.1, 0.0]), 0.2, 0.5)
    rate_b = (np.array([-3.0, 1.0, 0.0, 0.2, 0.0, 0.0]), -0.1, -1.0)
    comp = LatencyCompensator(robot.model)
    # Superseded before t, in force from t - 0.02, arriving halfway through the latency.
    comp.commit(_plan(robot, t - 0.06, t - 0.1, *rate_b), t - 0.06)
    comp.commit(_plan(robot, t - 0.02, t - 0.06, *rate_a), t - 0.02)
    comp.commit(_plan(robot, t + 0.02, t - 0.02, *rate_b), t + 0.02)
    x0 = _measured(robot)
    q, v = comp.predict(x0, t, latency)
    half = latency / 2
    np.testing.assert_allclose(_centroidal_momentum(robot, q, v),
                               x0[:6] + half * (rate_a[0] + rate_b[0]), atol=1e-9)
    assert q[0] == pytest.approx(x0[6] + half * (rate_a[1] + rate_b[1]), abs=1e-12)
    np.testing.assert_allclose(q[7:], x0[13:] + half * (rate_a[2] + rate_b[2]), atol=1e-12)
    np.testing.assert_allclose(q[3:7], x0[9:13], atol=1e-12)
    np.testing.assert_allclose(v[6:], rate_b[2])


def test_committed_plans_are_forgotten_without_predictions(robot):
    """Without compensation nothing predicts: the plans kept stay bounded (they grew by
    one per tick, ~9 kB, for ever), and a prediction still uses the newest."""
    comp = LatencyCompensator(robot.model)
    rate = (np.zeros(6), 0.1, 0.0)
    for k in range(500):
        comp.commit(_plan(robot, DT * k, DT * k, *rate), DT * k)
    assert comp.plans_kept <= KEEP / DT + 2
    t = DT * 499
    x0 = _measured(robot)
    q, _ = comp.predict(x0, t, 0.01)
    assert q[0] == pytest.approx(x0[6] + 0.1 * 0.01, abs=1e-12)


def test_plan_offset_from_the_measurement_cancels(robot):
    """Only the plan's motion counts, not where it thought the robot was."""
    t = 2.0
    plan = _plan(robot, t - 0.01, t - 0.03, np.zeros(6), 0.0, 0.0)
    shifted = CommittedPlan(plan.arrival, plan.t0, DT, plan.q + np.r_[0.05, 0.02, 0.0,
                            np.zeros(robot.nq - 3)], plan.momentum + 1.0,
                            plan.joint_velocities)
    comp = LatencyCompensator(robot.model)
    comp.commit(shifted, shifted.arrival)
    x0 = _measured(robot)
    q, v = comp.predict(x0, t, 0.02)
    np.testing.assert_allclose(q, x0[6:], atol=1e-12)
    np.testing.assert_allclose(_centroidal_momentum(robot, q, v), x0[:6], atol=1e-9)


def test_constant_velocity_moves_the_base_only_by_its_velocity(robot):
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    v[0] = 0.25
    q1, v1 = constant_velocity(robot.model, q, v, 0.04)
    assert q1[0] - q[0] == pytest.approx(0.01)
    np.testing.assert_allclose(q1[1:], q[1:], atol=1e-12)
    np.testing.assert_array_equal(v1, v)


def test_latency_estimate_is_a_capped_upper_quantile_of_recent_lags():
    est = LatencyEstimate(window=4, quantile=0.75, max_latency=0.1)
    assert est.value == 0.0
    for lag in (0.5, 0.01, float("nan"), -1.0, 0.02, 0.03):
        est.update(lag)
    # Kept: 0.1 (capped), 0.01, 0.02, 0.03; the 75 % quantile of those.
    assert est.value == pytest.approx(np.quantile([0.1, 0.01, 0.02, 0.03], 0.75))
    for lag in (0.04, 0.04, 0.04, 0.04):
        est.update(lag)
    assert est.value == pytest.approx(0.04)


def test_latency_estimate_with_a_resolution_holds_until_the_quantile_moves_past_it():
    est = LatencyEstimate(window=3, quantile=1.0, max_latency=0.1, resolution=0.002)
    est.update(0.0131)
    assert est.value == pytest.approx(0.014)   # rounded up
    for lag in (0.0149, 0.0155, 0.0121):        # within 2 ms of 0.014: held
        est.update(lag)
        assert est.value == pytest.approx(0.014)
    est.update(0.0171)                          # quantile 0.0171: moved 3.1 ms
    assert est.value == pytest.approx(0.018)
    for lag in (0.2, 0.2, 0.2):
        est.update(lag)
    assert est.value == pytest.approx(0.1)     # capped
