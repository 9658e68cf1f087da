"""Foothold shift for the capture point's growth until touchdown (push recovery).

The linear inverted pendulum's divergent component of motion ξ = c + ċ/ω (ω = √(g/z),
c, ċ the CoM's horizontal position and velocity) obeys ξ̇ = ω (ξ − p), p the centre of
pressure. Over the stance sole both the robot and its nominal walk have the same p, so
the error of ξ against the walk's reference, e = (c − c_ref) + (ċ − v)/ω (c_ref, v the
CoM reference and the commanded velocity), grows as e^{ω t}: at the touchdown t_td ahead
it is e e^{ω t_td}, and a foothold that is to catch it moves by that much. The
foothold's own capture-point term already holds the present velocity error, and the CoM
reference follows the estimate, so the shift here is the growth e (e^{ω t_td} − 1).

Unpushed walking has an error too: the CoM sways about the straight reference every
step and lags it by the speed shortfall, and the estimated velocity is noisy; grown
six-fold, that would move every foothold by centimetres. So the error is measured from
its slow mean (``bias_time``; the mean follows only within ``deadband`` per tick, so a
push does not pull it along), only its part beyond ``deadband`` on each axis of the
heading frame counts, and the growth factor stops at ``max_growth``. Walking sideways
the CoM sways far more (±5 cm of error at 0.15 m/s, against ±2 cm walking forward), so
the lateral deadband widens by ``sway_time`` |v_y|.

Frames: world x/y (m, m/s) in, heading frame for the deadband, world x/y (m) out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class CaptureGrowth:
    """The capture-point error's deviation from its mean, and its growth to touchdown.

    Args:
        gain: share of the growth added to the foothold (0 = off, 1 = full; the MpcConfig
            field ``capture_growth_gain``). deadband (m): part of the error's deviation
            per heading axis that does not count (``capture_growth_deadband``).
        max_growth: upper bound of e^{ω t_td} (``capture_growth_max``).
        bias_time (s): time constant of the error's mean (``capture_growth_bias_time``).
        sway_time (s): lateral deadband widening per m/s of sideways command
            (``capture_growth_sway_time``).
    """

    gain: float
    deadband: float
    max_growth: float
    bias_time: float
    sway_time: float = 0.0

    def deviation(self, error: np.ndarray, bias: np.ndarray, yaw: float, elapsed: float,
                  side_speed: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(counted error (2,), world, m; the new mean (2,), heading frame, m) of the
        capture-point ``error`` (2,), world (m): its part beyond the deadband per axis of
        the heading ``yaw`` (rad) after the mean ``bias`` is taken off; the mean moves
        over the ``elapsed`` s since the last call, the innovation clipped to the
        deadband. ``side_speed``: the command's v_y (m/s, heading frame).
        """
        heading = _rot_z(yaw)
        local = heading.T @ np.asarray(error) - bias
        band = np.array([self.deadband, self.deadband + self.sway_time * abs(side_speed)])
        share = min(1.0, elapsed / self.bias_time)
        bias = bias + share * np.clip(local, -band, band)
        beyond = np.sign(local) * np.maximum(np.abs(local) - band, 0.0)
        return heading @ beyond, bias

    def shift(self, deviation: np.ndarray, omega: float, time_to_touchdown: float
              ) -> np.ndarray:
        """Foothold shift (2,), world (m): ``gain`` deviation (min(e^{ω t}, max_growth) − 1)
        of a touchdown ``time_to_touchdown`` s ahead, ω (1/s) the pendulum's."""
        growth = min(float(np.exp(omega * max(time_to_touchdown, 0.0))), self.max_growth)
        return self.gain * (growth - 1.0) * np.asarray(deviation)


def capture_error(com_xy, com_velocity_xy, com_reference_xy, velocity_reference_xy,
                  omega: float) -> np.ndarray:
    """e = (c − c_ref) + (ċ − v)/ω (2,), m: the capture point against the reference's."""
    return (np.asarray(com_xy, dtype=float) - com_reference_xy
            + (np.asarray(com_velocity_xy, dtype=float) - velocity_reference_xy) / omega)
