"""``/gait/contact_schedule``: a :class:`ContactSchedule` as a trajectory_msgs/JointTrajectory.

The one encoding of the schedule on the wire (the gait scheduler encodes, the MPC, the
report and the scenario driver decode; recorded bags use it):

* ``header.stamp`` = the schedule's start time t0 (clock in use);
* ``joint_names`` = ``["l_sole", "r_sole"]`` (a decoder maps by name, not position);
* one point per horizon node k = 0..N, ``time_from_start`` = k dt;
* ``positions`` = contact flags (1.0 stance, 0.0 swing), ``velocities`` = swing
  z-velocity reference (m/s, world z, 0 in stance), ``effort`` = swing progress (0 at
  lift-off, 1 at touchdown, 0 in stance).
"""

from __future__ import annotations

from array import array

import numpy as np
from builtin_interfaces.msg import Time
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_locomotion.gait import ContactSchedule
from nao_locomotion.model import SOLE_FRAMES
from nao_ros_common.conversions import (
    duration_to_seconds,
    seconds_to_duration,
    seconds_to_stamp,
    stamp_to_seconds,
)

#: Tolerance on node times and horizon spacing (s): stamps carry whole nanoseconds.
TIME_TOL = 1e-6
FIELDS = ("positions", "velocities", "effort")


class ContactScheduleMessageError(ValueError):
    """A message that is not a valid contact schedule (the text says why)."""


def encode(schedule: ContactSchedule, stamp: Time | None = None) -> JointTrajectory:
    """The message of ``schedule``, stamped ``stamp`` (default: its t0)."""
    msg = JointTrajectory()
    msg.header.stamp = seconds_to_stamp(schedule.t0) if stamp is None else stamp
    msg.joint_names = list(SOLE_FRAMES)
    # array('d') fields go into the message as they are; lists are checked per element.
    columns = [np.ascontiguousarray(a, dtype=np.float64) for a in
               (schedule.contact, schedule.swing_vz, schedule.swing_progress)]
    points = []
    for k in range(schedule.horizon + 1):
        point = JointTrajectoryPoint()
        point.positions, point.velocities, point.effort = (_doubles(c[k]) for c in columns)
        point.time_from_start = seconds_to_duration(k * schedule.dt)
        points.append(point)
    msg.points = points
    return msg


def _doubles(row: np.ndarray) -> array:
    out = array("d")
    out.frombytes(row.tobytes())
    return out


def decode(msg: JointTrajectory, horizon_nodes: int | None = None,
           horizon_dt: float | None = None) -> ContactSchedule:
    """The schedule a message carries; with ``horizon_nodes``/``horizon_dt``, also that it
    is a schedule of that horizon (N intervals of dt s).

    Raises:
        ContactScheduleMessageError: other names, lengths, spacing, values or horizon.
    """
    names = list(msg.joint_names)
    if sorted(names) != sorted(SOLE_FRAMES):
        raise ContactScheduleMessageError(
            f"joint_names {names} are not {list(SOLE_FRAMES)}")
    order = [names.index(s) for s in SOLE_FRAMES]
    points = msg.points
    if len(points) < 2:
        raise ContactScheduleMessageError(f"{len(points)} points: a schedule needs >= 2")
    arrays = {}
    for field in FIELDS:
        rows = [getattr(pt, field) for pt in points]
        bad = [k for k, row in enumerate(rows) if len(row) != len(names)]
        if bad:
            raise ContactScheduleMessageError(
                f"point {bad[0]} has {len(rows[bad[0]])} {field}, not {len(names)}")
        arrays[field] = np.array(rows, dtype=float).reshape(len(points), len(names))[:, order]
        if not np.all(np.isfinite(arrays[field])):
            raise ContactScheduleMessageError(f"non-finite {field}")
    if not np.all((arrays["positions"] == 0.0) | (arrays["positions"] == 1.0)):
        raise ContactScheduleMessageError("contact flags (positions) must be 0.0 or 1.0")
    times = np.array([duration_to_seconds(pt.time_from_start) for pt in points])
    dt = float(times[1] - times[0])
    if not dt > 0.0 or np.max(np.abs(times - dt * np.arange(len(times)))) > TIME_TOL:
        raise ContactScheduleMessageError(
            "points are not evenly spaced from time_from_start 0")
    n = len(points) - 1
    want_n = n if horizon_nodes is None else horizon_nodes
    want_dt = dt if horizon_dt is None else horizon_dt
    if n != want_n or abs(dt - want_dt) > TIME_TOL:
        raise ContactScheduleMessageError(
            f"horizon {n} x {dt:g} s is not the expected {want_n} x {want_dt:g} s "
            "(horizon_nodes, horizon_dt: config/stack_timing.yaml)")
    return ContactSchedule(t0=stamp_to_seconds(msg.header.stamp), dt=dt,
                           contact=arrays["positions"], swing_vz=arrays["velocities"],
                           swing_progress=arrays["effort"])
