"""The swing foot's height profile: two cubic Bezier segments, up then down.

``s`` is the swing progress (0 at lift-off, 1 at nominal touchdown). The rising segment
(s in [0, 1/2]) has control points (0, 0, h, h); the falling one (s in [1/2, 1]) has
(h, h, c, 0) with ``c`` chosen so the foot arrives at ``touchdown_speed`` (m/s, downward),
0 by default. Height is continuous with a continuous velocity (zero at lift-off and at
the apex), so the vertical velocity reference the MPC tracks has no jumps inside a
swing, and its integral over the rise is exactly the swing height.
"""

from __future__ import annotations

import numpy as np


def _cubic_bezier(p: tuple[float, float, float, float], u: np.ndarray) -> np.ndarray:
    a = 1.0 - u
    return a**3 * p[0] + 3 * a**2 * u * p[1] + 3 * a * u**2 * p[2] + u**3 * p[3]


def _cubic_bezier_rate(p: tuple[float, float, float, float], u: np.ndarray) -> np.ndarray:
    a = 1.0 - u
    return 3 * (a**2 * (p[1] - p[0]) + 2 * a * u * (p[2] - p[1]) + u**2 * (p[3] - p[2]))


class SwingProfile:
    """Height z(s) (m above the lift-off height) and vertical velocity of a swing.

    Args:
        height: apex height (m).
        duration: nominal swing duration (s), lift-off to touchdown.
        touchdown_speed: downward speed at nominal touchdown (m/s, >= 0).
    """

    def __init__(self, height: float, duration: float, touchdown_speed: float = 0.0):
        if height < 0.0 or duration <= 0.0 or touchdown_speed < 0.0:
            raise ValueError("swing height and touchdown speed must be >= 0, duration > 0")
        self.height = float(height)
        self.duration = float(duration)
        self.touchdown_speed = float(touchdown_speed)
        half = 0.5 * duration
        # End slope of the falling segment: dz/du = 3 (0 - c) = -touchdown_speed * half.
        c = touchdown_speed * half / 3.0
        self._rise = (0.0, 0.0, self.height, self.height)
        self._fall = (self.height, self.height, c, 0.0)

    def height_at(self, s: np.ndarray | float) -> np.ndarray:
        """Height (m) at progress ``s`` (clipped to [0, 1])."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
        rise = _cubic_bezier(self._rise, np.clip(2.0 * s, 0.0, 1.0))
        fall = _cubic_bezier(self._fall, np.clip(2.0 * s - 1.0, 0.0, 1.0))
        return np.where(s <= 0.5, rise, fall)

    def velocity_at(self, s: np.ndarray | float) -> np.ndarray:
        """Vertical velocity (m/s) at progress ``s``; 0 outside [0, 1]."""
        s = np.asarray(s, dtype=float)
        half = 0.5 * self.duration
        rise = _cubic_bezier_rate(self._rise, np.clip(2.0 * s, 0.0, 1.0)) / half
        fall = _cubic_bezier_rate(self._fall, np.clip(2.0 * s - 1.0, 0.0, 1.0)) / half
        inside = (s >= 0.0) & (s <= 1.0)
        return np.where(inside, np.where(s <= 0.5, rise, fall), 0.0)
