"""Playback timing: the map from a bag's log time to wall time, with rate and pause.

Bag time advances at ``rate`` times wall (monotonic) time from an anchor; pausing freezes
it, resuming re-anchors so no bag time is skipped. Times are ns of the bag, s of the wall.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable


class PlaybackClock:
    """Bag time as a function of wall time (thread safe)."""

    def __init__(self, rate: float = 1.0, now: Callable[[], float] = time.monotonic):
        if not rate > 0.0:
            raise ValueError(f"rate must be > 0, got {rate}")
        self.rate = rate
        self._now = now
        self._lock = threading.Lock()
        self._anchor_bag = 0
        self._anchor_wall = now()
        self._paused_at: int | None = None

    def start(self, bag_time: int) -> None:
        """Make ``bag_time`` (ns) the current bag time (keeps the paused state)."""
        with self._lock:
            self._anchor_bag = bag_time
            self._anchor_wall = self._now()
            if self._paused_at is not None:
                self._paused_at = bag_time

    def now(self) -> int:
        """Current bag time (ns)."""
        with self._lock:
            if self._paused_at is not None:
                return self._paused_at
            return self._anchor_bag + int((self._now() - self._anchor_wall) * self.rate * 1e9)

    def wall_delay(self, bag_time: int) -> float:
        """Wall seconds until bag time reaches ``bag_time`` (inf while paused, <= 0 if past)."""
        with self._lock:
            if self._paused_at is not None:
                return float("inf") if bag_time > self._paused_at else 0.0
            due = self._anchor_wall + (bag_time - self._anchor_bag) / (self.rate * 1e9)
        return due - self._now()

    @property
    def paused(self) -> bool:
        return self._paused_at is not None

    def pause(self) -> None:
        current = self.now()
        with self._lock:
            if self._paused_at is None:
                self._paused_at = current

    def resume(self) -> None:
        with self._lock:
            if self._paused_at is not None:
                self._anchor_bag = self._paused_at
                self._anchor_wall = self._now()
                self._paused_at = None

    def toggle(self) -> bool:
        """Pause if playing, resume if paused; returns the new paused state."""
        if self.paused:
            self.resume()
        else:
            self.pause()
        return self.paused
