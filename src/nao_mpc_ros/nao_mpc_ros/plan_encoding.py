"""``/mpc/joint_trajectory`` in its wire format (CDR, little endian), from the plan's arrays.

A plan's joint names and number of points change only with its layout, so the serialized
trajectory_msgs/JointTrajectory is a byte template: per plan only the stamp, each point's
positions and velocities and its ``time_from_start`` are patched, by vectorised numpy
stores. Filling 26 rclpy points (two ``array('d')`` and a Duration each) and converting
them at publication cost about 0.2 ms a tick. The bytes deserialize to the message
rclpy would have made (tested; Fast CDR leaves its alignment padding unset, zero here)
and are published raw. ``accelerations`` and ``effort`` stay empty, ``header.frame_id``
too.
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.frames.cdr_write import ENCAPSULATION, float64_sequence, pad, string, uint32


class PlanEncoder:
    """Serializes plans of one layout: joint ``names`` and ``points`` points."""

    def __init__(self, names, points: int):
        self.layout = (tuple(names), int(points))
        n = len(self.layout[0])
        buf = bytearray(ENCAPSULATION)
        buf.extend(bytes(8))            # header.stamp: int32 sec, uint32 nanosec
        string(buf, "")                # header.frame_id
        uint32(buf, n)
        for name in self.layout[0]:
            string(buf, name)
        uint32(buf, points)
        positions, velocities, durations = [], [], []
        for _ in range(points):
            positions.append(float64_sequence(buf, n))
            velocities.append(float64_sequence(buf, n))
            float64_sequence(buf, 0)            # accelerations
            float64_sequence(buf, 0)            # effort
            pad(buf, 4)
            durations.append(len(buf))  # time_from_start: int32 sec, uint32 nanosec
            buf.extend(bytes(8))
        self._template = bytes(buf)
        # The float64 blocks sit at offsets = 4 mod 8 (the header), the durations at 0 mod 4.
        columns = np.arange(n)
        self._positions = (np.array(positions)[:, None] - 4) // 8 + columns
        self._velocities = (np.array(velocities)[:, None] - 4) // 8 + columns
        self._sec = np.array(durations, dtype=np.intp) // 4
        self._float_bytes = 8 * ((len(buf) - 4) // 8)

    def encode(self, stamp_sec: int, stamp_nanosec: int, times: np.ndarray,
               positions: np.ndarray, velocities: np.ndarray) -> bytes:
        """The serialized plan stamped ``stamp_sec``.``stamp_nanosec``.

        Args:
            times: (points,) time_from_start of each point (s).
            positions, velocities: (points, joints) rad, rad/s.
        """
        buf = bytearray(self._template)
        words = np.frombuffer(buf, dtype="<u4")
        signed = np.frombuffer(buf, dtype="<i4")
        signed[1], words[2] = stamp_sec, stamp_nanosec
        # As nao_ros_common.conversions.seconds_to_duration, point by point.
        t = np.asarray(times, dtype=float)
        sec = np.floor(t)
        nanosec = np.round((t - sec) * 1e9)
        carry = nanosec >= 1e9
        signed[self._sec] = (sec + carry).astype(np.int32)
        words[self._sec + 1] = np.where(carry, nanosec - 1e9, nanosec).astype(np.uint32)
        values = np.frombuffer(memoryview(buf)[4:4 + self._float_bytes], dtype="<f8")
        values[self._positions] = positions
        values[self._velocities] = velocities
        return bytes(buf)


class PlanMessage:
    """The plan's serialized JointTrajectory, its template rebuilt when the layout changes."""

    def __init__(self):
        self._encoder: PlanEncoder | None = None

    def fill(self, stamp, names, times: np.ndarray, positions: np.ndarray,
             velocities: np.ndarray) -> bytes:
        """Point k at ``times[k]`` (s from ``stamp``, a builtin_interfaces/Time) with
        positions and velocities (one row per point)."""
        layout = (tuple(names), len(times))
        if self._encoder is None or self._encoder.layout != layout:
            self._encoder = PlanEncoder(*layout)
        return self._encoder.encode(stamp.sec, stamp.nanosec, times, positions, velocities)
