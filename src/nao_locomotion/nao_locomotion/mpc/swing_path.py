"""A smooth horizontal path of a swing sole, from where it is to its foothold.

Frames: world x/y (m); ``heading`` rotates the reference heading frame into the world.

The foothold cost alone (``w_foothold`` from swing progress ``foothold_window`` on) lets
the plan leave the sole behind early in the swing, where nothing weighs it, and catch up
late: in the last 60 ms before touchdown it asked for 25–30 mm more travel, joint
accelerations the motors do not give (hip pitch planned -3.6 rad/s, realised -0.9),
so at 0.35 m/s the soles landed 10 mm short of their footholds on average and the walk
made 0.89–0.91 of the command (docs/walking.md, "The swing sole's path").

Before the window, each swing node therefore weighs the sole towards a point of the
path ``anchor + (foothold - anchor) b(s)``, ``b`` the smoothstep 3s² - 2s³ of the swing
progress s re-anchored at the first node's progress (the sole's measured position for
the swing in progress, the planned stance position for one that starts later in the
horizon). The weight (a square-root factor of ``w_foothold``) is ``path_weight`` times the
forward share |Δx| / |Δ| of the travel in the heading frame: on side steps an early
sideways pull slowed the walk (0.81–0.93 of 0.15 m/s, against 0.96–1.01 without it).
The references also fade it out with the sideways command, and leave it out on a zero
command and while the capture-growth gate is open (recovery steps move as the plan needs).
"""

from __future__ import annotations

import numpy as np

#: Travel (m) below which a step has no direction: no path weight.
MIN_TRAVEL = 1e-3


def smoothstep(s: np.ndarray | float) -> np.ndarray:
    """3s² - 2s³ of ``s`` clipped to [0, 1]: 0 and 1 with zero slope at both ends."""
    s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    return np.asarray(s * s * (3.0 - 2.0 * s))


def forward_share(travel: np.ndarray, heading: np.ndarray) -> float:
    """|Δx| / |Δ| of a world travel (2,) (m) in the heading frame (``heading``: (2, 2)
    rotation heading → world); 0 for a travel shorter than :data:`MIN_TRAVEL`."""
    norm = float(np.linalg.norm(travel))
    if norm < MIN_TRAVEL:
        return 0.0
    return abs(float((heading.T @ travel)[0])) / norm


def path_points(progress: np.ndarray, anchor: np.ndarray, target: np.ndarray,
                lift: float = 0.0) -> np.ndarray:
    """(n, 2) path points (m, world) at the swing progresses ``progress`` (n,), the first
    being the anchor's: ``anchor`` there and until progress ``lift``, ``target`` at 1."""
    shares = smoothstep((np.asarray(progress, dtype=float) - lift) / (1.0 - lift))
    share0 = float(shares[0])
    scale = (shares - share0) / max(1.0 - share0, 1e-6)
    return anchor + np.outer(scale, target - anchor)
