"""When to restart a node that died: an exponential back-off, without ROS.

ROS 2 launch's ``respawn=True, respawn_delay=D`` restarts a dead node after a fixed D
seconds. A node that dies at start (a bad parameter, a missing file) would then restart
every D seconds for ever, so the delay here doubles with every death that follows a
short life, up to ``max_delay``, and falls back to ``initial_delay`` once a node stayed
up for ``stable_period``. Nodes that must not be restarted (the simulator: its death
ends the run) are not in the policy's hands; the supervisor decides which are.

Times are wall-clock seconds (``time.monotonic()``), given as arguments.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RespawnParams:
    """Back-off of a respawned node (s, wall clock)."""

    #: delay before the first restart, and after a stable life
    initial_delay: float = 0.5
    #: longest delay between a death and its restart
    max_delay: float = 8.0
    #: a node up this long is healthy: its next death restarts after initial_delay
    stable_period: float = 10.0

    def __post_init__(self):
        if not 0.0 < self.initial_delay <= self.max_delay:
            raise ValueError("need 0 < initial_delay <= max_delay")
        if self.stable_period <= 0.0:
            raise ValueError("stable_period must be positive")


class RespawnBackoff:
    """The restart schedule of one node.

    ``started(t)`` when the process starts, ``died(t)`` when it exits (returns the time
    to restart it at), ``due(t)`` whether that time has come.
    """

    def __init__(self, params: RespawnParams | None = None):
        self.params = params or RespawnParams()
        self.reset()

    def reset(self) -> None:
        self.deaths = 0  # consecutive deaths after short lives
        self.restart_at: float | None = None
        self._started: float | None = None

    def started(self, t: float) -> None:
        self._started = t
        self.restart_at = None

    def died(self, t: float) -> float:
        """Record a death at ``t``; the time (s) the node is to be restarted at."""
        p = self.params
        if self._started is not None and t - self._started >= p.stable_period:
            self.deaths = 0
        delay = min(p.initial_delay * 2.0 ** self.deaths, p.max_delay)
        self.deaths += 1
        self._started = None
        self.restart_at = t + delay
        return self.restart_at

    def due(self, t: float) -> bool:
        return self.restart_at is not None and t >= self.restart_at
