"""Byte templates of serialized messages: the CDR primitives their encoders lay out.

Little-endian plain CDR (what rmw_fastrtps sends): a 4-byte encapsulation header, then
each primitive aligned to its size counted from the end of that header, sequences and
strings as a uint32 count followed by their elements. The encoders
(:mod:`~nao_locomotion.frames.tf_encoding`, ``nao_mpc_ros.plan_encoding``) build a
template once with these and patch its numbers per message; the reading side is
:mod:`~nao_locomotion.frames.cdr_read`.
"""

from __future__ import annotations

import struct

#: CDR encapsulation header: plain CDR, little endian.
ENCAPSULATION = b"\x00\x01\x00\x00"


def pad(buf: bytearray, alignment: int) -> None:
    """Zero bytes up to the next multiple of ``alignment`` after the header."""
    buf.extend(b"\x00" * (-(len(buf) - 4) % alignment))


def uint32(buf: bytearray, value: int) -> None:
    pad(buf, 4)
    buf.extend(struct.pack("<I", value))


def string(buf: bytearray, text: str) -> None:
    """A string: its byte count with the terminating NUL, then the bytes."""
    data = text.encode() + b"\x00"
    uint32(buf, len(data))
    buf.extend(data)


def float64_sequence(buf: bytearray, count: int) -> int:
    """A sequence of ``count`` float64 (zeros); returns the byte offset of the first.
    An empty sequence is its count alone (no alignment for elements there are none of)."""
    uint32(buf, count)
    if count:
        pad(buf, 8)
    start = len(buf)
    buf.extend(bytes(8 * count))
    return start
