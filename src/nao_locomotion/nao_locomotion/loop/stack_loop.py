"""The whole stack in one process, in sim-time lockstep: the nodes' pipeline without ROS.

Per control tick t_k (``control_period``, 20 ms): the simulator advances to t_k
publishing a sensor sample every ``sensor_period`` (10 ms, the simulator node's
``publish_rate`` of 100 Hz) to the estimator, exactly as
``mujoco_sim`` feeds ``state_estimator`` over topics; at t_k the command filter and the
gait scheduler produce the schedule, the MPC solves from the estimate, and its plan and
sole wrenches go to the simulator's low level, which follows them until the next tick —
the order the lockstep nodes run in. The MPC's tick is the node's own
(:class:`~nao_locomotion.loop.mpc_tick.MpcTick`: safe postures, fall detection, latency
compensation). With ``plan_latency`` (real time) plans reach the low level later
(:mod:`plan_delivery`), the tick measures that latency and, compensating, starts from the
state predicted over it (:mod:`latency_compensation`). The MPC never sees ground truth
unless ``use_ground_truth`` is set (a diagnostic switch, off by default).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from nao_locomotion.estimation import (
    BaseState,
    EstimatorObservation,
    EstimatorParams,
    StateEstimator,
    rotation_from_quaternion,
)
from nao_locomotion.gait import (
    CommandFilterParams,
    ContactSchedule,
    GaitObservation,
    GaitParams,
    GaitScheduler,
    VelocityCommandFilter,
)
from nao_locomotion.loop.balance_observation import BalanceKinematics
from nao_locomotion.loop.latency_compensation import MODES
from nao_locomotion.loop.mpc_tick import MpcTick, MpcTickParams
from nao_locomotion.loop.plan_delivery import PlanDelivery
from nao_locomotion.loop.tick_io import BaseEstimate, JointSample, TickInputs
from nao_locomotion.model import MOTOR_JOINTS, SOLE_FRAMES
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_locomotion.sim import SimParams, Simulator
from nao_locomotion.stack_timing import StackTiming

Profile = Callable[[float], tuple[float, float, float]]


@dataclass(frozen=True)
class LoopParams:
    """Parameters of the in-process loop (each component's own parameter set)."""

    control_period: float = StackTiming().control_period
    sensor_period: float = 0.01
    use_ground_truth: bool = False
    #: the MPC uses the schedule of this many ticks earlier (re-aligned to its own tick),
    #: as a loaded node pipeline may deliver it; 0 = the schedule of the tick itself
    schedule_delay: int = 0
    #: the low level gets the sole wrenches of this many ticks earlier (with the plan of
    #: the tick itself), as a simulator that advances on the plan's arrival alone does
    wrench_delay: int = 0
    #: sim time (s, a multiple of ``sensor_period``) from the state a plan and its sole
    #: wrenches are computed from to their arrival at the low level, which runs the
    #: previous plan and wrenches until then (a real-time pipeline); 0 = lockstep
    plan_latency: float = 0.0
    #: extra latency per tick, uniform on [0, this] on the sensor grid (s), seeded by the
    #: IMU noise seed; arrivals keep their order
    plan_latency_jitter: float = 0.0
    #: how the MPC accounts for ``plan_latency`` (:mod:`latency_compensation`), over the
    #: upper quartile of the latencies it measured (the node's ``compensate_latency``):
    #: "committed_plan" (solve from the state predicted with the plans already sent,
    #: stamp t_k + latency), "none" (solve from the measured state, stamp t_k),
    #: "constant_velocity" (q + v latency, stamp t_k + latency)
    latency_compensation: str = "committed_plan"
    #: the MPC prepares each tick after the last (the node's ``real_time_iteration``);
    #: off in lockstep, where a tick takes no sim time
    real_time_iteration: bool = False
    #: the MPC tick's parameters (``control_period``, ``compensate_latency`` and
    #: ``real_time_iteration`` come from the fields above)
    tick: MpcTickParams = field(default_factory=MpcTickParams)
    sim: SimParams = field(default_factory=SimParams)
    mpc: MpcConfig = field(default_factory=MpcConfig)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)
    gait: GaitParams = field(default_factory=GaitParams)
    command_filter: CommandFilterParams = field(default_factory=CommandFilterParams)


