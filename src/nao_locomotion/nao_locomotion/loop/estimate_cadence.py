"""When the next estimate is due on the wall clock, from when the recent ones arrived.

A node sees an estimate when its callback runs, which is when the estimate arrived only if
the node was idle then: after a long callback (a preparation that overran) it sees it late.
Time left until the next estimate counted from that late sight is too long by the wait, so
the node would go on overrunning. The estimates come one per period of the clock in use;
the earliest wall time consistent with the recent sightings,

    due(s) = min_j [seen_j + (s − stamp_j) / rate],

is when the estimate stamped s arrives (``rate``: clock seconds per wall second, 1 on the
wall clock). Plain arithmetic, no ROS.
"""

from __future__ import annotations

from collections import deque

#: Recent sightings the due time is taken from (10 ticks of 20 ms).
WINDOW = 10


class EstimateCadence:
    """The wall time (s) at which an estimate of a given stamp is due."""

    def __init__(self, window: int = WINDOW):
        if window < 1:
            raise ValueError("window >= 1 required")
        self._seen: deque[tuple[float, float]] = deque(maxlen=window)

    def reset(self) -> None:
        """Forget every sighting."""
        self._seen.clear()

    def arrived(self, stamp: float, seen: float) -> None:
        """An estimate stamped ``stamp`` (s, clock) was seen at wall time ``seen`` (s)."""
        self._seen.append((stamp, seen))

    def due(self, stamp: float, rate: float = 1.0) -> float | None:
        """Wall time (s) at which the estimate stamped ``stamp`` (s, clock) arrives, at
        ``rate`` clock seconds per wall second (> 0); None before any sighting."""
        if not self._seen:
            return None
        return min(seen + (stamp - s) / rate for s, seen in self._seen)
