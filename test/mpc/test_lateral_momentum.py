"""The linear momentum cost in the reference heading frame: forward and vertical at
``w_linear_momentum``, sideways at ``w_lateral_momentum`` (docs/walking.md, "Faster walking
on nao")."""

import casadi as ca
import numpy as np
import pytest

from nao_locomotion.model import load_robot_model
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_locomotion.mpc.ocp import N_PARAM, P_VEL, P_YAW

W_FORWARD, W_SIDE, SPEED = 10.0, 3.0, 0.15


@pytest.fixture(scope="module")
def ocp():
    config = MpcConfig(horizon_nodes=5, w_linear_momentum=W_FORWARD,
                       w_lateral_momentum=W_SIDE)
    return CentroidalMPC(config, load_robot_model()).ocp


def velocity_cost(ocp, velocity, yaw):
    """State cost of a standing robot at rest asked for ``velocity`` (3,) (m/s, world) at
    heading ``yaw`` (rad), minus the same cost asked for none."""
    x = np.r_[np.zeros(6), ocp.q_nominal]

    def cost(v):
        p = np.zeros(N_PARAM)
        p[P_VEL] = v
        p[P_YAW] = yaw
        return float(ca.sumsqr(ocp.state_residual(ca.DM(x), ca.DM(p))))

    return cost(np.asarray(velocity, dtype=float)) - cost(np.zeros(3))


@pytest.mark.parametrize("yaw", [0.0, np.pi / 2, 2.5])
def test_forward_and_sideways_are_weighted_in_the_heading_frame(ocp, yaw):
    heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    side = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
    momentum = ocp.mass * SPEED
    assert velocity_cost(ocp, SPEED * heading, yaw) == pytest.approx(W_FORWARD * momentum ** 2)
    assert velocity_cost(ocp, SPEED * side, yaw) == pytest.approx(W_SIDE * momentum ** 2)
    assert velocity_cost(ocp, [0.0, 0.0, SPEED], yaw) == pytest.approx(
        W_FORWARD * momentum ** 2)
