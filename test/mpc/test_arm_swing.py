"""The arms' joint velocity weight: ``w_arm_velocity`` at rest, ``w_arm_velocity_walking``
from a commanded |vx| of ``arm_swing_speed`` (docs/walking.md, "Arm swing"), applied to
the joints in ``joints`` that are not leg joints; the legs keep ``w_joint_velocity``."""

import casadi as ca
import numpy as np
import pytest
from schedules import references_at_rest

from nao_locomotion.model import LEG_JOINTS, load_robot_model
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_locomotion.mpc.config import MPC_JOINTS
from nao_locomotion.mpc.ocp import N_PARAM, P_ARM_W

W_LEG, W_REST, W_WALK, SWING_SPEED = 0.02, 1.0, 0.01, 0.2


@pytest.fixture(scope="module")
def mpc():
    config = MpcConfig(horizon_nodes=5, w_joint_velocity=W_LEG, w_arm_velocity=W_REST,
                       w_arm_velocity_walking=W_WALK, arm_swing_speed=SWING_SPEED)
    return CentroidalMPC(config, load_robot_model())


def test_the_default_mpc_moves_the_legs_and_the_shoulder_pitches():
    assert MpcConfig().joints == MPC_JOINTS
    assert set(MPC_JOINTS) - set(LEG_JOINTS) == {"LShoulderPitch", "RShoulderPitch"}


@pytest.mark.parametrize(("command", "weight"), [
    ((0.0, 0.0, 0.0), W_REST), ((0.0, 0.0, 1.0), W_REST), ((0.0, 0.15, 0.0), W_REST),
    ((0.35, 0.0, 0.0), W_WALK), ((-0.2, 0.0, 0.5), W_WALK),
    ((0.1, 0.0, 0.0), (W_REST + W_WALK) / 2)])
def test_the_arm_weight_follows_the_forward_command(mpc, command, weight):
    p = references_at_rest(mpc, command)
    np.testing.assert_allclose(p[:, P_ARM_W] ** 2, weight)


def test_the_stage_cost_weighs_arm_and_leg_speeds_apart(mpc):
    """The stage cost's growth from a joint speed alone is w v² with the arm weight the
    stage parameter says for the shoulders and w_joint_velocity for a leg joint."""
    ocp = mpc.ocp
    x = np.r_[np.zeros(6), ocp.q_nominal]
    p = np.zeros(N_PARAM)
    p[P_ARM_W] = np.sqrt(0.3)

    def cost(joint, speed):
        u = np.zeros(ocp.nu)
        u[ocp.joint_names.index(joint)] = speed
        return float(ca.sumsqr(ocp.stage_residual(ca.DM(x), ca.DM(u), ca.DM(p))))

    for joint, weight in (("LShoulderPitch", 0.3), ("RShoulderPitch", 0.3),
                          ("LKneePitch", W_LEG), ("RHipRoll", W_LEG)):
        assert cost(joint, 2.0) - cost(joint, 0.0) == pytest.approx(weight * 4.0)
