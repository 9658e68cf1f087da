"""The position part of the foothold's capture-point feedback.

The foothold follows how far the measured capture point ξ = c + ċ/ω leads the
reference's. Its velocity part, (ċ − v)/ω, is ``capture_gain``'s. This module gives the
position part, the CoM's offset c − c_ref from the reference the MPC tracks, with two
things left out that are not a push:

* the offset's slow mean (first order, ``mean_time``): a walk's CoM lags its reference
  steadily (about 2 cm walking forward), and that lag moved into every foothold shortens
  every step. The mean is kept in the heading frame, so a turning walk's lag, which
  turns with the robot, is a steady one too;
* laterally, the band ``sway_time`` |v_y|: a sideways walk sways far more than a forward
  one.

Frames: world x/y (m) in and out, the heading frame (yaw of the reference, rad) inside.
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.mpc.heading_frame import rot_z


def position_lead(offset_world: np.ndarray, mean: np.ndarray, yaw: float, elapsed: float,
                  mean_time: float, sway_band: float) -> tuple[np.ndarray, np.ndarray]:
    """(lead (2,), world, m; the new mean (2,), heading frame, m) of the CoM's offset
    ``offset_world`` (2,) from its reference, ``elapsed`` s after the last update.

    ``mean_time`` (s) is the mean's time constant (0: no mean, the whole offset leads);
    ``sway_band`` (m) the lateral part that does not lead.
    """
    heading = rot_z(yaw)
    offset = heading.T @ np.asarray(offset_world, dtype=float)
    if mean_time > 0.0:
        mean = mean + (offset - mean) * min(1.0, elapsed / mean_time)
    lead = offset - mean
    lead[1] = np.sign(lead[1]) * max(abs(float(lead[1])) - sway_band, 0.0)
    return heading @ lead, mean
