"""The gait scheduler's balance observation from the estimate and the joint encoders.

The recovery-step trigger (:mod:`nao_locomotion.gait.capture_step`) needs the CoM, its
velocity and the sole corners in the estimate's world frame; they are pinocchio's
centre of mass and frame placements of the full model at the estimated base pose and
twist and the measured joints. The in-process loop and the ``gait_scheduler`` node both
build it here.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from nao_locomotion.gait.capture_step import BalanceObservation
from nao_locomotion.loop.mpc_observation import mpc_observation
from nao_locomotion.model import CORNER_FRAMES, SOLE_FRAMES
from nao_locomotion.model.robot_model import RobotModel
from nao_locomotion.mpc.ocp import yaw_of


class BalanceKinematics:
    """CoM, CoM velocity and sole corners (world) of an estimated state."""

    def __init__(self, robot: RobotModel):
        self.robot = robot
        self._data = robot.model.createData()
        self._corners = [[robot.frame_id(c) for c in CORNER_FRAMES[sole]]
                         for sole in SOLE_FRAMES]

    def observe(self, position: np.ndarray, orientation_xyzw: np.ndarray,
                linear_velocity_torso: np.ndarray, angular_velocity_torso: np.ndarray,
                joint_positions: Mapping[str, float],
                joint_velocities: Mapping[str, float]) -> BalanceObservation:
        """The balance observation of a torso pose (world, m) and twist (torso axes, m/s,
        rad/s) and the motor joints by name (rad, rad/s)."""
        q, v = mpc_observation(self.robot, position, orientation_xyzw, linear_velocity_torso,
                               angular_velocity_torso, joint_positions, joint_velocities)
        model, data = self.robot.model, self._data
        pin.centerOfMass(model, data, q, v)
        pin.updateFramePlacements(model, data)
        corners = np.array([[data.oMf[f].translation[:2] for f in sole]
                            for sole in self._corners])
        return BalanceObservation(data.com[0].copy(), data.vcom[0].copy(), corners,
                                  yaw_of(np.asarray(orientation_xyzw, dtype=float)))
