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


class ContactScheduleMessage:
    """The schedule's JointTrajectory, one object refilled tick after tick.

    Building the 26 points of a schedule per tick (each constructor and setter checks
    its fields) cost about 0.35 ms of Python. Here the points, their ``time_from_start``
    and their ``array('d')`` fields are made once per horizon layout; a fill writes the
    schedule's values into those arrays in place.
    """

    def __init__(self):
        self.msg = JointTrajectory()
        self.msg.joint_names = list(SOLE_FRAMES)
        self._layout: tuple[int, float] | None = None
        self._columns: tuple[list[array], ...] = ()

    def fill(self, schedule: ContactSchedule, stamp: Time | None = None) -> JointTrajectory:
        """The message of ``schedule``, stamped ``stamp`` (default: its t0)."""
        msg = self.msg
        msg.header.stamp = seconds_to_stamp(schedule.t0) if stamp is None else stamp
        if self._layout != (schedule.horizon, schedule.dt):
            self._layout = (schedule.horizon, schedule.dt)
            points = [JointTrajectoryPoint(
                positions=[0.0, 0.0], velocities=[0.0, 0.0], effort=[0.0, 0.0],
                time_from_start=seconds_to_duration(k * schedule.dt))
                for k in range(schedule.horizon + 1)]
            msg.points = points
            self._columns = tuple([getattr(p, f) for p in points] for f in FIELDS)
        for rows, values in zip(self._columns, (
                schedule.contact, schedule.swing_vz, schedule.swing_progress), strict=True):
            for row, (left, right) in zip(rows, np.asarray(values, dtype=float).tolist(),
                                          strict=True):
                row[0] = left
                row[1] = right
        return msg


def encode(schedule: ContactSchedule, stamp: Time | None = None) -> JointTrajectory:
    """A new message of ``schedule``, stamped ``stamp`` (default: its t0); see
    :class:`ContactScheduleMessage`, which the gait scheduler reuses."""
    return ContactScheduleMessage().fill(schedule, stamp)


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
        # One flat array('d') of all rows: np.array of a list of rows is 5x slower.
        flat = array("d")
        for k, pt in enumerate(points):
            row = getattr(pt, field)
            if len(row) != len(names):
                raise ContactScheduleMessageError(
                    f"point {k} has {len(row)} {field}, not {len(names)}")
            flat.extend(row)
        arrays[field] = np.frombuffer(flat).reshape(len(points), len(names))[:, order]
        if not np.isfinite(arrays[field]).all():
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
