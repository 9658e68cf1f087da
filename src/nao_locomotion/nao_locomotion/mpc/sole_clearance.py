"""How far apart sideways two soles must stand so that their outlines do not overlap.

The measure is taken in the frame at the soles' mean yaw m, between the sole origins'
y coordinates there: ``gap = (p_left − p_right) · (−sin m, cos m)`` (m). With the left
sole yawed by +Δψ/2 and the right one by −Δψ/2 about that frame (Δψ = ψ_left − ψ_right),
the outlines are apart along its y axis when the gap exceeds the right outline's highest
y minus the left outline's lowest y. That is a separating axis, so a sufficient condition:
soles far apart fore and aft can stand closer. Parallel NAO soles (inner edges 38.8 mm
from the origin) touch at a gap of 77.6 mm; toes turned 30° towards each other need
132 mm, heels turned towards each other 101 mm (the toe reaches 110 mm ahead of the
origin, the heel 50 mm behind).

The swing sole's rows of the OCP (:mod:`~nao_locomotion.mpc.ocp`) penalise a gap below
this clearance plus a margin; :mod:`~nao_locomotion.mpc.references` sets it per stage.
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.mpc.heading_frame import rot_z


def lateral_clearance(outline: np.ndarray, yaw_difference: float) -> float:
    """The smallest gap (m) at which the soles' outlines are apart sideways.

    Args:
        outline: (k, 2) x/y (m) of the left sole's outline corners in its sole frame; the
            right sole's outline is its mirror image (y → −y).
        yaw_difference: ψ_left − ψ_right (rad).
    """
    corners = np.asarray(outline, dtype=float)
    left = corners @ rot_z(0.5 * yaw_difference).T
    right = (corners * [1.0, -1.0]) @ rot_z(-0.5 * yaw_difference).T
    return float(right[:, 1].max() - left[:, 1].min())


def swing_clearance(outline: np.ndarray, foot: int, yaws, other_yaw: float) -> float:
    """The clearance (m) a swinging sole ``foot`` (0 left, 1 right) keeps from the other
    sole, standing at ``other_yaw`` (rad), over a swing whose yaw goes between the
    values ``yaws`` (rad; lift-off and touchdown): the largest of theirs, since the
    clearance grows with |Δψ| either way."""
    sign = 1.0 if foot == 0 else -1.0
    return max(lateral_clearance(outline, sign * (float(y) - other_yaw)) for y in yaws)
