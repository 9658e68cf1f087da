"""Checks of incoming messages before a node unpacks them: why a message must be refused.

Each function returns "" for a usable message, else the reason (for a rate-limited
warning); the node then drops the message and keeps what it had. They check the
message's shape and values, not its timing.
"""

from __future__ import annotations

from collections.abc import Collection

import numpy as np
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

#: Largest deviation of a quaternion's norm from 1 that is rounding, not garbage.
QUATERNION_NORM_TOL = 1e-3


def joint_state_problem(msg: JointState, joints: Collection[str]) -> str:
    """A joint state must name exactly ``joints`` (any order, once each), carry one
    position per name and one velocity and effort per name or none, all finite."""
    names = list(msg.name)
    if len(set(names)) != len(names):
        return "repeated joint names"
    unknown = sorted(set(names) - set(joints))
    if unknown:
        return f"unknown joints {unknown}"
    missing = sorted(set(joints) - set(names))
    if missing:
        return f"missing joints {missing}"
    for field in ("position", "velocity", "effort"):
        values = getattr(msg, field)
        if len(values) != len(names) and (field == "position" or len(values) != 0):
            return f"{len(values)} {field} values for {len(names)} names"
        if not np.all(np.isfinite(np.asarray(values, dtype=float))):
            return f"non-finite {field}"
    return ""


def quaternion_problem(xyzw) -> str:
    """A unit quaternion, finite (within :data:`QUATERNION_NORM_TOL`)."""
    q = np.asarray(xyzw, dtype=float)
    if not np.all(np.isfinite(q)):
        return "non-finite orientation"
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUATERNION_NORM_TOL:
        return f"orientation quaternion norm {norm:.4g} is not 1"
    return ""


def odometry_problem(msg: Odometry) -> str:
    """An odometry must have a finite pose and twist and a unit orientation."""
    p, t = msg.pose.pose.position, msg.twist.twist
    values = [p.x, p.y, p.z, t.linear.x, t.linear.y, t.linear.z,
              t.angular.x, t.angular.y, t.angular.z]
    if not np.all(np.isfinite(values)):
        return "non-finite pose or twist"
    o = msg.pose.pose.orientation
    return quaternion_problem([o.x, o.y, o.z, o.w])
