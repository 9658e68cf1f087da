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

Beyond the deadband the walk's own sway still reaches a few centimetres (up to 3.7 cm
for three ticks in 45 unpushed walks, nao, seeds 0–2) and the estimated velocity spikes
for a tick at impacts (up to 9.6 cm of error); grown up to ×9, those threw footholds and
robots. So the growth acts only once a push is detected: the counted error has stayed at
or above ``trigger`` for ``onset`` s (pushes of 15–30 N while walking: 4–9 cm for 0.1 s,
detected 0.1–0.2 s after the push began). It keeps acting for ``hold`` s after the last
detection (the swing in progress and the recovery steps after it), then its share falls
linearly to 0 over ``decay`` s.

Frames: world x/y (m, m/s) in, heading frame for the deadband, world x/y (m) out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from nao_locomotion.mpc.heading_frame import rot_z


@dataclass
class GrowthMemory:
    """What the growth term remembers between ticks.

    Attributes:
        bias: the capture-point error's mean (2,), heading frame (m).
        over: time (s) the counted error has stood at or above the trigger, −1 when below.
        quiet: time (s) since a push was last detected (inf: none since the reset).
    """

    bias: np.ndarray = field(default_factory=lambda: np.zeros(2))
    over: float = -1.0
    quiet: float = math.inf

    def copy(self) -> GrowthMemory:
        return GrowthMemory(self.bias.copy(), self.over, self.quiet)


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
        trigger (m), onset (s), hold (s), decay (s): the push detection
            (``capture_growth_trigger``, ``_onset``, ``_hold``, ``_decay``); trigger 0 and
            onset 0: every counted error acts.
    """

    gain: float
    deadband: float
    max_growth: float
    bias_time: float
    sway_time: float = 0.0
    trigger: float = 0.0
    onset: float = 0.0
    hold: float = 0.0
    decay: float = 0.0

    def deviation(self, error: np.ndarray, memory: GrowthMemory, yaw: float, elapsed: float,
                  side_speed: float = 0.0) -> tuple[np.ndarray, GrowthMemory]:
        """(acting error (2,), world, m; the new memory) of the capture-point ``error``
        (2,), world (m): its part beyond the deadband per axis of the heading ``yaw``
        (rad) after the mean is taken off, times the push gate's share (0..1); the mean
        moves over the ``elapsed`` s since the last call, the innovation clipped to the
        deadband. ``side_speed``: the command's v_y (m/s, heading frame).
        """
        heading = rot_z(yaw)
        local = heading.T @ np.asarray(error) - memory.bias
        band = np.array([self.deadband, self.deadband + self.sway_time * abs(side_speed)])
        share = min(1.0, elapsed / self.bias_time)
        beyond = np.sign(local) * np.maximum(np.abs(local) - band, 0.0)
        if float(np.linalg.norm(beyond)) >= self.trigger:
            over = 0.0 if memory.over < 0.0 else memory.over + elapsed
        else:
            over = -1.0
        quiet = 0.0 if over >= self.onset - 1e-9 else memory.quiet + elapsed
        bias = memory.bias + share * np.clip(local, -band, band)
        return heading @ (self._gate(quiet) * beyond), GrowthMemory(bias, over, quiet)

    def gate(self, memory: GrowthMemory) -> float:
        """The push gate's share (0..1) in ``memory``: 1 from a detected push until
        ``hold`` after it, then falling to 0 over ``decay``."""
        return self._gate(memory.quiet)

    def _gate(self, quiet: float) -> float:
        """The growth's share (0..1) ``quiet`` s after the last detected push."""
        late = quiet - self.hold
        if late <= 0.0:
            return 1.0
        return max(0.0, 1.0 - late / self.decay) if self.decay > 0.0 else 0.0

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
