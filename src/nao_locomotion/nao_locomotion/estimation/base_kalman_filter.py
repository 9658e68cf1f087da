"""Linear Kalman filter on base position, base velocity and sole positions (world frame).

In the manner of the MIT Cheetah 3 / Bloesch legged-robot estimators, with the base
orientation taken as known (from the IMU):

* state ``x = [p (3), v (3), s_left (3), s_right (3)]``: torso origin position and
  velocity, and the two sole-frame origins, all world frame (m, m/s);
* process: ``p += v dt + a dt^2 / 2``, ``v += a dt`` with ``a = R f + g`` from the
  accelerometer's specific force ``f`` (torso axes); soles do not move, with a small
  random walk in stance (slip) and a large one in swing, so a swinging sole's state just
  follows its kinematics and is right when it lands;
* measurements per sole: its position relative to the torso from leg kinematics,
  ``s_i - p = R r_i`` (always, noise ``kinematic_position_noise``); in stance also the
  base velocity implied by a static contact point ``c_i`` of that sole (the centre of
  pressure: the point a rolling foot turns about), ``v = -R (w x r_c + r_dot_c)``, and
  the base height that puts that point on the floor, ``p_z = -(R r_c)_z``.

Horizontal position is observable only through integration (it drifts slowly, as in
every proprioceptive estimator); height is anchored by the stance soles on z = 0.
Without a centre of pressure (unloaded sole, no torque measurement) the contact point
is the sole frame's origin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_I3 = np.eye(3)
_I12 = np.eye(12)
_P_ROWS, _V_COLS = np.arange(0, 3), np.arange(3, 6)
_DIAG = np.arange(12)


@dataclass(frozen=True)
class KalmanNoise:
    """Noise levels (standard deviations).

    Attributes:
        accel: accelerometer white noise density driving v (m/s^2/sqrt(Hz)).
        position: extra random walk of the base position (m/sqrt(s)).
        stance_foot: random walk of a sole in stance, slip (m/sqrt(s)).
        swing_foot: random walk of a sole in swing (m/sqrt(s)).
        kinematic_position: sole position relative to the torso (m).
        kinematic_velocity: base velocity implied by a stance sole (m/s).
        foot_height: height of a stance sole's contact point above the floor (m).
    """

    accel: float
    position: float
    stance_foot: float
    swing_foot: float
    kinematic_position: float
    kinematic_velocity: float
    foot_height: float


class BaseKalmanFilter:
    """The 12-state filter; ``predict`` then ``update`` once per sensor sample."""

    def __init__(self, noise: KalmanNoise, gravity: float = 9.81):
        self.noise = noise
        self.gravity = np.array([0.0, 0.0, -gravity])
        self.x = np.zeros(12)
        self.P = np.eye(12)
        self._models: dict[tuple[bool, bool], tuple[np.ndarray, np.ndarray]] = {}
        # predict's A and Q, refilled per call; Q's diagonal per unit dt by stance pattern.
        self._transition = np.eye(12)
        self._process_noise = np.zeros((12, 12))
        self._process_rates = {
            (left, right): np.repeat([noise.position**2, noise.accel**2,
                                      (noise.stance_foot if left else noise.swing_foot)**2,
                                      (noise.stance_foot if right else noise.swing_foot)**2], 3)
            for left in (False, True) for right in (False, True)}

    def initialize(self, position: np.ndarray, soles_world: np.ndarray,
                   position_std: float = 1e-3, velocity_std: float = 0.05) -> None:
        """Start at ``position`` (m), at rest, soles at ``soles_world`` (2, 3)."""
        self.x = np.concatenate([position, np.zeros(3), soles_world[0], soles_world[1]])
        self.P = np.diag(np.concatenate([np.full(3, position_std**2),
                                         np.full(3, velocity_std**2),
                                         np.full(6, position_std**2)]))

    @property
    def position(self) -> np.ndarray:
        return self.x[0:3].copy()

    @property
    def velocity(self) -> np.ndarray:
        return self.x[3:6].copy()

    @property
    def soles(self) -> np.ndarray:
        return self.x[6:12].reshape(2, 3).copy()

    def predict(self, specific_force_world: np.ndarray, dt: float,
                stance: np.ndarray) -> None:
        """Propagate by ``dt`` (s) with the specific force ``R f`` (m/s^2, world)."""
        a = specific_force_world + self.gravity
        self.x[0:3] += self.x[3:6] * dt + 0.5 * a * dt * dt
        self.x[3:6] += a * dt
        A = self._transition
        A[_P_ROWS, _V_COLS] = dt
        Q = self._process_noise
        Q[_DIAG, _DIAG] = self._process_rates[(bool(stance[0]), bool(stance[1]))] * dt
        self.P = A @ self.P @ A.T + Q

    def update(self, rel_soles_world: np.ndarray, base_velocity_from_sole: np.ndarray,
               base_height_from_sole: np.ndarray, stance: np.ndarray) -> None:
        """Fuse the kinematic measurements of one sample.

        Args:
            rel_soles_world: (2, 3) sole positions relative to the torso, world axes (m).
            base_velocity_from_sole: (2, 3) base velocity each sole's contact point
                implies if static (m/s, world).
            base_height_from_sole: (2,) base height that puts each sole's contact point
                on the floor (m).
            stance: (2,) bool, which soles are in stance.
        """
        H, R = self._measurement_model(bool(stance[0]), bool(stance[1]))
        ys = []
        for i in range(2):
            ys.append(rel_soles_world[i])
            if stance[i]:
                ys.append(base_velocity_from_sole[i])
                ys.append(base_height_from_sole[i:i + 1])
        y = np.concatenate(ys)
        innovation = y - H @ self.x
        S = H @ self.P @ H.T + R
        K = np.linalg.solve(S, H @ self.P).T
        self.x = self.x + K @ innovation
        ikh = _I12 - K @ H
        # Joseph form: keeps P symmetric positive definite over long runs.
        self.P = ikh @ self.P @ ikh.T + K @ R @ K.T

    def _measurement_model(self, left: bool, right: bool) -> tuple[np.ndarray, np.ndarray]:
        """H and R of one sample's measurements for the stance pattern (cached)."""
        key = (left, right)
        cached = self._models.get(key)
        if cached is not None:
            return cached
        n = self.noise
        rows, rs = [], []
        for i, stance in enumerate(key):
            h = np.zeros((3, 12))
            h[:, 0:3] = -_I3
            h[:, 6 + 3 * i:9 + 3 * i] = _I3
            rows.append(h)
            rs.append(np.full(3, n.kinematic_position**2))
            if stance:
                hv = np.zeros((3, 12))
                hv[:, 3:6] = _I3
                rows.append(hv)
                rs.append(np.full(3, n.kinematic_velocity**2))
                hz = np.zeros((1, 12))
                hz[0, 2] = 1.0
                rows.append(hz)
                rs.append(np.array([n.foot_height**2]))
        cached = (np.vstack(rows), np.diag(np.concatenate(rs)))
        self._models[key] = cached
        return cached
