"""The MPC's state from the estimate and the joint encoders: x = [A(q) v, q] needs q, v."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from nao_locomotion.model.robot_model import RobotModel


def mpc_observation(robot: RobotModel, position: np.ndarray, orientation_xyzw: np.ndarray,
                    linear_velocity_torso: np.ndarray, angular_velocity_torso: np.ndarray,
                    joint_positions: Mapping[str, float],
                    joint_velocities: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Full-model configuration q (nq,) and velocity v (nv,) of pinocchio's free flyer.

    Args:
        position: torso position in world (m). orientation_xyzw: torso in world.
        linear_velocity_torso, angular_velocity_torso: torso twist in torso axes (m/s,
            rad/s), which is pinocchio's free-flyer velocity.
        joint_positions, joint_velocities: motor joints by name (rad, rad/s); a mimic
            joint (RHipYawPitch) takes its motor's values. Joints missing from the maps
            keep the nominal standing angle and zero velocity.
    """
    q = robot.nominal_configuration()
    v = np.zeros(robot.nv)
    quat = np.asarray(orientation_xyzw, dtype=float)
    q[0:3] = position
    q[3:7] = quat / np.linalg.norm(quat)
    v[0:3] = linear_velocity_torso
    v[3:6] = angular_velocity_torso
    positions = robot.expand_motor(dict(joint_positions))
    velocities = robot.expand_motor(dict(joint_velocities))
    for name in robot.joint_names:
        if name in positions:
            q[robot.q_index[name]] = positions[name]
        if name in velocities:
            v[robot.v_index[name]] = velocities[name]
    return q, v
