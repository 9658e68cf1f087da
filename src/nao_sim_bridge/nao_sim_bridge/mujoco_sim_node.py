"""``mujoco_sim``: the MuJoCo-simulated NAO as a ROS 2 node (a thin adapter of
:class:`nao_locomotion.sim.Simulator`).

Publishes, stamped with sim time (it is the clock source; its own timers run on the
steady wall clock): ``/clock``, ``/joint_states`` (25 motors: rad, rad/s, N·m),
``/imu``, ``/l_foot/wrench`` and ``/r_foot/wrench`` (sole frames, from the FSRs),
``/sim/ground_truth/odom`` (evaluation only), all at ``publish_rate``;
``/sim/fallen`` (transient local, on change) and ``/robot_description`` (transient
local, the URDF). Subscribes ``/mpc/joint_trajectory``, ``/mpc/l_foot/wrench_cmd``,
``/mpc/r_foot/wrench_cmd`` (the low level's commands) and ``/sim/external_wrench``
(world frame, at the torso, for ``push_duration``). Service ``~/reset``
(std_srvs/Trigger): standing pose again, sim time continues.

Pacing ``realtime``: sim time follows the wall clock times ``real_time_factor``;
the node logs its real-time factor and overruns every ``stats_period``. With
``max_controller_lag`` >= 0 and a controller publishing, it also never runs more than
that past the control period its newest answered tick ends (t_k + control_period, the
plan and sole wrenches of t_k in): on a machine too slow for the whole stack the world
slows down instead of leaving the controller behind (it logs how often it waited). With
0 the plan of t_k must come before the world passes t_k (no latency in sim time, as in
lockstep, but never faster than real time); with one control period, up to that much
latency. Pacing
``lockstep``: before advancing past a control tick ``t_k`` it waits for an
``/mpc/joint_trajectory`` stamped >= ``t_k`` (at most ``lockstep_timeout`` wall
seconds), but only while that topic has a publisher; otherwise it runs as fast as it can.
It also waits for the sole wrench commands of ``t_k`` once their stream answers ticks
(a wrench came stamped like a plan): advancing on the plan alone ran every period on the
previous tick's force feed-forward, which made 0.2 m/s walking fall within 3 s.
"""

from __future__ import annotations

import time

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
from nao_locomotion.parameters import ParameterError
from nao_locomotion.sim.commands import CommandError
from nao_locomotion.sim.simulator import Simulator
from nao_ros_common import qos
from nao_ros_common.conversions import duration_to_seconds, stamp_to_seconds
from nao_ros_common.parameters import declare_schema
from nao_ros_common.runner import run_node
from nao_sim_bridge.sensor_messages import SensorMessages, stamp_from_ns
from nao_sim_bridge.sim_parameters import SCHEMA, check_consistency, sim_params

