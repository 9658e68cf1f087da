"""How far apart two soles must stand, sideways or fore and aft, for their outlines not to
overlap.

The measure is taken in the frame at the soles' mean yaw m, between the sole origins'
y coordinates there: ``gap = (p_left − p_right) · (−sin m, cos m)`` (m). With the left
sole yawed by +Δψ/2 and the right one by −Δψ/2 about that frame (Δψ = ψ_left − ψ_right),
the right outline is the left one's mirror image, so they are apart along its y axis
when the gap exceeds twice the left outline's deepest reach towards −y. That is a
separating axis, so a sufficient condition: soles far apart fore and aft can stand
closer. Parallel NAO soles (inner edges 38.8 mm from the origin) touch at a gap of
77.6 mm; toes turned 30° towards each other need 132 mm, heels turned towards each other
101 mm (the toe reaches 110 mm ahead of the origin, the heel 50 mm behind).

Along that frame's x axis both outlines have the same extent (mirror images about it),
so they are apart fore and aft when the origins' x distance exceeds its length: 160 mm
parallel. A sole landing a step ahead of the other, turned, is clear that way however
close it comes sideways.

The OCP (:mod:`~nao_locomotion.mpc.ocp`) penalises a swing sole's shortfall from being
apart on either axis, at the plan's yaw of each node, plus a margin.
"""

from __future__ import annotations

from functools import reduce

import casadi as ca
import numpy as np
import pinocchio as pin

from nao_locomotion.model import CORNER_FRAMES, SOLE_FRAMES


def sole_outline(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """(4, 2) x/y (m) of the left sole's outline corners in its sole frame, in
    ``CORNER_FRAMES`` order (the right sole's are their mirror image), placed at the
    configuration ``q`` (they are fixed to the sole: any q gives them)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    sole = data.oMf[model.getFrameId(SOLE_FRAMES[0])]
    return np.array([sole.actInv(data.oMf[model.getFrameId(c)].translation)[:2]
                     for c in CORNER_FRAMES[SOLE_FRAMES[0]]])


def lateral_clearance(outline, yaw_difference):
    """The smallest gap (m) at which the soles' outlines are apart sideways.

    Args:
        outline: (k, 2) x/y (m) of the left sole's outline corners in its sole frame; the
            right sole's outline is its mirror image (y → −y).
        yaw_difference: ψ_left − ψ_right (rad): a float, or a CasADi expression (the
            result is then one too).
    """
    s, c = ca.sin(0.5 * yaw_difference), ca.cos(0.5 * yaw_difference)
    reach = reduce(ca.fmin, [float(x) * s + float(y) * c for x, y in np.asarray(outline)])
    return -2.0 * reach


def fore_aft_clearance(outline, yaw_difference):
    """The smallest distance (m) along the mean-yaw frame's x axis between the sole origins
    at which the outlines are apart fore and aft: the length of their common extent.
    Arguments as :func:`lateral_clearance`."""
    s, c = ca.sin(0.5 * yaw_difference), ca.cos(0.5 * yaw_difference)
    along = [float(x) * c - float(y) * s for x, y in np.asarray(outline)]
    return reduce(ca.fmax, along) - reduce(ca.fmin, along)
