"""NAO's joint sensors: magnetic rotary encoders at the joint output, no tachometer.

* Position: quantised to the encoder's resolution, ``2 pi / 2^bits`` (12 bits: 0.088°,
  1.53 mrad), ``q_m = step * round(q / step)``.
* Velocity: NAO does not measure it; the robot (and its motor boards) differentiate
  positions: ``v_m(t) = (q_m(t) - q_m(t - window)) / window``, the window being one DCM
  cycle (10 ms) by default. Its step is ``step / window`` (0.15 rad/s at 10 ms) and it
  lags the true speed by half a window.

``record(q)`` takes the true positions every physics step; before a window of history
exists the oldest sample stands in for the missing ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.parameters import param


@dataclass(frozen=True)
class EncoderParams:
    """Joint encoders (units, ranges and meanings on the fields)."""

    encoder_bits: int = param(0, "bit", "joint encoder resolution per turn (NAO: 12); 0: "
                              "exact positions and velocities", 0, 24)
    velocity_window: float = param(0.01, "s", "encoders: window over which joint "
                                   "velocities are differentiated (a whole number of "
                                   "physics steps; NAO's DCM cycle is 10 ms)", 0.001, 0.1)


class JointEncoders:
    """Quantised positions and differentiated velocities from the true ones."""

    def __init__(self, params: EncoderParams, n_joints: int, dt: float):
        self.params = params
        self.step = 2.0 * np.pi / 2**params.encoder_bits
        self.window_steps = max(1, round(params.velocity_window / dt))
        self.window = self.window_steps * dt
        self._history = np.zeros((self.window_steps + 1, n_joints))
        self._head = 0
        self._count = 0
        self.q = np.zeros(n_joints)
        self.v = np.zeros(n_joints)

    def reset(self) -> None:
        self._count = 0

    def quantise(self, q: np.ndarray) -> np.ndarray:
        return self.step * np.rint(q / self.step)  # np.round's own rounding, a ufunc

    def record(self, q: np.ndarray) -> None:
        """Take the true positions (rad) of the next physics step."""
        self._head = (self._head + 1) % len(self._history)
        quantised = self.quantise(q)
        if self._count == 0:
            self._history[:] = quantised
        else:
            self._history[self._head] = quantised
        self._count += 1
        oldest = self._history[(self._head + 1) % len(self._history)]
        self.q = quantised
        self.v = (quantised - oldest) / self.window

    def position(self) -> np.ndarray:
        """Quantised positions (rad) of the latest step."""
        return self.q.copy()

    def velocity(self) -> np.ndarray:
        """Velocity (rad/s) over the last window from the quantised positions."""
        return self.v.copy()