PLAN_TOPIC = "/mpc/joint_trajectory"
WRENCH_CMD_TOPICS = {"l_sole": "/mpc/l_foot/wrench_cmd", "r_sole": "/mpc/r_foot/wrench_cmd"}
WRENCH_TOPICS = {"l_sole": "/l_foot/wrench", "r_sole": "/r_foot/wrench"}
THROTTLE = 2.0
#: Wall time one timer callback may spend stepping before it yields to callbacks (s).
SLICE = 0.02
#: Real-time pacing gives up catching up beyond this lag (sim s) and counts an overrun.
MAX_LAG = 0.1


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class MujocoSimNode(Node):
    def __init__(self):
        super().__init__("mujoco_sim")
        self.params = declare_schema(self, SCHEMA)
        errors = check_consistency(self.params)
        if errors:
            raise ParameterError("invalid parameters:\n  " + "\n  ".join(errors))
        p = self.params
        self.sim = Simulator(sim_params(p))
        self.dt_ns = round(p["timestep"] * 1e9)
        self.publish_every = round(1.0 / (p["publish_rate"] * p["timestep"]))
        self.control_steps = round(p["control_period"] / p["timestep"])
        self.lockstep = p["pacing"] == "lockstep"
        self.messages = SensorMessages(self.sim.params.imu)

        self.pub_clock = self.create_publisher(ClockMsg, "/clock", qos.CLOCK)
        self.pub_joints = self.create_publisher(JointState, "/joint_states", qos.SENSOR)
        self.pub_imu = self.create_publisher(Imu, "/imu", qos.SENSOR)
        self.pub_wrench = {s: self.create_publisher(WrenchStamped, t, qos.SENSOR)
                           for s, t in WRENCH_TOPICS.items()}
        self.pub_odom = self.create_publisher(Odometry, "/sim/ground_truth/odom", qos.SENSOR)
        self.pub_fallen = self.create_publisher(Bool, "/sim/fallen", qos.LATCHED)
        self.pub_description = self.create_publisher(String, "/robot_description", qos.LATCHED)
        self.create_subscription(JointTrajectory, PLAN_TOPIC, self._on_plan, qos.COMMAND)
        for sole, topic in WRENCH_CMD_TOPICS.items():
            self.create_subscription(
                WrenchStamped, topic, lambda msg, s=sole: self._on_wrench_cmd(s, msg),
                qos.COMMAND)
        self.create_subscription(WrenchStamped, "/sim/external_wrench", self._on_push,
                                 qos.COMMAND)
        self.create_service(Trigger, "~/reset", self._on_reset)

        self.latest_plan_ns = -1
        self.latest_wrench_ns = dict.fromkeys(WRENCH_CMD_TOPICS, -1)
        #: per sole: its wrench commands answer ticks (one came stamped like a plan)
        self.wrench_answers_ticks = dict.fromkeys(WRENCH_CMD_TOPICS, False)
        self.fallen: bool | None = None
        self.wait_start = time.monotonic()
        self._started = self.wait_start
        self._stats = (time.monotonic(), self.sim.step_count, 0)
        self.overruns = 0
        self.controller_waits = 0  # times realtime pacing stopped at the controller bound
        self._stats_waits = 0
        self._stall: tuple[int, float] | None = None  # (bound, wall time it stopped us)
        self._bound_released_at = -1  # plan stamp (ns) the bound gave up waiting past
        self._anchor = (time.monotonic(), self.sim.step_count)
        self.video = self._open_video(p)
        self.pub_description.publish(String(data=urdf_text()))
        # Lockstep holds t = 0 until a controller appears and publishes it then, so the
        # controller has the state of the first tick (see _on_timer).
        self._t0_pending = self.lockstep and self.params["lockstep_start_wait"] > 0.0
        if not self._t0_pending:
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

    def _answering_wrench_soles(self) -> list[str]:
        """Soles whose wrench stream answers ticks (a wrench came stamped like a plan) and
        still has a publisher."""
        return [sole for sole, topic in WRENCH_CMD_TOPICS.items()
                if self.wrench_answers_ticks[sole] and self.count_publishers(topic) > 0]

    def _missing_wrenches(self) -> list[str]:
        """Soles whose wrench stream answers ticks but has not answered the current one.

        The controller publishes the wrenches right after the plan: advancing on the plan
        alone would run the period on the previous tick's force feed-forward.
        """
        now = self._now_ns()
        return [sole for sole in self._answering_wrench_soles()
                if self.latest_wrench_ns[sole] < now]

    def _tick_answered(self) -> bool:
        """The plan of the current tick (and its sole wrenches) are in."""
        return self.latest_plan_ns >= self._now_ns() and not self._missing_wrenches()

    def _blocked(self) -> bool:
        """Lockstep: at a control tick whose commands have not arrived (and not timed out)."""
        if not self.lockstep or self.sim.step_count % self.control_steps:
            return False
        if self._tick_answered() or self.count_publishers(PLAN_TOPIC) == 0:
            return False
        waited = time.monotonic() - self.wait_start
        if waited > self.params["lockstep_timeout"]:
            missing = self._missing_wrenches()
            for sole in missing:  # a stream that stopped answering is not waited for again
                self.wrench_answers_ticks[sole] = False
            what = f"sole wrenches {missing}" if self.latest_plan_ns >= self._now_ns() \
                else "plan"
            self.get_logger().warning(
                f"lockstep: no {what} for t = {self.sim.time:.3f} s after {waited:.2f} s; "
                "advancing", throttle_duration_sec=THROTTLE)
            return False
        return True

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

    def _run_period(self) -> None:
        steps = self.control_steps - self.sim.step_count % self.control_steps
        self._step(steps)
        self.wait_start = time.monotonic()

    def _on_timer(self) -> None:
        start = time.monotonic()
        # Lockstep only while a controller publishes plans; without one the world runs at
        # the real-time pace, so subscribers and a starting controller are not flooded.
        # At start it waits for the controller, so a lockstep run does not depend on how
        # long the controller took to start.
        controlled = self.count_publishers(PLAN_TOPIC) > 0
        if (self.lockstep and not controlled and self.latest_plan_ns < 0
                and start - self._started < self.params["lockstep_start_wait"]):
            self._anchor = (start, self.sim.step_count)
            return
        if self._t0_pending:
            self._t0_pending = False
            self._publish()
        if self.lockstep and controlled:
            while time.monotonic() - start < SLICE and not self._blocked():
                self._run_period()
            self._anchor = (time.monotonic(), self.sim.step_count)
            return
        wall0, step0 = self._anchor
        rtf = self.params["real_time_factor"]
        target = step0 + int((start - wall0) * rtf / self.params["timestep"])
        bound = self._controller_bound(controlled)
        if bound is not None and target > bound and not self._stalled_too_long(bound, start):
            # Re-anchored at the bound: once the plan comes, no sprint to catch up.
            self._anchor = (start, max(bound, self.sim.step_count))
            target = bound
        lag = target - self.sim.step_count
        if lag * self.params["timestep"] > MAX_LAG:
            self.overruns += 1
            self._anchor = (start, self.sim.step_count)
            lag = int(MAX_LAG / self.params["timestep"])
        if lag > 0:
            self._step(lag)

    def _controller_bound(self, controlled: bool) -> int | None:
        """Step count realtime pacing may not pass yet (None: unbounded)."""
        max_lag = self.params["max_controller_lag"]
        if (self.lockstep or max_lag < 0.0 or not controlled or self.latest_plan_ns < 0
                or self.latest_plan_ns == self._bound_released_at):
            return None
        # The tick counts as answered when its sole wrenches are in too (as in lockstep).
        answered = min([self.latest_plan_ns] + [
            self.latest_wrench_ns[sole] for sole in self._answering_wrench_soles()])
        period_end = answered * 1e-9 + self.params["control_period"]
        return round((period_end + max_lag) / self.params["timestep"])

    def _stalled_too_long(self, bound: int, now: float) -> bool:
        """Count a stall at ``bound``; True (and real time again until the controller
        answers a newer tick) once the same bound held for ``lockstep_timeout``."""
        if self.sim.step_count < bound:
            return False
        if self._stall is None or self._stall[0] != bound:
            self._stall = (bound, now)
            self.controller_waits += 1
            return False
        waited = now - self._stall[1]
        if waited <= self.params["lockstep_timeout"]:
            return False
        self._bound_released_at = self.latest_plan_ns
        self.get_logger().warning(
            f"no plan for {waited:.2f} s past the controller lag bound: advancing in real "
            "time", throttle_duration_sec=THROTTLE)
        return True

    def _log_stats(self) -> None:
        wall0, step0, over0 = self._stats
        now = time.monotonic()
        rtf = (self.sim.step_count - step0) * self.params["timestep"] / max(now - wall0, 1e-9)
        waits = self.controller_waits - self._stats_waits
        self.get_logger().info(
            f"t = {self.sim.time:.2f} s, real-time factor {rtf:.2f}, "
            f"overruns {self.overruns - over0} in the last {now - wall0:.1f} s"
            + (f", waited for the controller {waits} times"
               if self.params["max_controller_lag"] >= 0.0 else ""))
        self._stats = (now, self.sim.step_count, self.overruns)
        self._stats_waits = self.controller_waits

    # ------------------------------------------------------------------ outputs
    def _publish(self) -> None:
        obs = self.sim.observation()
        m = self.messages
        m.fill(obs, stamp_from_ns(self._now_ns()))
        self.pub_clock.publish(m.clock)
        self.pub_joints.publish(m.joints)
        self.pub_imu.publish(m.imu)
        for sole in SOLE_FRAMES:
            self.pub_wrench[sole].publish(m.wrenches[sole])
        self.pub_odom.publish(m.odom)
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
        self.latest_plan_ns = max(self.latest_plan_ns, stamp_ns(msg.header.stamp))
        try:
            warnings = self.sim.controller.accept_plan(
                stamp_to_seconds(msg.header.stamp), list(msg.joint_names),
                [duration_to_seconds(pt.time_from_start) for pt in msg.points],
                [list(pt.positions) for pt in msg.points],
                [list(pt.velocities) for pt in msg.points],
                [list(pt.accelerations) for pt in msg.points], self.sim.time)
        except CommandError as exc:
            self.get_logger().warning(f"plan refused: {exc}", throttle_duration_sec=THROTTLE)
        else:
            for warning in warnings:
                self.get_logger().warning(f"plan: {warning}", throttle_duration_sec=THROTTLE)
        if self.lockstep and not self._blocked():
            self._run_period()

    def _on_wrench_cmd(self, sole: str, msg: WrenchStamped) -> None:
        f, t = msg.wrench.force, msg.wrench.torque
        stamp = stamp_ns(msg.header.stamp)
        self.latest_wrench_ns[sole] = max(self.latest_wrench_ns[sole], stamp)
        if stamp == self.latest_plan_ns:
            self.wrench_answers_ticks[sole] = True
        try:
            warnings = self.sim.controller.accept_wrench(
                sole, msg.header.frame_id, stamp_to_seconds(msg.header.stamp),
                [f.x, f.y, f.z, t.x, t.y, t.z], self.sim.time)
        except CommandError as exc:
            self.get_logger().warning(f"{sole} wrench command refused: {exc}",
                                      throttle_duration_sec=THROTTLE)
        else:
            for warning in warnings:
                self.get_logger().warning(warning, throttle_duration_sec=THROTTLE)
        if self.lockstep and self._tick_answered():
            self._run_period()

    def _on_push(self, msg: WrenchStamped) -> None:
        if msg.header.frame_id not in ("", "world"):
            self.get_logger().warning(
                f"external wrench refused: frame {msg.header.frame_id!r} is not 'world'",
                throttle_duration_sec=THROTTLE)
            return
        f, t = msg.wrench.force, msg.wrench.torque
        try:
            self.sim.apply_push([f.x, f.y, f.z], [t.x, t.y, t.z])
        except ValueError as exc:
            self.get_logger().warning(f"external wrench refused: {exc}",
                                      throttle_duration_sec=THROTTLE)
            return
        self.get_logger().info(
            f"push {f.x:.1f} {f.y:.1f} {f.z:.1f} N at t = {self.sim.time:.3f} s")

    def _on_reset(self, _request, response):
        # No extra publication: the next sample (a later stamp) shows the new state.
        self.sim.reset()
        self.get_logger().info(f"reset to the standing pose at t = {self.sim.time:.3f} s")
        response.success = True
        response.message = f"standing again at t = {self.sim.time:.3f} s"
        return response


def main(args=None) -> int:
    return run_node(MujocoSimNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
