"""The linear momentum cost in the reference heading frame: forward and vertical at
``w_linear_momentum``, sideways at the weight the references set from the command —
``w_lateral_momentum`` walking sideways, ``w_linear_momentum`` without v_y (docs/walking.md,
"Faster walking on nao")."""

import casadi as ca
import numpy as np
import pytest
from schedules import references_at_rest

from nao_locomotion.model import load_robot_model
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_locomotion.mpc.ocp import N_PARAM, P_SIDE_W, P_VEL, P_YAW

W_FORWARD, W_SIDE, SPEED = 10.0, 2.0, 0.15


@pytest.fixture(scope="module")
def mpc():
    config = MpcConfig(horizon_nodes=5, w_linear_momentum=W_FORWARD,
                       w_lateral_momentum=W_SIDE, lateral_momentum_speed=0.05)
    return CentroidalMPC(config, load_robot_model())


def velocity_cost(ocp, velocity, yaw, side_weight):
    """State cost of a standing robot at rest asked for ``velocity`` (3,) (m/s, world) at
    heading ``yaw`` (rad) with sideways weight ``side_weight``, minus the same cost asked
    for none."""
    x = np.r_[np.zeros(6), ocp.q_nominal]

    def cost(v):
        p = np.zeros(N_PARAM)
        p[P_VEL], p[P_YAW], p[P_SIDE_W] = v, yaw, np.sqrt(side_weight)
        return float(ca.sumsqr(ocp.state_residual(ca.DM(x), ca.DM(p))))

    return cost(np.asarray(velocity, dtype=float)) - cost(np.zeros(3))


@pytest.mark.parametrize("yaw", [0.0, np.pi / 2, 2.5])
def test_forward_and_sideways_are_weighted_in_the_heading_frame(mpc, yaw):
    heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    side = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
    momentum = mpc.ocp.mass * SPEED
    cost = lambda v: velocity_cost(mpc.ocp, v, yaw, W_SIDE)  # noqa: E731
    assert cost(SPEED * heading) == pytest.approx(W_FORWARD * momentum ** 2)
    assert cost(SPEED * side) == pytest.approx(W_SIDE * momentum ** 2)
    assert cost([0.0, 0.0, SPEED]) == pytest.approx(W_FORWARD * momentum ** 2)


@pytest.mark.parametrize(("command", "weight"), [
    ((0.0, 0.0, 0.0), W_FORWARD), ((0.3, 0.0, 0.5), W_FORWARD), ((0.0, SPEED, 0.0), W_SIDE),
    ((0.2, -0.05, 0.0), W_SIDE), ((0.0, 0.025, 0.0), (W_FORWARD + W_SIDE) / 2)])
def test_the_sideways_weight_follows_the_lateral_command(mpc, command, weight):
    p = references_at_rest(mpc, command)
    np.testing.assert_allclose(p[:, P_SIDE_W] ** 2, weight)
