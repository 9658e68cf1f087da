"""The floor under the stance soles, from their measured orientation: where a swing lands.

The estimator's world is level (z along gravity, from the IMU), its floor the plane z = 0
under the stance soles. A sloped floor is not: a stance sole standing flat on it is tilted
by the slope, in the estimate too (IMU attitude + leg kinematics). A swing sole sent down
to z = 0 lands early or late by the slope times the step (2.7° and a 10 cm step: 4.7 mm;
a 0.28 m stride at 0.35 m/s: 13 mm).

:class:`FloorPlane` holds the plane through the stance soles' origins whose normal is their
measured normal, low-pass filtered (``time_constant``); a stance sole tilted more than
``MAX_ROLL`` from it is rolling on an edge and leaves it as it was. The references end a
swing sole's height profile on it at the foothold (:mod:`~nao_locomotion.mpc.references`).
No ground truth: the soles' poses are those of the estimate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Steepest floor the plane takes (rad): beyond it a sole is not standing flat.
MAX_SLOPE = np.radians(15.0)
#: A stance sole tilted further than this (rad) from the plane is rolling on an edge, not
#: floor: the plane keeps its last pose (walking 0.35 m/s it otherwise followed rolled
#: stance soles, up to 10° off the slope).
MAX_ROLL = np.radians(4.0)
#: A plane tilted less than this (rad) is taken as level at its point's height: on a level
#: floor the estimate's normal is off by about 0.5°, and with that noise in every
#: touchdown height 2 of 75 target walks fell (docs/walking.md, "The sloped floor").
LEVEL_SLOPE = np.radians(1.0)


@dataclass
class FloorPlane:
    """A plane through ``point`` (3,) m with unit ``normal`` (3,) (world, z up)."""

    normal: np.ndarray
    point: np.ndarray

    def height_at(self, xy: np.ndarray) -> float:
        """Height z (m) of the plane at world ``xy`` (2,) m (its point's height while it
        is tilted less than ``LEVEL_SLOPE``)."""
        n = self.normal
        if np.linalg.norm(n[:2]) < np.sin(LEVEL_SLOPE):
            return float(self.point[2])
        return float(self.point[2] - (n[0] * (xy[0] - self.point[0])
                                      + n[1] * (xy[1] - self.point[1])) / n[2])

    def copy(self) -> FloorPlane:
        return FloorPlane(self.normal.copy(), self.point.copy())


def _clamped(normal: np.ndarray) -> np.ndarray:
    """``normal`` made unit, z up, and tilted at most ``MAX_SLOPE`` from e_z."""
    n = normal / max(float(np.linalg.norm(normal)), 1e-12)
    tilt = float(np.linalg.norm(n[:2]))
    if n[2] <= 0.0 or tilt > np.sin(MAX_SLOPE):
        scale = np.sin(MAX_SLOPE) / max(tilt, 1e-12)
        n = np.r_[n[:2] * scale, np.cos(MAX_SLOPE)]
    return n


def follow_floor(plane: FloorPlane | None, positions: np.ndarray, normals: np.ndarray,
                 stance: np.ndarray, elapsed: float, time_constant: float) -> FloorPlane:
    """The plane after ``elapsed`` s (``plane`` None: the first sample, taken as is).

    Args:
        positions / normals: (2, 3) measured sole origins (m) and unit normals (world).
        stance: (2,) which soles stand (node 0 of the schedule); none: the plane stays.
        time_constant: of the normal's first-order filter (s, > 0).
    """
    stance = np.asarray(stance, dtype=bool)
    if plane is None:
        flat = stance if stance.any() else np.ones(2, dtype=bool)
        return FloorPlane(_clamped(normals[flat].mean(axis=0)), positions[flat].mean(axis=0))
    flat = stance & (normals @ plane.normal > np.cos(MAX_ROLL))
    if not flat.any():
        return plane
    measured = _clamped(normals[flat].mean(axis=0))
    share = min(1.0, elapsed / time_constant)
    return FloorPlane(_clamped(plane.normal + (measured - plane.normal) * share),
                      positions[flat].mean(axis=0))
