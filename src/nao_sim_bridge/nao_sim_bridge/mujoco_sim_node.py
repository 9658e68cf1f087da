"""``mujoco_sim``: the MuJoCo-simulated NAO as a ROS 2 node (a thin adapter of
:class:`nao_locomotion.sim.Simulator`).

Publishes, stamped with sim time (it is the clock source; its own timers run on the
steady wall clock): ``/clock``, ``/joint_states`` (25 motors: rad, rad/s, N·m),
``/imu``, ``/l_foot/wrench`` and ``/r_foot/wrench`` (sole frames, from the FSRs),
``/sim/ground_truth/odom`` (evaluation only), all at ``publish_rate``;
``/sim/fallen`` (transient local, on change) and ``/robot_description`` (transient
local, the URDF). Subscribes ``/mpc/joint_trajectory``, ``/mpc/l_foot/wrench_cmd``,
``/mpc/r_foot/wrench_cmd`` (the low level's commands) and ``/sim/external_wrench``
(world frame, at the torso, for ``push_duration``; at most ``MAX_PUSH_FORCE``). Plans
stamped more than ``PLAN_STAMP_AHEAD`` after or ``PLAN_STAMP_BEHIND`` before the clock
are refused. Service
``~/reset``
(std_srvs/Trigger): standing pose again, sim time continues.

Pacing (the ROS-free :class:`~nao_locomotion.sim.pacer.Pacer` decides, this node runs
its steps): ``realtime`` follows the wall clock times ``real_time_factor``, optionally
never more than ``max_controller_lag`` past the control period of the newest tick the
controller answered (plan and sole wrenches in; -1 = the pure wall clock, what a robot
has); ``lockstep`` waits at each control tick for its plan and sole wrenches (at most
``lockstep_timeout`` wall seconds), only while a controller publishes plans.

Deadlines: a tick is answered in time when its plan and both sole wrenches arrived
within one control period (wall) after its state was published
(:mod:`~nao_locomotion.sim.tick_answers`). Every ``stats_period`` the node logs the
real-time factor, overruns, ticks due / in time / late / missed and the state→plan
latency (median, p95), and publishes them on ``/sim/diagnostics``
(diagnostic_msgs/DiagnosticArray).
"""

from __future__ import annotations

import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from nao_locomotion.model.nao_description import SOLE_FRAMES, urdf_text
from nao_locomotion.parameters import ParameterError, build
from nao_locomotion.sim.commands import CommandError
from nao_locomotion.sim.pacer import Pacer, PacingParams
from nao_locomotion.sim.profiles import sim_profile
from nao_locomotion.sim.simulator import SimParams, Simulator
from nao_ros_common import qos
from nao_ros_common.conversions import duration_to_seconds, stamp_to_seconds
from nao_ros_common.log_throttle import LogThrottle
from nao_ros_common.parameters import declare_schema
from nao_ros_common.process_priority import apply_nice_adjustment
from nao_ros_common.runner import run_node
from nao_sim_bridge.pacing_diagnostics import pacing_diagnostics
from nao_sim_bridge.sensor_messages import SensorMessages, stamp_from_ns
from nao_sim_bridge.sim_parameters import SCHEMA, check_consistency

