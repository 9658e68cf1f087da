"""Matching sensor streams into samples by stamp (the estimator needs all of them).

The IMU, joint states and the two foot wrenches arrive as separate messages, in any
interleaving across streams but in order within each, stamped with the instant they
measure. ``SampleSynchronizer`` keeps the recent messages of each stream and emits, in
stamp order, every instant for which all streams have a message within ``tolerance`` of
the primary stream's stamp. Because each stream is ordered, once an instant is
complete every older instant still incomplete has lost a message for good: those are
dropped and counted. Each message costs a few bisections, also when a stream is silent
and the others pile up (to ``depth`` each).
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Sample:
    """Matched messages at time ``t`` (s, the primary stream's stamp), by stream key."""

    t: float
    messages: dict[str, Any]


class _Stream:
    """Stamps (sorted) and messages of one stream."""

    def __init__(self):
        self.stamps: list[float] = []
        self.messages: list[Any] = []

    def add(self, t: float, message: Any) -> None:
        i = bisect.bisect_right(self.stamps, t)
        self.stamps.insert(i, t)
        self.messages.insert(i, message)

    def nearest(self, t: float, tolerance: float) -> Any | None:
        i = bisect.bisect_left(self.stamps, t - tolerance)
        best = None
        while i < len(self.stamps) and self.stamps[i] <= t + tolerance:
            if best is None or abs(self.stamps[i] - t) < abs(self.stamps[best] - t):
                best = i
            i += 1
        return None if best is None else self.messages[best]

    def within(self, t: float, tolerance: float) -> list[tuple[float, Any]]:
        lo = bisect.bisect_left(self.stamps, t - tolerance)
        hi = bisect.bisect_right(self.stamps, t + tolerance)
        return list(zip(self.stamps[lo:hi], self.messages[lo:hi], strict=True))

    def drop_until(self, t: float) -> int:
        """Forget stamps <= ``t``; return how many."""
        i = bisect.bisect_right(self.stamps, t)
        del self.stamps[:i], self.messages[:i]
        return i

    def trim(self, depth: int) -> int:
        """Keep the newest ``depth`` messages; return how many were forgotten."""
        excess = max(0, len(self.stamps) - depth)
        del self.stamps[:excess], self.messages[:excess]
        return excess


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
        self._streams = {k: _Stream() for k in self.keys}
        self._t_emitted = -float("inf")
        self.dropped = 0

    def newest(self, key: str) -> float | None:
        """Stamp (s) of the newest buffered message of ``key``, or None."""
        stamps = self._streams[key].stamps
        return stamps[-1] if stamps else None

    def add(self, key: str, t: float, message: Any) -> list[Sample]:
        """Buffer one message stamped ``t`` (s); return the samples it completes."""
        if t <= self._t_emitted:
            return []
        stream = self._streams[key]
        stream.add(t, message)
        trimmed = stream.trim(self.depth)
        if key == self.keys[0]:
            self.dropped += trimmed
        primary = self._streams[self.keys[0]]
        candidates = ([(t, message)] if key == self.keys[0]
                      else primary.within(t, self.tolerance))
        out = []
        for stamp, msg in candidates:
            messages = {self.keys[0]: msg}
            for other in self.keys[1:]:
                found = self._streams[other].nearest(stamp, self.tolerance)
                if found is None:
                    break
                messages[other] = found
            else:
                out.append(Sample(stamp, messages))
        if out:
            self._t_emitted = out[-1].t
            self.dropped += primary.drop_until(self._t_emitted) - len(out)
            for other in self.keys[1:]:
                self._streams[other].drop_until(self._t_emitted)
        return out
