"""The simulated NAO: MuJoCo physics, the low level at every step, sensors, pushes.

Timing. One :meth:`Simulator.step` is one physics step starting at ``t``: the low
level reads the state at ``t``, the torques act over ``[t, t + dt]``. The contact
forces, accelerometer and motor efforts of ``t`` are known only once that step is
solved, so the observation of ``t`` is complete after the step that starts at ``t``;
:attr:`Simulator.time` is that observation's time. A command taken after the
observation of ``t`` therefore acts from ``t + dt`` (one physics step of latency),
plus the low level's ``transport_delay``. Time counts integer steps and never goes
back, also across :meth:`reset`.

Between the low level and the joints sit the drives (:mod:`drives`: motor model and
gearbox play); the joint sensors (:mod:`joint_encoders`), IMU (:mod:`imu_sensor`) and
FSRs (:mod:`fsr_errors`) add NAO's measurement errors; :mod:`plant_errors` makes the
robot and floor differ from the URDF. All of them are off in :class:`SimParams`'
defaults (the ``ideal`` profile, see :mod:`profiles`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from nao_locomotion.model.nao_description import FSR_FRAMES, MOTOR_JOINTS, SOLE_FRAMES
from nao_locomotion.model.robot_model import NOMINAL_JOINT_ANGLES, load_robot_model
from nao_locomotion.parameters import ParameterError, param
from nao_locomotion.sim.drives import Drives, PlayParams
from nao_locomotion.sim.fsr import FsrArray, contact_wrench, sole_contacts
from nao_locomotion.sim.fsr_errors import FsrErrorParams, FsrErrors
from nao_locomotion.sim.imu_sensor import ImuNoise, ImuSensor
from nao_locomotion.sim.joint_encoders import EncoderParams, JointEncoders
from nao_locomotion.sim.low_level import LowLevelController, LowLevelParams, MotorState
from nao_locomotion.sim.motor_model import MotorParams
from nao_locomotion.sim.mujoco_model import ModelOptions, NaoMjModel
from nao_locomotion.sim.plant_errors import gravity_rotation

__all__ = ["ImuNoise", "SimMeasurement", "SimParams", "Simulator"]


@dataclass(frozen=True)
class SimParams:
    """Simulator parameters: the groups ``model``, ``low_level``, ``imu``, the drives'
    ``motor`` model and gearbox ``play`` (off: URDF effort limits at every speed), the
    joint ``encoders`` and ``fsr`` errors (off: exact), and the run's own (units, ranges
    and meanings on the fields)."""

    model: ModelOptions = field(default_factory=ModelOptions)
    low_level: LowLevelParams = field(default_factory=LowLevelParams)
    imu: ImuNoise = field(default_factory=ImuNoise)
    motor: MotorParams = field(default_factory=MotorParams)
    play: PlayParams = field(default_factory=PlayParams)
    encoders: EncoderParams = field(default_factory=EncoderParams)
    fsr: FsrErrorParams = field(default_factory=FsrErrorParams)
    settle_time: float = param(0.5, "s", "standing time on hold when (re)setting",
                               0.0, 10.0)
    fallen_height: float = param(0.2, "m", "torso height below which the robot has fallen",
                                 0.0, 1.0)
    fallen_tilt: float = param(1.0, "rad", "torso tilt beyond which the robot has fallen",
                               0.1, 3.2)
    push_duration: float = param(0.1, "s", "how long one /sim/external_wrench message acts",
                                 0.001, 10.0)

    def __post_init__(self):
        if self.model.contact_timeconst < 2 * self.model.timestep:
            raise ParameterError("contact_timeconst must be at least 2 timesteps")


@dataclass(frozen=True)
class SimMeasurement:
    """What the simulated robot measures at ``time`` (s, sim time), plus ground truth.

    Joint arrays are (25,) in MOTOR_JOINTS order: rad, rad/s, N·m (applied motor torque);
    ``q``/``v`` as the robot measures them, ``true_v`` the physics' joint speeds,
    ``motor_temperature`` (°C, NaN without the motor model).
    IMU in the IMU frame (torso axes): gyro rad/s, accel m/s² (specific force: +9.81 z
    when level and still), orientation quaternion (x, y, z, w) IMU -> world.
    ``sole_wrench[sole]``: (6,) from the FSRs (force z, torque x/y about the sole
    origin; the rest zero), ``fsr[sole]``: (4,) pad forces N, ``true_sole_wrench``:
    the full contact wrench, all in the sole frame.
    Ground truth torso: ``base_pos`` (m, world), ``base_quat_xyzw``, ``base_lin_vel`` and
    ``base_ang_vel`` in torso axes (m/s, rad/s). ``soles_touching``: the two feet's
    collision boxes are in contact with each other (ground truth).
    """

    time: float
    q: np.ndarray
    v: np.ndarray
    effort: np.ndarray
    true_v: np.ndarray
    motor_temperature: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    imu_quat_xyzw: np.ndarray
    fsr: dict[str, np.ndarray]
    sole_wrench: dict[str, np.ndarray]
    true_sole_wrench: dict[str, np.ndarray]
    base_pos: np.ndarray
    base_quat_xyzw: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    fallen: bool
    soles_touching: bool = False


def _xyzw(wxyz: np.ndarray) -> np.ndarray:
    return wxyz[_WXYZ_TO_XYZW]  # a copy (fancy indexing)


_WXYZ_TO_XYZW = [1, 2, 3, 0]
_BASE_QUAT_XYZW = [4, 5, 6, 3]  # of the free joint's qpos (w, x, y, z at 3..6)


class Simulator:
    """MuJoCo NAO with its low level (see the module docstring for timing)."""

    def __init__(self, params: SimParams | None = None, drive_figures: bool = True):
        """``drive_figures=False``: the drives accumulate no figures (:class:`Drives`)."""
        self.params = params or SimParams()
        self.mj = NaoMjModel(self.params.model)
        self.model = self.mj.model
        self.data = mujoco.MjData(self.model)
        self.robot = load_robot_model()
        self.dt = self.model.opt.timestep
        self.controller = LowLevelController(self.robot, self.params.low_level, self.dt)
        p = self.params
        armature = self.model.dof_armature[self.mj.motor_dof]
        self.drives = Drives(p.motor, p.play, self.mj.effort_limit, armature, drive_figures)
        if self.drives.motor is not None:
            # The motor model limits the torques; MuJoCo's control range must not.
            self.controller.torque_limit = self.drives.motor.peak_torque.copy()
            self.model.actuator_ctrllimited[:] = 0
        if self.drives.play is not None:
            self.model.actuator_ctrllimited[:] = 0
        self.encoders = (JointEncoders(p.encoders, len(MOTOR_JOINTS), self.dt)
                         if p.encoders.encoder_bits else None)
        self.fsr_errors = FsrErrors(p.fsr, p.imu.noise_seed) if p.fsr.enabled else None
        self._motor_tau = np.zeros(len(MOTOR_JOINTS))
        self._steps = 0
        self._pushes: list[tuple[int, np.ndarray]] = []
        self._sole_site = {s: self.mj.site_id[s] for s in SOLE_FRAMES}
        self._feet = [(self.mj.foot_geoms[s], self._sole_site[s]) for s in SOLE_FRAMES]
        mujoco.mj_kinematics(self.model, self.data)
        self.fsr_arrays = {}
        for sole, site in self._sole_site.items():
            rot = self.data.site_xmat[site].reshape(3, 3)
            origin = self.data.site_xpos[site]
            pads = [rot.T @ (self.data.site_xpos[self.mj.site_id[f]] - origin)
                    for f in FSR_FRAMES[sole]]
            self.fsr_arrays[sole] = FsrArray(np.array(pads))
        actuators = np.array([self.mj.actuator_id[n] for n in MOTOR_JOINTS])
        # A slice when the actuators are in MOTOR_JOINTS order (cheaper than indexing).
        self._actuators: np.ndarray | slice = (
            slice(0, len(actuators)) if np.array_equal(actuators, np.arange(len(actuators)))
            else actuators)
        adr = self.mj.sensor_adr
        self._imu_rows = [np.arange(adr[k], adr[k] + n)
                          for k, n in (("imu_gyro", 3), ("imu_accel", 3), ("imu_quat", 4))]
        tilt = gravity_rotation(self.model.opt.gravity) if self.mj.plant else None
        self.imu = ImuSensor(self.params.imu, tilt)
        self._q_t = np.zeros(self.model.nq)
        self._v_t = np.zeros(self.model.nv)
        self.reset()

    @property
    def time(self) -> float:
        """Time of the latest complete observation (s)."""
        return self._steps * self.dt

    @property
    def step_count(self) -> int:
        return self._steps

    def reset(self) -> None:
        """Standing pose, soles on the floor, settled on hold; sim time continues."""
        q = self.robot.nominal_configuration()
        mujoco.mj_resetData(self.model, self.data)
        self.mj.set_configuration(self.data, q[:3], q[3:7], NOMINAL_JOINT_ANGLES)
        self.controller.reset()
        self.drives.reset()
        if self.encoders is not None:
            self.encoders.reset()
        self._pushes.clear()
        self.data.xfrc_applied[:] = 0.0
        keep = self._steps
        for _ in range(max(1, round(self.params.settle_time / self.dt))):
            self._physics_step()
        self._steps = keep
        self.controller.reset()
        self.drives.reset_stats()
        self.imu.reset()

    def step(self, n_steps: int = 1) -> None:
        """Advance ``n_steps`` physics steps."""
        for _ in range(n_steps):
            self._steps += 1
            self._physics_step()

    def step_until(self, t: float) -> None:
        """Advance until :attr:`time` >= ``t`` (s)."""
        self.step(max(0, int(np.ceil(t / self.dt - 1e-9)) - self._steps))

    def apply_push(self, force_world, torque_world=(0.0, 0.0, 0.0)) -> None:
        """External wrench at the torso origin (N, N·m, world axes) for ``push_duration``."""
        wrench = np.concatenate([np.asarray(force_world, float), np.asarray(torque_world, float)])
        if not np.all(np.isfinite(wrench)):
            raise ValueError("external wrench contains NaN or inf")
        end = self._steps + max(1, round(self.params.push_duration / self.dt))
        self._pushes.append((end, wrench))

    def _apply_pushes(self) -> None:
        if not self._pushes:
            return
        self._pushes = [(end, w) for end, w in self._pushes if end > self._steps]
        body = self.mj.torso_body
        total = sum((w for _, w in self._pushes), np.zeros(6))
        # xfrc_applied acts at the body's centre of mass: move the torque to the origin.
        arm = self.data.xpos[body] - self.data.xipos[body]
        self.data.xfrc_applied[body, :3] = total[:3]
        self.data.xfrc_applied[body, 3:] = total[3:] + np.cross(arm, total[:3])

    def _physics_step(self) -> None:
        m, d = self.model, self.data
        mujoco.mj_step1(m, d)
        q_t, v_t = self._q_t, self._v_t
        q_t[:] = d.qpos
        v_t[:] = d.qvel
        q, v = q_t[self.mj.motor_qpos], v_t[self.mj.motor_dof]
        quat = q_t[_BASE_QUAT_XYZW]
        if self.encoders is None:
            state = MotorState(q=q, v=v, base_quat_xyzw=quat)
        else:
            self.encoders.record(q)
            state = MotorState(q=self.encoders.q, v=self.encoders.v, base_quat_xyzw=quat)
        tau = self.controller.step(state, self._steps * self.dt)
        a = d.qacc[self.mj.motor_dof] if self.drives.play is not None else None
        tau = self.drives.step(tau, self.controller.saturated, v, a, self.dt)
        d.ctrl[self._actuators] = tau
        self._apply_pushes()
        mujoco.mj_step2(m, d)

    def observation(self) -> SimMeasurement:
        """The observation at :attr:`time` (see :class:`SimMeasurement`)."""
        m, d = self.model, self.data
        raw = [d.sensordata[rows] for rows in self._imu_rows]  # copies (fancy indexing)
        gyro, accel, quat = self.imu.read(raw[0], raw[1], raw[2], self.time)
        fsr, wrench, true_wrench = {}, {}, {}
        contacts = sole_contacts(m, d, self._feet)
        for i, sole in enumerate(SOLE_FRAMES):
            pts, forces = contacts[i]
            fsr[sole] = self.fsr_arrays[sole].forces(pts, forces)
            if self.fsr_errors is not None:
                fsr[sole] = self.fsr_errors.measure(i, fsr[sole])
            wrench[sole] = self.fsr_arrays[sole].sole_wrench(fsr[sole])
            true_wrench[sole] = contact_wrench(pts, forces)
        rot = d.xmat[self.mj.torso_body].reshape(3, 3)
        base_pos = self._q_t[:3].copy()
        tilt = math.acos(min(max(float(rot[2, 2]), -1.0), 1.0))
        fallen = base_pos[2] < self.params.fallen_height or tilt > self.params.fallen_tilt
        true_v = self._v_t[self.mj.motor_dof].copy()
        if self.encoders is None:
            q, v = self._q_t[self.mj.motor_qpos].copy(), true_v.copy()
        else:
            q, v = self.encoders.position(), self.encoders.velocity()
        effort = (d.actuator_force[self._actuators].copy() if self.drives.ideal
                  else self.drives.motor_torque.copy())
        return SimMeasurement(
            time=self.time, q=q, v=v, effort=effort, true_v=true_v,
            motor_temperature=self.drives.temperature,
            gyro=gyro, accel=accel, imu_quat_xyzw=_xyzw(quat),
            fsr=fsr, sole_wrench=wrench, true_sole_wrench=true_wrench,
            base_pos=base_pos, base_quat_xyzw=_xyzw(self._q_t[3:7]),
            base_lin_vel=rot.T @ self._v_t[:3], base_ang_vel=self._v_t[3:6].copy(),
            fallen=bool(fallen), soles_touching=self._soles_touching())

    def _soles_touching(self) -> bool:
        """Whether a contact of this step joins the left and the right foot's geoms."""
        g1, g2 = self.data.contact.geom1, self.data.contact.geom2
        left, right = (geom for geom, _ in self._feet)
        return bool(np.any(((g1 == left) & (g2 == right)) | ((g1 == right) & (g2 == left))))