PLAN_TOPIC = "/mpc/joint_trajectory"
WRENCH_CMD_TOPICS = {"l_sole": "/mpc/l_foot/wrench_cmd", "r_sole": "/mpc/r_foot/wrench_cmd"}
WRENCH_TOPICS = {"l_sole": "/l_foot/wrench", "r_sole": "/r_foot/wrench"}
THROTTLE = 2.0
#: Wall time one timer callback may spend stepping before it yields to callbacks (s).
SLICE = 0.02
#: Sim-time period of /sim/motor_temperature (s): temperatures change over seconds.
TEMPERATURE_PERIOD = 0.1
#: A plan is stamped with the state it answers, which this node published: one stamped
#: further ahead of the clock than this (s) is garbage, and, queued as a future plan,
#: would make every later plan "older than the current one"; one stamped further back
#: answers a state long gone (a controller that lost its inputs, a replayed message).
PLAN_STAMP_AHEAD = 1.0
PLAN_STAMP_BEHIND = 1.0
#: Wall time (s) the node keeps what it last learnt from the ROS graph about the
#: controller's publishers: asking costs about 45 µs a topic, the timer runs at 200 Hz,
#: and publishers come and go on a scale of seconds.
GRAPH_PERIOD = 0.05
#: Largest external wrench taken (N, N·m): ten times NAO's weight, far beyond any push
#: it can survive; more is a typo or an attack, and blows up the physics.
MAX_PUSH_FORCE = 500.0
MAX_PUSH_TORQUE = 50.0


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class MujocoSimNode(Node):
    def __init__(self):
        super().__init__("mujoco_sim")
        self.params = declare_schema(self, SCHEMA)
        apply_nice_adjustment(self, self.params["nice_adjustment"])
        errors = check_consistency(self.params)
        if errors:
            raise ParameterError("invalid parameters:\n  " + "\n  ".join(errors))
        p = self.params
        # The drives' scenario figures are never reported by the node: not accumulated.
        self.sim = Simulator(sim_profile(p["profile"], build(SimParams, p)),
                             drive_figures=False)
        self.dt_ns = round(p["timestep"] * 1e9)
        self.publish_every = round(1.0 / (p["publish_rate"] * p["timestep"]))
        self.pacer = Pacer(build(PacingParams, p), time.monotonic())
        self._warn = LogThrottle(self.get_logger().warning, THROTTLE)
        self.control_steps = self.pacer.control_steps
        self.messages = SensorMessages(self.sim.params.imu)

        self.pub_clock = self.create_publisher(ClockMsg, "/clock", qos.CLOCK)
        self.pub_joints = self.create_publisher(JointState, "/joint_states", qos.SENSOR)
        self.pub_imu = self.create_publisher(Imu, "/imu", qos.SENSOR)
        self.pub_wrench = {s: self.create_publisher(WrenchStamped, t, qos.SENSOR)
                           for s, t in WRENCH_TOPICS.items()}
        self.pub_odom = self.create_publisher(Odometry, "/sim/ground_truth/odom", qos.SENSOR)
        self.pub_fallen = self.create_publisher(Bool, "/sim/fallen", qos.LATCHED)
        self.pub_description = self.create_publisher(String, "/robot_description", qos.LATCHED)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/sim/diagnostics", qos.COMMAND)
        self.pub_temperature = None
        if self.sim.drives.motor is not None:
            self.pub_temperature = self.create_publisher(
                JointState, "/sim/motor_temperature", qos.SENSOR)
            self.temperature_every = round(TEMPERATURE_PERIOD / p["timestep"])
        self.create_subscription(JointTrajectory, PLAN_TOPIC, self._on_plan, qos.COMMAND)
        for sole, topic in WRENCH_CMD_TOPICS.items():
            self.create_subscription(
                WrenchStamped, topic, lambda msg, s=sole: self._on_wrench_cmd(s, msg),
                qos.COMMAND)
        self.create_subscription(WrenchStamped, "/sim/external_wrench", self._on_push,
                                 qos.COMMAND)
        self.create_service(Trigger, "~/reset", self._on_reset)

        self.fallen: bool | None = None
        self._controlled = False
        self._wrench_sources: set[str] = set()
        self._graph_checked = -np.inf
        self._stats = (time.monotonic(), self.sim.step_count, 0, 0)
        self.video = self._open_video(p)
        self.pub_description.publish(String(data=urdf_text()))
        # Lockstep holds t = 0 until a controller appears and publishes it then, so the
        # controller has the state of the first tick.
        if not self.pacer.holding_start:
            self._publish()

        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.005, self._on_timer, clock=wall)
        self.create_timer(p["stats_period"], self._log_stats, clock=wall)
        self.get_logger().info(
            f"NAO in MuJoCo: mass {self.sim.mj.mass:.3f} kg, dt {p['timestep'] * 1e3:g} ms, "
            f"{p['control_mode']} low level, {p['pacing']} pacing, sensors at "
            f"{p['publish_rate']:g} Hz")

    # ------------------------------------------------------------------ stepping
    def _now_ns(self) -> int:
        return self.sim.step_count * self.dt_ns

    def _refresh_publishers(self, now: float) -> None:
        """Whether a controller publishes plans, and which soles' wrench commands have a
        publisher, asked of the ROS graph at most every ``GRAPH_PERIOD`` (wall, s)."""
        if now < self._graph_checked + GRAPH_PERIOD:
            return
        self._graph_checked = now
        self._controlled = self.count_publishers(PLAN_TOPIC) > 0
        self._wrench_sources = {sole for sole, topic in WRENCH_CMD_TOPICS.items()
                                 if self.count_publishers(topic) > 0}

    def _step(self, n: int) -> None:
        for _ in range(n):
            self.sim.step(1)
            if self.sim.step_count % self.publish_every == 0:
                self._publish()
            if self.video is not None and self.sim.step_count % self.video_every == 0:
                self.video[1].write(self.video[0].frame_qpos(self.sim.data.qpos))
        for event in self.sim.controller.events:
            self.get_logger().warning(event)
        self.sim.controller.events.clear()

    def _advance(self, budget: float) -> None:
        """Run what the pacer allows, for at most ``budget`` s of wall time."""
        start = time.monotonic()
        self._refresh_publishers(start)
        publishers = self._wrench_sources
        pacer = self.pacer
        was_holding = pacer.holding_start
        while True:
            now = time.monotonic()
            n = pacer.steps_to_run(now, self.sim.step_count, self._controlled, publishers)
            if was_holding and not pacer.holding_start:
                was_holding = False
                self._publish()
            for event in pacer.events:
                self._warn("pacer", event)
            pacer.events.clear()
            if n <= 0:
                return
            self._step(n)
            if self.sim.step_count % self.control_steps == 0:
                pacer.period_started(time.monotonic())
            # Real time runs once per callback; lockstep runs periods while they answer.
            if not (pacer.lockstep and self._controlled) or time.monotonic() - start > budget:
                return

    def _on_timer(self) -> None:
        self._advance(SLICE)

    def _log_stats(self) -> None:
        wall0, step0, over0, waits0 = self._stats
        now = time.monotonic()
        pacer = self.pacer
        rtf = (self.sim.step_count - step0) * self.params["timestep"] / max(now - wall0, 1e-9)
        counts = pacer.answers.take_counts().summary()
        waits = pacer.controller_waits - waits0
        text = (f"t = {self.sim.time:.2f} s, real-time factor {rtf:.2f}, "
                f"overruns {pacer.overruns - over0} in the last {now - wall0:.1f} s")
        if self.params["max_controller_lag"] >= 0.0 and not pacer.lockstep:
            text += f", waited for the controller {waits} times"
        if counts["ticks_due"]:
            text += (f"; ticks due {counts['ticks_due']}, in time {counts['answered_in_time']},"
                     f" late {counts['late']}, missed {counts['missed']}, state->plan "
                     f"{counts['latency_median_ms']:.1f} / {counts['latency_p95_ms']:.1f} ms "
                     "(median / p95, wall)")
        self.get_logger().info(text)
        self.pub_diag.publish(pacing_diagnostics(
            stamp_from_ns(self._now_ns()), rtf, pacer.overruns - over0, waits, counts))
        self._stats = (now, self.sim.step_count, pacer.overruns, pacer.controller_waits)

    # ------------------------------------------------------------------ outputs
    def _publish(self) -> None:
        obs = self.sim.observation()
        if self._controlled and self.sim.step_count % self.control_steps == 0:
            self.pacer.answers.tick_published(self._now_ns(), time.monotonic())
        m = self.messages
        m.fill(obs, stamp_from_ns(self._now_ns()))
        self.pub_clock.publish(m.clock)
        self.pub_joints.publish(m.joints)
        self.pub_imu.publish(m.imu)
        for sole in SOLE_FRAMES:
            self.pub_wrench[sole].publish(m.wrenches[sole])
        self.pub_odom.publish(m.odom)
        if self.pub_temperature is not None and (
                self.sim.step_count % self.temperature_every < self.publish_every):
            self.pub_temperature.publish(m.temperatures(obs))
        if obs.fallen != self.fallen:
            self.fallen = obs.fallen
            self.pub_fallen.publish(Bool(data=obs.fallen))
            if obs.fallen:
                self.get_logger().warning(f"robot fell at t = {obs.time:.3f} s")

    def _open_video(self, p):
        if not p["video_path"]:
            return None
        from nao_locomotion.sim.render import Renderer, VideoWriter

        self.video_every = max(1, round(1.0 / (p["video_fps"] * p["timestep"])))
        renderer = Renderer(p["video_width"], p["video_height"], mj=self.sim.mj)
        writer = VideoWriter(p["video_path"], p["video_width"], p["video_height"],
                             p["video_fps"])
        self.get_logger().info(f"rendering to {p['video_path']}")
        return renderer, writer

    def close(self) -> None:
        if self.video is not None:
            # Called after rclpy shut down: no logging here (rosout is gone).
            self.video[1].close()
            self.video[0].close()
            self.video = None

    # ------------------------------------------------------------------ inputs
    def _on_plan(self, msg: JointTrajectory) -> None:
        stamp = stamp_ns(msg.header.stamp)
        times = [duration_to_seconds(pt.time_from_start) for pt in msg.points]
        t0, now = stamp_to_seconds(msg.header.stamp), self.sim.time
        problem = ""
        if t0 > now + PLAN_STAMP_AHEAD:
            problem = f"stamped {t0:.3f} s, beyond the clock ({now:.3f} s) + {PLAN_STAMP_AHEAD} s"
        elif t0 < now - PLAN_STAMP_BEHIND:
            problem = (f"stamped {t0:.3f} s, more than {PLAN_STAMP_BEHIND} s before the clock "
                       f"({now:.3f} s)")
        if problem:
            self.get_logger().warning(f"plan refused: {problem}", throttle_duration_sec=THROTTLE)
            return
        try:
            warnings = self.sim.controller.accept_plan(
                stamp_to_seconds(msg.header.stamp), list(msg.joint_names), times,
                [list(pt.positions) for pt in msg.points],
                [list(pt.velocities) for pt in msg.points],
                [list(pt.accelerations) for pt in msg.points], self.sim.time)
        except CommandError as exc:
            self.get_logger().warning(f"plan refused: {exc}", throttle_duration_sec=THROTTLE)
            return
        for warning in warnings:
            self._warn("plan", f"plan: {warning}")
        self.pacer.answers.plan_arrived(stamp, stamp + round(times[0] * 1e9), time.monotonic())
        if self.pacer.lockstep:
            self._advance(SLICE)

    def _on_wrench_cmd(self, sole: str, msg: WrenchStamped) -> None:
        f, t = msg.wrench.force, msg.wrench.torque
        try:
            warnings = self.sim.controller.accept_wrench(
                sole, msg.header.frame_id, stamp_to_seconds(msg.header.stamp),
                [f.x, f.y, f.z, t.x, t.y, t.z], self.sim.time)
        except CommandError as exc:
            self.get_logger().warning(f"{sole} wrench command refused: {exc}",
                                      throttle_duration_sec=THROTTLE)
            return
        for warning in warnings:
            self._warn(f"{sole} wrench", warning)
        self.pacer.answers.wrench_arrived(sole, stamp_ns(msg.header.stamp), time.monotonic())
        if self.pacer.lockstep:
            self._advance(SLICE)

    def _on_push(self, msg: WrenchStamped) -> None:
        if msg.header.frame_id not in ("", "world"):
            self.get_logger().warning(
                f"external wrench refused: frame {msg.header.frame_id!r} is not 'world'",
                throttle_duration_sec=THROTTLE)
            return
        f, t = msg.wrench.force, msg.wrench.torque
        try:
            force, torque = np.array([f.x, f.y, f.z]), np.array([t.x, t.y, t.z])
            if np.linalg.norm(force) > MAX_PUSH_FORCE or np.linalg.norm(torque) > MAX_PUSH_TORQUE:
                raise ValueError(f"|force| {np.linalg.norm(force):.3g} N or |torque| "
                                 f"{np.linalg.norm(torque):.3g} N·m beyond {MAX_PUSH_FORCE} N, "
                                 f"{MAX_PUSH_TORQUE} N·m")
            self.sim.apply_push(force, torque)
        except ValueError as exc:
            self.get_logger().warning(f"external wrench refused: {exc}",
                                      throttle_duration_sec=THROTTLE)
            return
        self.get_logger().info(
            f"push {f.x:.1f} {f.y:.1f} {f.z:.1f} N at t = {self.sim.time:.3f} s")

    def _on_reset(self, _request, response):
        # No extra publication: the next sample (a later stamp) shows the new state.
        self.sim.reset()
        self.pacer.reset(time.monotonic(), self.sim.step_count)
        self.pacer.holding_start = False
        self.get_logger().info(f"reset to the standing pose at t = {self.sim.time:.3f} s")
        response.success = True
        response.message = f"standing again at t = {self.sim.time:.3f} s"
        return response


def main(args=None) -> int:
    return run_node(MujocoSimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
