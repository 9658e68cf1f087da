"""The simulated IMU: MuJoCo's exact gyro, accelerometer and orientation, with NAO's errors.

* White noise and a constant bias per axis on gyro and accelerometer, a random small
  rotation on the orientation (as before: :class:`ImuNoise`).
* Gyro bias drift: a turn-on bias drawn per axis at start (std ``gyro_bias_std``) and a
  random walk (``gyro_bias_walk``, rad/s per sqrt(s) of sim time) from reading to
  reading.
* ``measures_yaw=False``: NAO's inertial board gives the torso angle about x and y only
  (AngleX, AngleY); the orientation then carries roll and pitch (Z-Y-X Euler angles
  relative to gravity) with zero yaw. The estimator must integrate yaw from the gyro.
* The orientation is relative to gravity: on a sloped floor (a tilted gravity vector
  in the simulator's floor-aligned world) ``gravity_rotation`` turns the world into the
  level frame the robot's inertial sensor knows.

The random draws of the white noise come first, in the order gyro, accelerometer,
orientation, so the readings without the drift and yaw options equal the earlier ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from nao_locomotion.parameters import ParameterError, param


@dataclass(frozen=True)
class ImuNoise:
    """IMU errors (IMU = torso axes): white noise std and constant bias per axis, the
    gyro's bias drift, whether the orientation carries yaw, and the seed of the
    sensor-noise generator (noise is reproducible)."""

    gyro_noise_std: float = param(0.002, "rad/s", "gyro white noise std", 0.0, 1.0)
    gyro_bias: tuple[float, ...] = param((0.0, 0.0, 0.0), "rad/s", "constant gyro bias "
                                         "(x, y, z)", -1.0, 1.0)
    accel_noise_std: float = param(0.02, "m/s^2", "accelerometer white noise std",
                                   0.0, 10.0)
    accel_bias: tuple[float, ...] = param((0.0, 0.0, 0.0), "m/s^2", "constant "
                                          "accelerometer bias", -5.0, 5.0)
    orientation_noise_std: float = param(0.001, "rad", "orientation noise (random rotation "
                                         "vector std)", 0.0, 0.5)
    gyro_bias_std: float = param(0.0, "rad/s", "std of the turn-on gyro bias per axis "
                                 "(drawn at reset)", 0.0, 1.0)
    gyro_bias_walk: float = param(0.0, "rad/s/sqrt(s)", "random walk of the gyro bias",
                                  0.0, 1.0)
    measures_yaw: bool = param(True, "", "the IMU orientation includes yaw (false: roll "
                               "and pitch only, as NAO's)")
    noise_seed: int = param(0, "", "seed of the sensor-noise generator", 0, 2**31 - 1)

    def __post_init__(self):
        if len(self.gyro_bias) != 3 or len(self.accel_bias) != 3:
            raise ParameterError("gyro_bias and accel_bias need 3 values")

    @classmethod
    def none(cls) -> ImuNoise:
        """Noise-free, unbiased sensors."""
        return cls(gyro_noise_std=0.0, accel_noise_std=0.0, orientation_noise_std=0.0)


def level_quaternion(quat_wxyz: np.ndarray) -> np.ndarray:
    """The rotation with the roll and pitch of ``quat_wxyz`` (Z-Y-X Euler) and zero yaw."""
    # Python floats and math: numpy's scalar functions are slow on single numbers.
    w, x, y, z = (float(c) for c in quat_wxyz)
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(min(max(2.0 * (w * y - z * x), -1.0), 1.0))
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    return np.array([cr * cp, sr * cp, cr * sp, -sr * sp])


class ImuSensor:
    """``reset()``, ``read(gyro, accel, quat_wxyz, t) -> (gyro, accel, quat_wxyz)``."""

    def __init__(self, noise: ImuNoise, gravity_rotation: np.ndarray | None = None):
        self.noise = noise
        self.gravity_rotation = gravity_rotation  # quaternion wxyz world -> level, or None
        self._rng = np.random.default_rng(noise.noise_seed)
        self._drift_rng = np.random.default_rng([noise.noise_seed, 1])
        self._gyro_bias = np.array(noise.gyro_bias, dtype=float)
        self._accel_bias = np.array(noise.accel_bias, dtype=float)
        self.reset()

    def reset(self) -> None:
        n = self.noise
        self.drift = (n.gyro_bias_std * self._drift_rng.standard_normal(3)
                      if n.gyro_bias_std else np.zeros(3))
        self._t_last: float | None = None

    def read(self, gyro: np.ndarray, accel: np.ndarray, quat: np.ndarray, t: float):
        n = self.noise
        if n.gyro_noise_std or any(n.gyro_bias):
            gyro = gyro + (self._gyro_bias
                           + n.gyro_noise_std * self._rng.standard_normal(3))
        if n.accel_noise_std or any(n.accel_bias):
            accel = accel + (self._accel_bias
                             + n.accel_noise_std * self._rng.standard_normal(3))
        if n.orientation_noise_std:
            rot = np.array([1.0, 0.0, 0.0, 0.0])
            mujoco.mju_quatIntegrate(
                rot, n.orientation_noise_std * self._rng.standard_normal(3), 1.0)
            noisy = np.zeros(4)
            mujoco.mju_mulQuat(noisy, quat, rot)
            quat = noisy
        if n.gyro_bias_walk and self._t_last is not None and t > self._t_last:
            self.drift = self.drift + n.gyro_bias_walk * math.sqrt(t - self._t_last) * (
                self._drift_rng.standard_normal(3))
        self._t_last = t
        if n.gyro_bias_std or n.gyro_bias_walk:
            gyro = gyro + self.drift
        if self.gravity_rotation is not None:
            level = np.zeros(4)
            mujoco.mju_mulQuat(level, self.gravity_rotation, quat)
            quat = level
        if not n.measures_yaw:
            quat = level_quaternion(quat)
        return gyro, accel, quat
