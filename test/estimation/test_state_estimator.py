"""The estimator against a scripted kinematic walk (pinocchio IK, analytic base motion)."""

import dataclasses

import numpy as np
import pytest
from scripted_walk import make_heel_lift, make_walk

from nao_locomotion.estimation import EstimatorParams, StateEstimator, rotation_from_quaternion
from nao_locomotion.model import MOTOR_JOINTS, load_robot_model

NOISE = {"joint_noise": 5e-4, "velocity_noise": 0.05, "gyro_noise": 0.01,
         "accel_noise": 0.1, "force_noise": 1.0}


@pytest.fixture(scope="module")
def robot():
    return load_robot_model()


@pytest.fixture(scope="module")
def walk():
    return make_walk(duration=5.0, speed=0.1)


def run(estimator, walk, rng=None, noise=None, start=0, stop=None):
    states = []
    for k in range(start, walk.t.size if stop is None else stop):
        obs = walk.observation(k, rng, **(noise or {}))
        states.append(estimator.step(obs, float(walk.t[k])))
    return states


def velocity_rmse(states, walk, start=0):
    v = np.array([s.linear_velocity_world for s in states])
    return np.sqrt(np.mean((v - walk.base_velocity[start:start + len(v)]) ** 2, axis=0))


def test_noise_free_walk_is_tracked_exactly(robot, walk):
    est = StateEstimator(robot=robot)
    states = run(est, walk)
    assert all(s.valid for s in states)
    pos = np.array([s.position for s in states])
    assert np.max(np.abs(pos - walk.base_position)) < 2e-4
    assert np.all(velocity_rmse(states, walk) < 1e-3)
    np.testing.assert_array_equal([s.contact for s in states], walk.stance)
    # Stance soles are where the script put them.
    last = states[-1]
    np.testing.assert_allclose(last.soles_world[last.contact], walk.soles[-1][last.contact],
                               atol=1e-3)


def test_noisy_walk_velocity_rmse_and_drift(robot, walk):
    est = StateEstimator(robot=robot)
    states = run(est, walk, np.random.default_rng(11), NOISE)
    rmse = velocity_rmse(states, walk)
    assert np.all(rmse[:2] < 0.03) and rmse[2] < 0.01, rmse
    pos = np.array([s.position for s in states])
    distance = np.linalg.norm(walk.base_position[-1, :2] - walk.base_position[0, :2])
    drift = np.linalg.norm(pos[-1, :2] - walk.base_position[-1, :2])
    assert distance > 0.35 and drift < 0.02 * distance, (drift, distance)
    assert np.max(np.abs(pos[:, 2] - walk.base_position[:, 2])) < 5e-3
    agree = np.mean(np.array([s.contact for s in states]) == walk.stance)
    assert agree > 0.99


def test_orientation_and_twists_in_torso_axes(robot, walk):
    est = StateEstimator(robot=robot)
    states = run(est, walk, stop=1500)
    k = 1400
    s = states[k]
    R = walk.base_rotation[k]
    np.testing.assert_allclose(rotation_from_quaternion(s.orientation), R, atol=1e-9)
    np.testing.assert_allclose(s.linear_velocity_torso, R.T @ s.linear_velocity_world,
                               atol=1e-12)
    np.testing.assert_allclose(s.angular_velocity_torso, walk.omega_torso[k], atol=1e-9)
    np.testing.assert_allclose(s.velocity_covariance_torso,
                               R.T @ s.velocity_covariance_world @ R, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(s.position_covariance) > 0)


def test_initial_position_puts_the_feet_midpoint_at_the_parameter(robot, walk):
    est = StateEstimator(EstimatorParams(initial_feet_center=(1.0, -2.0)),
                         robot)
    s = run(est, walk, stop=1)[0]
    mid = 0.5 * (walk.soles[0, 0] + walk.soles[0, 1])
    np.testing.assert_allclose(s.position, walk.base_position[0] - mid + [1.0, -2.0, 0.0],
                               atol=1e-9)


def test_bad_samples_are_refused_and_leave_the_estimate_intact(robot, walk):
    est = StateEstimator(robot=robot)
    run(est, walk, stop=100)
    good = walk.observation(100)
    bad = [
        (good.__class__(**{**good.__dict__, "imu_linear_acceleration":
                           np.array([np.nan, 0, 9.81])}), "non-finite accelerometer"),
        (good.__class__(**{**good.__dict__, "imu_orientation": np.zeros(4)}), "norm"),
        (good.__class__(**{**good.__dict__, "joint_names": MOTOR_JOINTS[:-8],
                           "joint_positions": good.joint_positions[:-8],
                           "joint_velocities": good.joint_velocities[:-8]}), "lacks"),
    ]
    for obs, reason in bad:
        s = est.step(obs, float(walk.t[100]))
        assert not s.valid and reason in s.reason
    assert "repeats" in est.step(walk.observation(99), float(walk.t[99])).reason
    states = run(est, walk, start=100, stop=400)
    assert all(s.valid for s in states)
    assert np.all(velocity_rmse(states, walk, start=100) < 1e-3)


def test_clock_going_back_or_a_gap_restarts_the_filter(robot, walk):
    """A restart re-initialises at the feet midpoint, whatever the filter had drifted to."""
    est = StateEstimator(robot=robot)

    def restart_position(k):
        stance = walk.stance[k]
        mid = walk.soles[k][stance].mean(axis=0)
        return walk.base_position[k] - [mid[0], mid[1], 0.0]

    run(est, walk, stop=1000)
    s = est.step(walk.observation(1000), float(walk.t[1000]) + 1.0)   # 1 s gap
    assert s.valid
    np.testing.assert_allclose(s.position, restart_position(1000), atol=2e-3)
    s = est.step(walk.observation(10), float(walk.t[10]))             # clock reset
    assert s.valid
    np.testing.assert_allclose(s.position, restart_position(10), atol=2e-3)


