"""Conversions between standard ROS messages and the core's numpy quantities.

Units are SI; quaternions are (x, y, z, w); times are float seconds of the clock the
message was stamped with.
"""

from __future__ import annotations

import math

import numpy as np
from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Twist, Wrench
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState


def stamp_to_seconds(stamp: Time) -> float:
    return stamp.sec + 1e-9 * stamp.nanosec


def seconds_to_stamp(t: float) -> Time:
    sec = math.floor(t)
    nanosec = round((t - sec) * 1e9)
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return Time(sec=int(sec), nanosec=nanosec)


def seconds_to_duration(t: float) -> Duration:
    stamp = seconds_to_stamp(t)
    return Duration(sec=stamp.sec, nanosec=stamp.nanosec)


def duration_to_seconds(d: Duration) -> float:
    return d.sec + 1e-9 * d.nanosec


def joint_state_maps(msg: JointState) -> tuple[dict[str, float], dict[str, float]]:
    """Joint positions (rad) and velocities (rad/s) by name; missing velocities are 0."""
    positions = dict(zip(msg.name, msg.position, strict=False))
    velocities = dict(zip(msg.name, msg.velocity, strict=False)) if len(msg.velocity) \
        else dict.fromkeys(msg.name, 0.0)
    return positions, velocities


def odometry_arrays(msg: Odometry) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(position world (3,), quaternion xyzw (4,), linear velocity (3,), angular velocity
    (3,)), the twist in the child frame's axes as the message carries it."""
    p = msg.pose.pose.position
    o = msg.pose.pose.orientation
    lin = msg.twist.twist.linear
    ang = msg.twist.twist.angular
    return (np.array([p.x, p.y, p.z]), np.array([o.x, o.y, o.z, o.w]),
            np.array([lin.x, lin.y, lin.z]), np.array([ang.x, ang.y, ang.z]))


def twist_tuple(msg: Twist) -> tuple[float, float, float]:
    """(vx m/s, vy m/s, wz rad/s) of a planar velocity command."""
    return (msg.linear.x, msg.linear.y, msg.angular.z)


def wrench_arrays(msg: Wrench) -> tuple[np.ndarray, np.ndarray]:
    """(force N (3,), torque N·m (3,))."""
    return (np.array([msg.force.x, msg.force.y, msg.force.z]),
            np.array([msg.torque.x, msg.torque.y, msg.torque.z]))


def fill_wrench(msg: Wrench, force: np.ndarray, torque: np.ndarray) -> Wrench:
    msg.force.x, msg.force.y, msg.force.z = (float(x) for x in force)
    msg.torque.x, msg.torque.y, msg.torque.z = (float(x) for x in torque)
    return msg