@dataclass(frozen=True)
class TickRecord:
    """What one tick did and what the robot really did (ground truth, world frame).

    Quaternions (x, y, z, w) torso -> world; ``true_sole_position`` (2, 3) the sole
    origins (m, left then right) and ``true_sole_yaw`` (2,) their headings (rad);
    ``footholds`` (2, 3) the MPC's landing targets of swinging soles (NaN when none);
    ``joint_speed_peak`` (25,) the largest true |v| of each motor (MOTOR_JOINTS order)
    over the tick's sensor samples (rad/s); ``gait_mode`` the scheduler's mode.
    """

    t: float
    command: tuple[float, float, float]
    true_position: np.ndarray
    true_velocity_world: np.ndarray
    true_yaw: float
    true_orientation: np.ndarray
    true_sole_position: np.ndarray
    true_sole_yaw: np.ndarray
    estimated_position: np.ndarray
    estimated_velocity_world: np.ndarray
    estimated_orientation: np.ndarray
    joint_speed_peak: np.ndarray
    gait_mode: str
    footholds: np.ndarray
    schedule_contact: np.ndarray
    measured_contact: np.ndarray
    true_sole_force_z: np.ndarray
    mpc_ok: bool
    mpc_status: str
    solve_time: float
    qp_iterations: int
    fallen: bool
    mpc_cause: str = ""  #: MpcResult.cause ("" when ok)
    mpc_slack: float = 0.0  #: largest slack of the plan (SI unit of its row)
    mpc_violation: float = float("nan")  #: constraint violation of the plan applied
    recovery_steps: int = 0  #: recovery steps the gait scheduler started so far
    soles_touching: bool = False  #: the feet touched each other in a sample of the tick


def _yaw(quat_xyzw: np.ndarray) -> float:
    x, y, z, w = quat_xyzw
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


