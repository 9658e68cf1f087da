"""Rate-limited warnings that cost next to nothing while they stay quiet.

rclpy's own throttle (``logger.warning(text, throttle_duration_sec=...)``) identifies the
call site by inspecting the caller's frame on every call, about 0.1 ms, before deciding
to stay silent. A warning raised by every plan or every tick then costs a node a few
per cent of a core. :class:`LogThrottle` decides first, by key, on a monotonic clock,
and says how many repeats it swallowed.
"""

from __future__ import annotations

import time
from collections.abc import Callable


class LogThrottle:
    """At most one message per key every ``period`` s (wall, monotonic).

    Args:
        log: the function that emits a line (e.g. ``node.get_logger().warning``).
        period: quiet time per key (s).
        clock: monotonic seconds (injectable for tests).
    """

    def __init__(self, log: Callable[[str], object], period: float,
                 clock: Callable[[], float] = time.monotonic):
        self._log, self.period, self._clock = log, period, clock
        self._last: dict[str, float] = {}
        self._swallowed: dict[str, int] = {}

    def __call__(self, key: str, text: str) -> bool:
        """Emit ``text`` unless ``key`` spoke less than ``period`` ago; True if emitted."""
        now = self._clock()
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            self._swallowed[key] = self._swallowed.get(key, 0) + 1
            return False
        self._last[key] = now
        repeats = self._swallowed.pop(key, 0)
        self._log(f"{text} ({repeats} more like it since the last)" if repeats else text)
        return True
