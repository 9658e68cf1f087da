"""The heading frame's planar helpers: rotation about the world z axis and angle wrapping.

The references and the capture-growth term work in the heading frame (x forward, y left,
rotated by the base yaw ψ about world z); world x/y vectors go into it with
``rot_z(ψ).T`` and come out of it with ``rot_z(ψ)``.
"""

from __future__ import annotations

import numpy as np


def rot_z(yaw: float) -> np.ndarray:
    """The (2, 2) rotation by ``yaw`` (rad) about z: heading-frame x/y to world x/y."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


def wrap_angle(angle: float) -> float:
    """``angle`` (rad) wrapped into [-π, π)."""
    return float((angle + np.pi) % (2 * np.pi) - np.pi)
