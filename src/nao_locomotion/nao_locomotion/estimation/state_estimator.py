"""The base state estimator: IMU orientation + contact detection + leg-kinematics KF.

``StateEstimator.step(observation, t)`` takes one synchronised sensor sample (IMU,
joint states, the two sole normal forces, all measured at ``t``) and returns the
estimated base state. It never uses ground truth. Frames: world is z-up with the floor
at z = 0; the base is the torso frame; the IMU frame is fixed on the torso.

* orientation: the IMU's orientation quaternion (rotated to the torso frame); with
  ``yaw_source: gyro`` (an IMU that gives roll and pitch only, as NAO's) its roll and
  pitch with the yaw integrated from the gyro (:class:`GyroYaw`), which drifts;
  ``BaseState.yaw_std`` bounds that drift; ``auto`` (the default) integrates when the
  sample's orientation covariance says the IMU has no yaw (a yaw variance of at least
  ``UNKNOWN_YAW_VARIANCE``: the simulator's ``nao`` profile sends π²);
* angular velocity: the gyro (torso axes);
* contact: hysteresis on each sole's normal force (:class:`ContactDetector`);
* position and linear velocity: :class:`BaseKalmanFilter`, driven by the accelerometer,
  corrected by the kinematics of the soles (pinocchio forward kinematics from the
  measured joint angles), stance soles static on the floor; each stance sole's
  centre of pressure (from the measured sole torques) is the point taken as static and
  on the floor, so a foot rolling on its edge does not read as base motion.

The first sample (and the first after a gap longer than ``max_sample_gap``, a clock
that went back, or a stance sole's kinematics jumping by ``max_kinematic_jump``: the
robot was moved) initialises the filter at rest, the lowest sole on the floor and the
soles' midpoint above ``initial_feet_center`` (world x, y).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from nao_locomotion.estimation.base_kalman_filter import BaseKalmanFilter, KalmanNoise
from nao_locomotion.estimation.contact_detector import ContactDetector
from nao_locomotion.estimation.gyro_yaw import GyroYaw
from nao_locomotion.estimation.leg_kinematics import LegKinematics, MissingJointsError
from nao_locomotion.model import RobotModel, load_robot_model
from nao_locomotion.parameters import ParameterError, param

#: rad^2: an IMU orientation yaw variance from which on the IMU is taken to have no yaw.
UNKNOWN_YAW_VARIANCE = 1.0


def _yaw_unknown(covariance) -> bool:
    return covariance is not None and float(np.asarray(covariance)[2, 2]) >= UNKNOWN_YAW_VARIANCE

@dataclass(frozen=True)
class EstimatorParams:
    """Contact hysteresis, Kalman filter noise, restart rules (units, ranges on the fields).

    Raises:
        ParameterError: ``contact_off_force`` not below ``contact_on_force``.
    """

    contact_on_force: float = param(12.0, "N", "normal force above which a sole enters "
                                    "contact", 0.0, 200.0)
    contact_off_force: float = param(6.0, "N", "normal force below which a sole leaves "
                                     "contact (below contact_on_force)", 0.0, 200.0)
    accel_noise: float = param(1.0, "m/s^2/sqrt(Hz)", "accelerometer noise density",
                               1e-4, 100.0)
    position_process_noise: float = param(1e-3, "m/sqrt(s)", "random walk of the base "
                                          "position", 0.0, 1.0)
    stance_foot_noise: float = param(2e-3, "m/sqrt(s)", "random walk of a stance sole "
                                     "(slip)", 1e-6, 1.0)
    swing_foot_noise: float = param(10.0, "m/sqrt(s)", "random walk of a swinging sole",
                                    1e-3, 1e3)
    kinematic_position_noise: float = param(2e-3, "m", "noise of a sole's position "
                                            "relative to the torso from kinematics",
                                            1e-6, 1.0)
    kinematic_velocity_noise: float = param(0.03, "m/s", "noise of the base velocity "
                                            "implied by a static stance sole", 1e-5, 10.0)
    foot_height_noise: float = param(3e-3, "m", "noise of a stance sole's height on the "
                                     "floor", 1e-6, 1.0)
    gravity: float = param(9.81, "m/s^2", "gravity magnitude", 0.0, 20.0)
    max_sample_gap: float = param(0.1, "s", "a gap between samples longer than this "
                                  "restarts the filter", 1e-3, 10.0)
    max_kinematic_jump: float = param(0.05, "m", "a stance sole whose kinematics jumps this "
                                      "far from its estimate in one sample restarts the "
                                      "filter (the robot was moved, e.g. a simulator reset)",
                                      0.005, 10.0)
    initial_feet_center: tuple[float, ...] = param((0.0, 0.0), "m", "world x, y of the "
                                                   "soles' midpoint when the filter starts")
    yaw_source: str = param("auto", "", "imu: the IMU orientation's yaw; gyro: integrate "
                            "yaw from the gyro (an IMU without yaw, as NAO's); auto: gyro "
                            "when the IMU's orientation covariance gives its yaw as unknown "
                            "(variance >= 1 rad^2, the simulator's nao profile), else imu",
                            choices=("imu", "gyro", "auto"))
    gyro_bias_std: float = param(0.001, "rad/s", "yaw_source gyro: assumed gyro bias "
                                 "uncertainty, for the reported yaw drift bound", 0.0, 1.0)
    gyro_noise_density: float = param(0.002, "rad/s/sqrt(Hz)", "yaw_source gyro: gyro white "
                                      "noise density, for the reported yaw drift bound",
                                      0.0, 1.0)

    def __post_init__(self):
        if not self.contact_off_force < self.contact_on_force:
            raise ParameterError(
                f"contact_off_force ({self.contact_off_force} N) must be below "
                f"contact_on_force ({self.contact_on_force} N)")
        if len(self.initial_feet_center) != 2:
            raise ParameterError("initial_feet_center needs 2 values (x, y)")


@dataclass(frozen=True)
class EstimatorObservation:
    """One synchronised sensor sample.

    Attributes:
        joint_names: names of ``joint_positions``/``joint_velocities`` (motor joints).
        joint_positions: rad.
        joint_velocities: rad/s, or None when not measured.
        imu_orientation: IMU frame in world, quaternion (x, y, z, w).
        imu_angular_velocity: gyro, rad/s, IMU axes.
        imu_linear_acceleration: accelerometer specific force, m/s^2, IMU axes
            (reads +g upward at rest).
        sole_normal_force: (2,) measured normal force at the left and right sole (N).
        orientation_covariance: (3, 3) of the IMU orientation (rad^2), or None.
        sole_torque: (2, 2) measured torque x, y about each sole origin (N·m, sole
            frame), giving the centre of pressure; None uses the sole origins.
    """

    joint_names: tuple[str, ...]
    joint_positions: np.ndarray
    joint_velocities: np.ndarray | None
    imu_orientation: np.ndarray
    imu_angular_velocity: np.ndarray
    imu_linear_acceleration: np.ndarray
    sole_normal_force: np.ndarray
    orientation_covariance: np.ndarray | None = None
    sole_torque: np.ndarray | None = None


@dataclass(frozen=True)
class BaseState:
    """The estimate at time ``t`` (s). Torso in world; twists in the named axes.

    ``yaw_std`` (rad) bounds the drift of a gyro-integrated yaw (0 with the IMU's yaw);
    ``orientation_covariance`` (rad²) is the IMU's, its yaw row and column then replaced
    by ``yaw_std``² (what the odometry's pose covariance reports). ``valid`` is False
    (and ``reason`` says why) when the sample was refused; the other fields then hold
    the last valid estimate (or zeros before the first). ``restarted`` marks a sample
    that (re)initialised the filter.
    """

    t: float
    valid: bool
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    orientation: np.ndarray = field(default_factory=lambda: np.array([0.0, 0, 0, 1]))
    linear_velocity_world: np.ndarray = field(default_factory=lambda: np.zeros(3))
    linear_velocity_torso: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_velocity_torso: np.ndarray = field(default_factory=lambda: np.zeros(3))
    contact: np.ndarray = field(default_factory=lambda: np.ones(2, dtype=bool))
    sole_normal_force: np.ndarray = field(default_factory=lambda: np.zeros(2))
    soles_world: np.ndarray = field(default_factory=lambda: np.zeros((2, 3)))
    position_covariance: np.ndarray = field(default_factory=lambda: np.eye(3))
    velocity_covariance_world: np.ndarray = field(default_factory=lambda: np.eye(3))
    velocity_covariance_torso: np.ndarray = field(default_factory=lambda: np.eye(3))
    orientation_covariance: np.ndarray | None = None
    yaw_std: float = 0.0
    reason: str = ""
    restarted: bool = False


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of two (2, 3) arrays, or of one (3,) row with each of b's.

    Plain floats: numpy costs a microsecond per operation on arrays this small.
    """
    rows_a = a.tolist()
    if not isinstance(rows_a[0], list):
        rows_a = [rows_a, rows_a]
    return np.array([[ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx]
                     for (ax, ay, az), (bx, by, bz) in zip(rows_a, b.tolist(), strict=True)])


def rotation_from_quaternion(q_xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = (float(c) for c in q_xyzw)
    return np.array(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix())


def quaternion_from_rotation(R: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) with w >= 0.

    ``R`` goes to pinocchio column-major: eigenpy 3.13 (pinocchio 4.1) copies a
    row-major (numpy's default) matrix for ``Quaternion(R)`` and never frees the copy,
    80 bytes per call (the state estimator's whole memory growth, issue 16).
    """
    q = np.array(pin.Quaternion(np.asfortranarray(R, dtype=float)).coeffs())
    return -q if q[3] < 0 else q


class StateEstimator:
    """Base pose and twist from proprioception; ``reset()`` and ``step(obs, t)``."""

    def __init__(self, params: EstimatorParams | None = None, robot: RobotModel | None = None):
        self.params = p = params or EstimatorParams()
        self.kinematics = LegKinematics(robot if robot is not None else load_robot_model())
        self.contacts = ContactDetector(p.contact_on_force, p.contact_off_force)
        self.gyro_yaw = (GyroYaw(p.gyro_bias_std, p.gyro_noise_density)
                         if p.yaw_source != "imu" else None)
        self.filter = BaseKalmanFilter(KalmanNoise(
            accel=p.accel_noise, position=p.position_process_noise,
            stance_foot=p.stance_foot_noise, swing_foot=p.swing_foot_noise,
            kinematic_position=p.kinematic_position_noise,
            kinematic_velocity=p.kinematic_velocity_noise,
            foot_height=p.foot_height_noise), gravity=p.gravity)
        self._sole_lower = self.kinematics.sole_lower.tolist()
        self._sole_upper = self.kinematics.sole_upper.tolist()
        self.reset()

    def reset(self) -> None:
        """Forget everything; the next valid sample initialises the filter."""
        self.contacts.reset()
        if self.gyro_yaw is not None:
            self.gyro_yaw.reset()
        self._t_last: float | None = None
        self._last = BaseState(t=0.0, valid=False, reason="no sample yet")

    def step(self, obs: EstimatorObservation, t: float) -> BaseState:
        """Fuse the sample measured at ``t`` (s); return the estimate at ``t``."""
        problem = self._check(obs)
        if problem:
            return self._refuse(t, problem)
        if self._t_last is not None and t <= self._t_last:
            if t > self._t_last - 1e-9:
                return self._refuse(t, f"sample at {t:.6f} s repeats the last one")
            self.reset()
        try:
            r, r_dot, r_sole, w_sole = self.kinematics.sole_motion(
                obs.joint_names, obs.joint_positions, obs.joint_velocities)
        except MissingJointsError as exc:
            return self._refuse(t, str(exc))
        t_last = self._t_last
        restart = t_last is None or t - t_last > self.params.max_sample_gap
        if restart:
            self.contacts.reset()
        stance = self.contacts.step(obs.sole_normal_force, t)
        R_ti = self.kinematics.R_torso_imu
        R = rotation_from_quaternion(obs.imu_orientation) @ R_ti.T
        omega = R_ti @ np.asarray(obs.imu_angular_velocity, dtype=float)
        gyro_yaw = self.gyro_yaw if (self.params.yaw_source == "gyro" or _yaw_unknown(
            obs.orientation_covariance)) else None
        if gyro_yaw is not None:
            R = gyro_yaw.step(R, omega, t)
        f_torso = R_ti @ np.asarray(obs.imu_linear_acceleration, dtype=float)
        rel_world = r @ R.T
        # The contact point: the centre of pressure, a material point of the sole.
        arm = np.einsum("kij,kj->ki", r_sole, self._centres_of_pressure(obs))
        r_c = r + arm
        r_c_dot = r_dot + _cross(w_sole, arm)
        v_from_sole = -(_cross(omega, r_c) + r_c_dot) @ R.T
        height_from_sole = -(r_c @ R.T)[:, 2]
        kf = self.filter
        if t_last is not None and not restart:
            kf.predict(R @ f_torso, t - t_last, stance)
            offset = kf.x[6:12].reshape(2, 3) - kf.x[0:3] - rel_world
            jump = np.sqrt(np.add.reduce(offset * offset, axis=1)).tolist()
            restart = any(loaded and d > self.params.max_kinematic_jump
                          for loaded, d in zip(stance.tolist(), jump, strict=True))
        if restart:
            kf.initialize(self._initial_position(rel_world, stance), np.zeros((2, 3)))
            kf.x[6:12] = (kf.x[0:3] + rel_world).ravel()
        kf.update(rel_world, v_from_sole, height_from_sole, stance)
        self._t_last = t
        Pv = kf.P[3:6, 3:6]
        orientation_cov = (None if obs.orientation_covariance is None
                           else np.asarray(obs.orientation_covariance, dtype=float).copy())
        yaw_std = 0.0 if gyro_yaw is None else gyro_yaw.yaw_std
        if gyro_yaw is not None and orientation_cov is not None:
            # The yaw is the integrated one, not the IMU's (which may have none).
            orientation_cov[2, :] = orientation_cov[:, 2] = 0.0
            orientation_cov[2, 2] = yaw_std ** 2
        self._last = BaseState(
            t=t, valid=True, position=kf.position,
            orientation=quaternion_from_rotation(R),
            linear_velocity_world=kf.velocity, linear_velocity_torso=R.T @ kf.velocity,
            angular_velocity_torso=omega, contact=stance,
            sole_normal_force=np.asarray(obs.sole_normal_force, dtype=float).copy(),
            soles_world=kf.soles, position_covariance=kf.P[0:3, 0:3].copy(),
            velocity_covariance_world=Pv.copy(), velocity_covariance_torso=R.T @ Pv @ R,
            orientation_covariance=orientation_cov,
            yaw_std=yaw_std,
            restarted=restart)
        return self._last

    def _centres_of_pressure(self, obs: EstimatorObservation) -> np.ndarray:
        """(2, 3) centre of pressure per sole in its frame (z = 0), inside the sole."""
        cop = np.zeros((2, 3))
        if obs.sole_torque is None:
            return cop
        forces = np.asarray(obs.sole_normal_force, dtype=float).tolist()
        torques = np.asarray(obs.sole_torque, dtype=float).reshape(2, 2).tolist()
        lower, upper = self._sole_lower, self._sole_upper
        for i, (force, (tx, ty)) in enumerate(zip(forces, torques, strict=True)):
            if force > self.params.contact_off_force:
                cop[i, 0] = min(max(-ty / force, lower[i][0]), upper[i][0])
                cop[i, 1] = min(max(tx / force, lower[i][1]), upper[i][1])
        return cop

    def _initial_position(self, rel_world: np.ndarray, stance: np.ndarray) -> np.ndarray:
        center = np.asarray(self.params.initial_feet_center, dtype=float)
        feet = rel_world[stance] if np.any(stance) else rel_world
        p = np.zeros(3)
        p[:2] = center - feet[:, :2].mean(axis=0)
        p[2] = -np.min(rel_world[:, 2])
        return p

    def _refuse(self, t: float, reason: str) -> BaseState:
        return replace(self._last, t=t, valid=False, reason=reason)

    @staticmethod
    def _check(obs: EstimatorObservation) -> str:
        arrays = {"joint positions": obs.joint_positions,
                  "IMU orientation": obs.imu_orientation,
                  "gyro": obs.imu_angular_velocity,
                  "accelerometer": obs.imu_linear_acceleration,
                  "sole forces": obs.sole_normal_force}
        if obs.joint_velocities is not None:
            arrays["joint velocities"] = obs.joint_velocities
        if obs.sole_torque is not None:
            arrays["sole torques"] = obs.sole_torque
        flat = [np.ravel(np.asarray(value, dtype=float)) for value in arrays.values()]
        # One test for the whole sample; the loop only names the culprit.
        if not np.isfinite(np.concatenate(flat)).all():
            for name, values in zip(arrays, flat, strict=True):
                if not np.isfinite(values).all():
                    return f"non-finite {name}"
        if len(obs.joint_positions) != len(obs.joint_names):
            return "joint positions and names differ in length"
        if obs.joint_velocities is not None and len(obs.joint_velocities) != len(
                obs.joint_names):
            return "joint velocities and names differ in length"
        norm = math.sqrt(sum(c * c for c in np.ravel(obs.imu_orientation).tolist()))
        if not 0.9 < norm < 1.1:
            return f"IMU quaternion norm {norm:.3g} is not 1"
        return ""
