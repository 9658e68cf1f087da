"""Matching sensor streams into samples by stamp (the estimator needs all of them).

The IMU, joint states and the two foot wrenches arrive as separate messages, in any
interleaving, but stamped with the instant they measure. ``SampleSynchronizer`` keeps
the recent messages of each stream and emits, in stamp order, every instant for which
all streams have a message within ``tolerance`` of the primary stream's stamp. Instants
that can no longer be completed (a newer complete sample was emitted) are dropped and
counted.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Sample:
    """Matched messages at time ``t`` (s, the primary stream's stamp), by stream key."""

    t: float
    messages: dict[str, Any]


class SampleSynchronizer:
    """Match stamped messages of several streams; the first key is the primary one."""

    def __init__(self, keys: Sequence[str], tolerance: float = 5e-4, depth: int = 100):
        if len(keys) < 1:
            raise ValueError("need at least one stream")
        self.keys = tuple(keys)
        self.tolerance = float(tolerance)
        self.depth = int(depth)
        self.reset()

    def reset(self) -> None:
        self._buffers: dict[str, list[tuple[float, Any]]] = {k: [] for k in self.keys}
        self._t_emitted = -float("inf")
        self.dropped = 0

    def newest(self, key: str) -> float | None:
        """Stamp (s) of the newest buffered message of ``key``, or None."""
        buf = self._buffers[key]
        return buf[-1][0] if buf else None

    def add(self, key: str, t: float, message: Any) -> list[Sample]:
        """Buffer one message stamped ``t`` (s); return the samples it completes."""
        if t <= self._t_emitted:
            return []
        buf = self._buffers[key]
        buf.append((t, message))
        buf.sort(key=lambda item: item[0])
        del buf[:-self.depth]
        return self._match()

    def _find(self, key: str, t: float) -> Any | None:
        best = None
        for stamp, msg in self._buffers[key]:
            err = abs(stamp - t)
            if err <= self.tolerance and (best is None or err < best[0]):
                best = (err, msg)
        return None if best is None else best[1]

    def _match(self) -> list[Sample]:
        out: list[Sample] = []
        primary = self._buffers[self.keys[0]]
        for t, msg in list(primary):
            messages = {self.keys[0]: msg}
            for key in self.keys[1:]:
                other = self._find(key, t)
                if other is None:
                    break
                messages[key] = other
            else:
                out.append(Sample(t, messages))
        if out:
            self._t_emitted = out[-1].t
            emitted = len(out)
            self.dropped += sum(1 for stamp, _ in primary if stamp <= self._t_emitted) - emitted
            for buf in self._buffers.values():
                buf[:] = [item for item in buf if item[0] > self._t_emitted]
        return out