class StackLoop:
    """Simulator + estimator + gait scheduler + MPC, stepped one control tick at a time."""

    def __init__(self, params: LoopParams | None = None, mpc: CentroidalMPC | None = None):
        self.params = p = params or LoopParams()
        if (p.gait.horizon_nodes, p.gait.horizon_dt) != (p.mpc.horizon_nodes, p.mpc.horizon_dt):
            raise ValueError("gait horizon (nodes, dt) must match the MPC's")
        self.sim = Simulator(p.sim)
        self.mpc = mpc or CentroidalMPC(p.mpc)
        self.robot = self.sim.robot
        self.estimator = StateEstimator(p.estimator, self.robot)
        self.command_filter = VelocityCommandFilter(p.command_filter)
        self.gait = GaitScheduler(p.gait)
        self.balance = BalanceKinematics(self.robot)
        self._sensor_steps = round(p.sensor_period / self.sim.dt)
        self.delivery = PlanDelivery(p.plan_latency, p.plan_latency_jitter, p.sensor_period,
                                     p.sim.imu.noise_seed)
        if p.latency_compensation not in MODES:
            raise ValueError(f"latency_compensation must be one of {MODES}")
        compensate = p.latency_compensation != "none"
        self.mpc_tick = MpcTick(
            self.mpc, replace(p.tick, control_period=p.control_period,
                              compensate_latency=compensate,
                              real_time_iteration=p.real_time_iteration),
            p.latency_compensation if compensate else "committed_plan")
        self._samples_per_tick = round(p.control_period / p.sensor_period)
        self._soles = [self.sim.mj.site_id[s] for s in SOLE_FRAMES]
        self.reset()

    def reset(self) -> None:
        for part in (self.sim, self.mpc_tick, self.estimator, self.command_filter, self.gait,
                     self.delivery):
            part.reset()
        self._schedules: list[ContactSchedule] = []
        self._wrenches: list[tuple[float, np.ndarray]] = []
        self._feed_estimator()

    def _feed_estimator(self) -> None:
        obs = self.sim.observation()
        self.last_observation = obs
        wrench = [obs.sole_wrench[s] for s in SOLE_FRAMES]
        self.estimate: BaseState = self.estimator.step(EstimatorObservation(
            joint_names=MOTOR_JOINTS, joint_positions=obs.q, joint_velocities=obs.v,
            imu_orientation=obs.imu_quat_xyzw, imu_angular_velocity=obs.gyro,
            imu_linear_acceleration=obs.accel,
            sole_normal_force=np.array([w[2] for w in wrench]),
            sole_torque=np.array([[w[3], w[4]] for w in wrench])), obs.time)

    def push(self, force_world) -> None:
        """Push the torso (N, world) for the simulator's push duration."""
        self.sim.apply_push(force_world)

    def tick(self, profile: Profile) -> TickRecord:
        """Advance one control period and answer the new tick."""
        peak = np.zeros(len(MOTOR_JOINTS))
        touching = False
        for _ in range(self._samples_per_tick):
            self.sim.step(self._sensor_steps)
            self._feed_estimator()
            self.delivery.deliver(self.sim.controller, self.sim.time)
            peak = np.maximum(peak, np.abs(self.last_observation.true_v))
            touching |= self.last_observation.soles_touching
        obs, est, t = self.last_observation, self.estimate, self.sim.time
        self.command_filter.request(*profile(t), t)
        filtered = self.command_filter.step(t)
        contact = (bool(est.contact[0]), bool(est.contact[1])) if est.valid else None
        joints = JointSample(t, dict(zip(MOTOR_JOINTS, obs.q, strict=True)),
                             dict(zip(MOTOR_JOINTS, obs.v, strict=True)))
        if self.params.use_ground_truth:
            base = BaseEstimate(t, obs.base_pos, obs.base_quat_xyzw, obs.base_lin_vel,
                                obs.base_ang_vel)
        else:
            base = BaseEstimate(t, est.position, est.orientation, est.linear_velocity_torso,
                                est.angular_velocity_torso)
        balance = self.balance.observe(base.position, base.orientation, base.linear_velocity,
                                       base.angular_velocity, joints.positions,
                                       joints.velocities) if est.valid else None
        schedule = self.gait.step(GaitObservation(filtered, contact, balance), t)
        self._schedules.append(schedule)
        del self._schedules[:-1 - self.params.schedule_delay]
        cmd = filtered.command
        outcome = self.mpc_tick.step(TickInputs(base, joints, self._schedules[0],
                                                (cmd.vx, cmd.vy, cmd.wz), t), t)
        command = outcome.command()
        assert command is not None  # the loop always has joint states to command
        self._wrenches.append((command.wrench_stamp, command.sole_wrenches.copy()))
        del self._wrenches[:-1 - self.params.wrench_delay]
        arrival = self.delivery.send(command, *self._wrenches[0], t)
        if outcome.result is not None:
            self.mpc_tick.record_latency(arrival - t)
        self.delivery.deliver(self.sim.controller, t)
        self.mpc_tick.prepare_next()
        result = outcome.result
        footholds = np.full((2, 3), np.nan) if result is None else result.footholds
        return TickRecord(
            t=t, command=(cmd.vx, cmd.vy, cmd.wz), true_position=obs.base_pos.copy(),
            true_velocity_world=rotation_from_quaternion(obs.base_quat_xyzw) @ obs.base_lin_vel,
            true_yaw=_yaw(obs.base_quat_xyzw), true_orientation=obs.base_quat_xyzw.copy(),
            true_sole_position=np.array([self.sim.data.site_xpos[i] for i in self._soles]),
            true_sole_yaw=np.array([np.arctan2(self.sim.data.site_xmat[i][3],
                                               self.sim.data.site_xmat[i][0])
                                    for i in self._soles]),
            estimated_position=est.position.copy(),
            estimated_velocity_world=est.linear_velocity_world.copy(),
            estimated_orientation=np.asarray(est.orientation, dtype=float).copy(),
            joint_speed_peak=peak, gait_mode=self.gait.mode,
            footholds=np.asarray(footholds, dtype=float).copy(),
            schedule_contact=schedule.contact[0].copy(),
            measured_contact=np.asarray(est.contact, dtype=bool).copy(),
            true_sole_force_z=np.array([obs.true_sole_wrench[s][2] for s in SOLE_FRAMES]),
            mpc_ok=result is not None and result.ok, mpc_status=outcome.reason,
            solve_time=0.0 if result is None else result.solve_time,
            qp_iterations=0 if result is None else result.qp_iterations, fallen=obs.fallen,
            mpc_cause=outcome.reason.split(":")[0] if result is None else result.cause,
            mpc_slack=0.0 if result is None else result.slack,
            mpc_violation=float("nan") if result is None else result.constraint_violation,
            recovery_steps=self.gait.recovery_steps, soles_touching=touching)

    def run(self, duration: float, profile: Profile,
            pushes: dict[float, tuple[float, float, float]] | None = None,
            stop_on_fall: bool = True) -> list[TickRecord]:
        """Run ``duration`` s of sim time; ``pushes`` maps tick times (s) to forces (N)."""
        pushes = dict(pushes or {})
        records: list[TickRecord] = []
        n = round(duration / self.params.control_period)
        for _ in range(n):
            due = [t for t in pushes if t <= self.sim.time + 1e-9]
            for t_push in due:
                self.push(pushes.pop(t_push))
            records.append(self.tick(profile))
            if stop_on_fall and records[-1].fallen:
                break
        return records
