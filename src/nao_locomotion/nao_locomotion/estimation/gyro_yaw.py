"""Torso yaw integrated from the gyro, for an IMU that measures roll and pitch only (NAO).

With Z-Y-X Euler angles (yaw psi, pitch theta, roll phi) of the torso and the gyro's
body rates ``w`` (torso axes), ``psi' = (sin phi w_y + cos phi w_z) / cos theta``,
integrated with the trapezoidal rule between samples. Yaw is unobservable from
proprioception: the estimate drifts by the integrated gyro bias. The reported bound
``yaw_std`` grows as ``bias_std * t`` (s since the start) plus the white-noise random
walk ``rate_noise * sqrt(t)``.
"""

from __future__ import annotations

import math

import numpy as np


def roll_pitch(R: np.ndarray) -> tuple[float, float]:
    """Roll and pitch (rad, Z-Y-X Euler) of rotation matrix ``R`` (body -> world)."""
    r20, r21, r22 = R[2].tolist()
    return math.atan2(r21, r22), math.asin(min(max(-r20, -1.0), 1.0))


def yaw_rotation(psi: float) -> np.ndarray:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class GyroYaw:
    """``reset()``; ``step(R_level, omega, t) -> R`` with the integrated yaw.

    Args:
        bias_std: assumed gyro bias uncertainty (rad/s), for ``yaw_std``.
        rate_noise: gyro white noise density (rad/s/sqrt(Hz)), for ``yaw_std``.
    """

    def __init__(self, bias_std: float, rate_noise: float):
        self.bias_std = bias_std
        self.rate_noise = rate_noise
        self.reset()

    def reset(self) -> None:
        self.yaw = 0.0
        self._rate: float | None = None
        self._t: float | None = None
        self._t0: float | None = None

    @property
    def yaw_std(self) -> float:
        """Bound (1 sigma, rad) of the yaw drift since the start."""
        if self._t is None or self._t0 is None:
            return 0.0
        t = self._t - self._t0
        return float(np.hypot(self.bias_std * t, self.rate_noise * math.sqrt(t)))

    def step(self, R_level: np.ndarray, omega: np.ndarray, t: float) -> np.ndarray:
        """Torso orientation (3, 3) from the roll/pitch-only ``R_level`` (zero yaw) and
        the gyro ``omega`` (rad/s, torso axes) at ``t`` (s)."""
        roll, pitch = roll_pitch(R_level)
        _, wy, wz = np.asarray(omega, dtype=float).tolist()
        rate = (math.sin(roll) * wy + math.cos(roll) * wz) / max(math.cos(pitch), 1e-3)
        if self._t is None:
            self._t0 = t
        elif t > self._t:
            self.yaw += 0.5 * (rate + self._rate) * (t - self._t)
        self._rate, self._t = rate, t
        return yaw_rotation(self.yaw) @ R_level
