"""Leg kinematics against pinocchio on the floating-base model and finite differences."""

import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.estimation import LegKinematics, MissingJointsError
from nao_locomotion.model import MOTOR_JOINTS, SOLE_FRAMES, load_robot_model


@pytest.fixture(scope="module")
def robot():
    return load_robot_model()


def random_motor_angles(robot, rng):
    q = robot.nominal_configuration()
    angles = {j: q[robot.q_index[j]] + rng.uniform(-0.2, 0.2) for j in MOTOR_JOINTS}
    return np.array([angles[j] for j in MOTOR_JOINTS])


def test_soles_match_floating_base_forward_kinematics(robot):
    rng = np.random.default_rng(3)
    kin = LegKinematics(robot)
    data = robot.model.createData()
    for _ in range(5):
        motor = random_motor_angles(robot, rng)
        q = pin.neutral(robot.model)
        q[:3] = rng.normal(0.0, 0.3, 3)
        q[3:7] = pin.Quaternion(pin.exp3(rng.normal(0.0, 0.3, 3))).coeffs()
        for name, value in robot.expand_motor(dict(zip(MOTOR_JOINTS, motor, strict=True))
                                              ).items():
            q[robot.q_index[name]] = value
        pin.framesForwardKinematics(robot.model, data, q)
        R = data.oMf[robot.frame_id("torso")].rotation
        expected = [R.T @ (data.oMf[robot.frame_id(f)].translation - q[:3])
                    for f in SOLE_FRAMES]
        # Shuffled names: the kinematics must go by name, not by order.
        order = rng.permutation(len(MOTOR_JOINTS))
        pos, _ = kin.soles([MOTOR_JOINTS[i] for i in order], motor[order])
        np.testing.assert_allclose(pos, expected, atol=1e-12)


def test_sole_velocities_match_finite_differences(robot):
    rng = np.random.default_rng(4)
    kin = LegKinematics(robot)
    q0 = random_motor_angles(robot, rng)
    qd = rng.normal(0.0, 1.0, q0.size)
    h = 1e-6
    _, vel = kin.soles(MOTOR_JOINTS, q0, qd)
    plus, _ = kin.soles(MOTOR_JOINTS, q0 + h * qd)
    minus, _ = kin.soles(MOTOR_JOINTS, q0 - h * qd)
    np.testing.assert_allclose(vel, (plus - minus) / (2 * h), atol=1e-7)


def test_missing_leg_joint_is_reported(robot):
    kin = LegKinematics(robot)
    names = [j for j in MOTOR_JOINTS if j != "RKneePitch"]
    with pytest.raises(MissingJointsError, match="RKneePitch"):
        kin.soles(names, np.zeros(len(names)))