def test_a_sole_rolling_on_its_toe_is_not_read_as_base_motion(robot):
    """With the centre of pressure at the toe line, the rolling sole's toe is the static
    point; taking the sole origin instead would read the heel rise as base motion."""
    lift, toe_x = make_heel_lift(angle=0.2)
    errors = {}
    for with_cop in (True, False):
        est = StateEstimator(robot=robot)
        states = []
        for k in range(lift.t.size):
            obs = lift.observation(k)
            if with_cop:
                torque = np.array([[0.0, -toe_x * lift.forces[k, 0]], [0.0, 0.0]])
                obs = dataclasses.replace(obs, sole_torque=torque)
            states.append(est.step(obs, float(lift.t[k])))
        pos = np.array([s.position for s in states])
        errors[with_cop] = (velocity_rmse(states, lift),
                            np.max(np.abs(pos[:, 2] - lift.base_position[:, 2])))
    rmse, height_error = errors[True]
    assert np.all(rmse < 3e-3) and height_error < 2e-3, errors[True]
    assert errors[False][0][2] > 5 * rmse[2] and errors[False][1] > 0.01


def test_a_jump_of_the_stance_kinematics_restarts_the_filter(robot, walk):
    """The robot put back to its standing pose mid-walk (as the simulator's reset does)."""
    rel = walk.soles - walk.base_position[:, None, :]
    moved = np.where(walk.stance, np.linalg.norm(rel - rel[0], axis=2), np.inf).min(axis=1)
    k_reset = int(np.argmax(np.where(np.arange(walk.t.size) > 500, moved, 0.0)))
    assert moved[k_reset] > 0.03      # the stance sole is far from its standing place
    # The scripted walk is slow (its soles move 4 cm at most): a tighter threshold.
    est = StateEstimator(EstimatorParams(max_kinematic_jump=0.02), robot)
    states = run(est, walk, stop=k_reset + 1)
    assert not any(s.restarted for s in states[1:]) and states[0].restarted
    t = float(walk.t[k_reset])
    s = est.step(walk.observation(0), t + 0.002)
    assert s.restarted
    np.testing.assert_allclose(s.position, walk.base_position[0], atol=2e-3)
    for k in range(1, 50):   # and it tracks the standing robot from there
        s = est.step(walk.observation(0), t + 0.002 * (k + 1))
        assert not s.restarted
    assert np.linalg.norm(s.linear_velocity_world) < 1e-3


def test_gyro_yaw_reports_its_drift_bound_in_the_orientation_covariance(robot, walk):
    """With yaw integrated from the gyro, the yaw variance is the integrator's bound, not
    the IMU's (an IMU without yaw says pi^2); roll and pitch stay the IMU's."""
    imu_cov = np.diag([1e-6, 2e-6, np.pi**2])
    est = StateEstimator(EstimatorParams(yaw_source="gyro", gyro_bias_std=0.001), robot)
    for k in range(400):  # 0.8 s
        obs = dataclasses.replace(walk.observation(k), orientation_covariance=imu_cov)
        state = est.step(obs, float(walk.t[k]))
    assert state.yaw_std > 0.001 * (walk.t[399] - walk.t[0]) * 0.99
    np.testing.assert_allclose(state.orientation_covariance,
                               np.diag([1e-6, 2e-6, state.yaw_std**2]))
    imu = StateEstimator(EstimatorParams(yaw_source="imu"), robot).step(
        dataclasses.replace(walk.observation(0), orientation_covariance=imu_cov), 0.0)
    np.testing.assert_array_equal(imu.orientation_covariance, imu_cov)


def test_auto_yaw_source_integrates_only_when_the_imu_gives_its_yaw_as_unknown(robot, walk):
    """The torso walks straight (heading 0, as the IMU says) while the gyro reads a yaw
    rate bias of 0.1 rad/s: auto keeps the IMU's heading when its yaw variance is small,
    and integrates the gyro (0.08 rad after 0.8 s) when the variance is pi^2 (no yaw)."""
    def final(cov, source="auto"):
        est = StateEstimator(EstimatorParams(yaw_source=source), robot)
        for k in range(401):  # 0.8 s
            obs = walk.observation(k)
            gyro = np.asarray(obs.imu_angular_velocity) + np.array([0.0, 0.0, 0.1])
            state = est.step(dataclasses.replace(obs, imu_angular_velocity=gyro,
                                                 orientation_covariance=cov), float(walk.t[k]))
        return state

    def heading(state):
        R = rotation_from_quaternion(state.orientation)
        return np.arctan2(R[1, 0], R[0, 0])

    known, unknown = np.diag([1e-6, 1e-6, 1e-6]), np.diag([1e-6, 1e-6, np.pi**2])
    auto_known, auto_unknown = final(known), final(unknown)
    assert abs(heading(auto_known)) < 0.005
    assert auto_known.yaw_std == 0.0
    np.testing.assert_array_equal(auto_known.orientation, final(known, "imu").orientation)
    assert heading(auto_unknown) == pytest.approx(0.08, abs=0.005)
    np.testing.assert_array_equal(auto_unknown.orientation,
                                  final(unknown, "gyro").orientation)
    assert auto_unknown.yaw_std > 0.0
    # No covariance: nothing says the yaw is unknown.
    assert abs(heading(final(None))) < 0.005
