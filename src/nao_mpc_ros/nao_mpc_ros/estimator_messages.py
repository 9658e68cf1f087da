"""Messages the ``state_estimator`` node publishes, one object each, refilled per sample.

``/state_estimate/odom`` (nav_msgs/Odometry): frame "odom", child "torso"; pose = torso
in odom; twist linear and angular in torso axes; covariances block-diagonal: pose
(position block from the filter, orientation block from the estimate, zeros when
unknown), twist (linear block in torso axes from the filter, angular block from the
gyro's, zeros when unknown). ``/state_estimate/contacts``: see
:mod:`nao_ros_common.contacts_msg`.

A fresh Odometry per estimate cost its nested constructors and a 36-element list check
per covariance; the refilled one writes floats into its fields and the covariances into
their numpy arrays in place (rclpy serialises a message when it is published, so
refilling it afterwards changes nothing sent).
"""

from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry

from nao_locomotion.estimation import BaseState


class OdometryMessage:
    """The estimate's Odometry, one object reused sample after sample."""

    def __init__(self):
        self.msg = Odometry()
        self.msg.header.frame_id = "odom"
        self.msg.child_frame_id = "torso"
        # 6x6 views of the messages' own covariance arrays; off-diagonal blocks stay 0.
        self._pose_cov = self.msg.pose.covariance.reshape(6, 6)
        self._twist_cov = self.msg.twist.covariance.reshape(6, 6)

    def fill(self, s: BaseState, stamp: Time, gyro_cov: np.ndarray | None) -> Odometry:
        """The odometry of estimate ``s`` stamped ``stamp``; ``gyro_cov`` (3, 3) rad²/s²,
        None when the IMU does not give it."""
        msg = self.msg
        msg.header.stamp = stamp
        pose = msg.pose.pose
        pose.position.x, pose.position.y, pose.position.z = s.position.tolist()
        (pose.orientation.x, pose.orientation.y, pose.orientation.z,
         pose.orientation.w) = s.orientation.tolist()
        lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
        lin.x, lin.y, lin.z = s.linear_velocity_torso.tolist()
        ang.x, ang.y, ang.z = s.angular_velocity_torso.tolist()
        _set_blocks(self._pose_cov, s.position_covariance, s.orientation_covariance)
        _set_blocks(self._twist_cov, s.velocity_covariance_torso, gyro_cov)
        return msg


def _set_blocks(cov: np.ndarray, upper: np.ndarray, lower: np.ndarray | None) -> None:
    cov[:3, :3] = upper
    if lower is None:
        cov[3:, 3:] = 0.0
    else:
        cov[3:, 3:] = np.reshape(lower, (3, 3))
