"""Messages the ``centroidal_mpc`` node publishes, built from one MPC result (the plan
itself: :mod:`nao_mpc_ros.plan_encoding`).

Frames: plans on the plan's own timeline (``header.stamp`` = the state answered,
``time_from_start`` = the planned latency + k dt); sole wrenches in the sole frame,
stamped with the plan's start; paths and markers in ``odom``, the estimator's frame the
MPC plans in.
"""

from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped, WrenchStamped
from nav_msgs.msg import Path
from visualization_msgs.msg import Marker, MarkerArray

from nao_locomotion.model import SOLE_FRAMES
from nao_ros_common.conversions import fill_wrench

#: Arrow length per newton of corner force (m/N).
FORCE_SCALE = 0.005


def sole_wrenches(stamp: Time, wrenches: np.ndarray) -> list[WrenchStamped]:
    """One WrenchStamped per sole from (2, 6) [force, torque] rows in the sole frames."""
    out = []
    for sole, row in zip(SOLE_FRAMES, wrenches, strict=True):
        msg = WrenchStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = sole
        fill_wrench(msg.wrench, row[:3], row[3:])
        out.append(msg)
    return out


def predicted_path(stamp: Time, points: np.ndarray) -> Path:
    """A path through (n, 3) points in odom (the predicted CoM)."""
    msg = Path()
    msg.header.stamp = stamp
    msg.header.frame_id = "odom"
    for p in points:
        pose = PoseStamped()
        pose.header = msg.header
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (float(x) for x in p)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def _marker(stamp: Time, ns: str, ident: int, kind: int, rgba) -> Marker:
    m = Marker()
    m.header.stamp = stamp
    m.header.frame_id = "odom"
    m.ns, m.id, m.type, m.action = ns, ident, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.color.r, m.color.g, m.color.b, m.color.a = rgba
    return m


def markers(stamp: Time, corners: np.ndarray, forces: np.ndarray,
            footholds: np.ndarray) -> MarkerArray:
    """Arrows of the planned corner forces at (8, 3) corner positions, foothold spheres."""
    out = MarkerArray()
    for i, (c, f) in enumerate(zip(corners, forces, strict=True)):
        m = _marker(stamp, "corner_forces", i, Marker.ARROW, (0.9, 0.3, 0.1, 1.0))
        m.scale.x, m.scale.y, m.scale.z = 0.004, 0.008, 0.01
        m.points = [Point(x=float(c[0]), y=float(c[1]), z=float(c[2])),
                    Point(x=float(c[0] + FORCE_SCALE * f[0]), y=float(c[1] + FORCE_SCALE * f[1]),
                          z=float(c[2] + FORCE_SCALE * f[2]))]
        out.markers.append(m)
    for i, p in enumerate(footholds):
        m = _marker(stamp, "footholds", i, Marker.SPHERE, (0.1, 0.6, 0.9, 0.8))
        if not np.all(np.isfinite(p)):
            m.action = Marker.DELETE
        else:
            m.pose.position.x, m.pose.position.y, m.pose.position.z = (float(x) for x in p)
        m.scale.x = m.scale.y = m.scale.z = 0.02
        out.markers.append(m)
    return out


def diagnostics(stamp: Time, level: bytes, message: str, values: dict) -> DiagnosticArray:
    """One DiagnosticStatus named ``centroidal_mpc`` with ``values`` as key/value pairs."""
    status = DiagnosticStatus(level=level, name="centroidal_mpc", message=message,
                              hardware_id="nao")
    status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [status]
    return msg
