"""tf2_msgs/msg/TFMessage in its wire format (CDR, little endian), from arrays.

The frame names of a broadcaster never change, so the serialized message is a fixed
byte template: only the stamps and the seven float64 of each transform are patched per
message, by two vectorised numpy stores. The bytes are what rclpy's serializer writes
for the same message but for the alignment padding, zero here (tested), so they are
published raw and recorded as they are.
"""

from __future__ import annotations

import struct

import numpy as np

from nao_locomotion.frames.cdr_write import ENCAPSULATION, pad, string, uint32


class TfMessageEncoder:
    """Serializes TFMessages of a fixed list of (parent, child) frame pairs.

    Args:
        edges: (parent frame, child frame) of each transform, in message order.
    """

    def __init__(self, edges: list[tuple[str, str]]):
        self.edges = tuple(edges)
        buf = bytearray(ENCAPSULATION)
        uint32(buf, len(self.edges))
        stamp_at, values_at = [], []
        for parent, child in self.edges:
            pad(buf, 4)
            stamp_at.append(len(buf))
            buf.extend(bytes(8))          # builtin_interfaces/Time: int32 sec, uint32 nanosec
            string(buf, parent)           # header.frame_id
            string(buf, child)            # child_frame_id
            pad(buf, 8)
            values_at.append(len(buf))
            buf.extend(struct.pack("<7d", 0, 0, 0, 0, 0, 0, 1))
        self._template = buf
        # Stamps sit at offsets = 0 mod 4, the float64 blocks at 4 mod 8 (the header).
        self._sec_index = np.array(stamp_at) // 4
        self._values_index = (np.array(values_at) - 4) // 8

    def encode(self, stamps_ns: np.ndarray, transforms: np.ndarray) -> bytes:
        """The serialized message.

        Args:
            stamps_ns: (n,) int stamps (ns) of the transforms (header.stamp).
            transforms: (n, 7) rows ``[x, y, z, qx, qy, qz, qw]`` (m, unit quaternion).
        """
        buf = bytearray(self._template)
        words = np.frombuffer(buf, dtype="<u4")
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        words[self._sec_index] = (stamps // 1_000_000_000).astype("<u4")
        words[self._sec_index + 1] = (stamps % 1_000_000_000).astype("<u4")
        values = np.frombuffer(memoryview(buf)[4:4 + 8 * ((len(buf) - 4) // 8)], dtype="<f8")
        values[self._values_index[:, None] + np.arange(7)] = transforms
        return bytes(buf)
