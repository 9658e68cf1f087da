"""``centroidal_mpc``: the centroidal MPC of the spec as a node, one solve per control tick.

Subscribes ``/state_estimate/odom`` (world → torso, twist in torso axes),
``/joint_states``, ``/gait/contact_schedule`` and ``/gait/cmd_vel_filtered`` (the
clamped, rate-limited ``/cmd_vel`` the schedule was made for). ``/joint_states`` is
read, not spun: DDS keeps its newest sample and a tick takes it (a 100 Hz stream of
which a tick uses one message would otherwise wake the executor 100 times a second).
A message that fails
:mod:`nao_ros_common.message_checks` (or a schedule its decoder refuses) is dropped
with a rate-limited warning, the previous one kept. A tick t_k fires when
an estimate stamped at or after t_k arrives; it waits (up to ``input_wait`` wall
seconds) for the joint states and the schedule of its own time, builds
x = [A(q) v, q], solves and publishes, all stamped t_k:

* ``/mpc/joint_trajectory``: planned motor-joint positions and velocities, one point per
  node (the joint velocity commands of the spec on the plan's own timeline);
* ``/mpc/l_foot/wrench_cmd``, ``/mpc/r_foot/wrench_cmd``: the first node's sole wrenches;
* ``/mpc/predicted_com`` (Path), ``/mpc/markers`` (corner force arrows, footholds),
  ``/mpc/diagnostics`` (solve time, iterations, status, cost, violation, latency, and
  ``late``: the plan went out more than one control period, in clock time, after the
  state it answers; ``late_ticks`` counts them).

The tick itself — safe states, fall detection, latency compensation, the solve — is the
core's :class:`~nao_locomotion.loop.mpc_tick.MpcTick`, the one the in-process loop runs;
this node unpacks the messages, calls it and publishes. The latency it compensates and
judges the deadline by is the clock time from the estimate's stamp to the plan's
publication (:class:`~nao_locomotion.loop.clock_lag.ClockLag`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory
from visualization_msgs.msg import MarkerArray

from nao_locomotion.loop.clock_lag import ClockLag
from nao_locomotion.loop.estimate_cadence import EstimateCadence
from nao_locomotion.loop.mpc_tick import MpcTick, MpcTickParams
from nao_locomotion.loop.tick_io import BaseEstimate, JointSample, Level, TickInputs, TickOutcome
from nao_locomotion.model import CORNER_FRAMES, MOTOR_JOINTS, SOLE_FRAMES
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_locomotion.parameters import Param, build, param, schema
from nao_mpc_ros import mpc_messages
from nao_mpc_ros.plan_encoding import PlanMessage
from nao_ros_common import contact_schedule_msg, qos
from nao_ros_common.conversions import (
    joint_state_maps,
    odometry_arrays,
    seconds_to_stamp,
    stamp_to_seconds,
)
from nao_ros_common.log_throttle import LogThrottle
from nao_ros_common.message_checks import joint_state_problem, odometry_problem
from nao_ros_common.parameters import declare_schema
from nao_ros_common.polled_topics import PolledTopics
from nao_ros_common.process_priority import (
    NICE_ADJUSTMENT_DOC,
    REALTIME_PRIORITY_DOC,
    apply_nice_adjustment,
    apply_realtime_priority,
)
from nao_ros_common.runner import run_node

THROTTLE = 2.0
EPS = 1e-6
JOINTS_TOPIC = "/joint_states"


@dataclass(frozen=True)
class MpcNodeParams:
    """The node's own parameters (message timing); the tick's are :class:`MpcTickParams`."""

    input_wait: float = param(0.05, "s (wall)", "how long a tick waits for the joint states "
                              "and schedule of its own time", 0.0, 5.0)
    visualization_period: float = param(
        0.1, "s", "/mpc/predicted_com and /mpc/markers are published at most this often "
        "(clock in use; 0: every tick): building them costs about 3 ms of a tick", 0.0, 10.0)
    nice_adjustment: int = param(-10, *NICE_ADJUSTMENT_DOC)
    realtime_priority: int = param(0, *REALTIME_PRIORITY_DOC)


#: The tick's parameters, the node's own, then the MPC problem's.
NODE_SCHEMA: tuple[Param, ...] = schema(MpcTickParams, MpcNodeParams, MpcConfig)
#: Latest-only inputs: a tick always uses the newest estimate, never a queued old one.
LATEST = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                    history=HistoryPolicy.KEEP_LAST)


class CentroidalMpcNode(Node):
    def __init__(self):
        super().__init__("centroidal_mpc")
        self.params = p = declare_schema(self, NODE_SCHEMA)
        apply_nice_adjustment(self, p["nice_adjustment"])
        config = build(MpcConfig, p)
        self.mpc = CentroidalMPC(config)
        self.tick = MpcTick(self.mpc, build(MpcTickParams, p))
        self._corner_ids = [self.mpc.model.getFrameId(f) for s in SOLE_FRAMES
                            for f in CORNER_FRAMES[s]]
        self._estimate: BaseEstimate | None = None
        self._estimate_received = -np.inf
        self._joints: JointSample | None = None
        self._joints_received = -np.inf
        self._schedule = None
        self._command = (0.0, 0.0, 0.0, -np.inf)
        self._pending: tuple[float, float] | None = None  # (tick time, wall time seen)
        self._next_tick = -np.inf
        self.clock_lag = ClockLag()
        self.cadence = EstimateCadence()
        self._warn = LogThrottle(self.get_logger().warning, THROTTLE)
        self._plan_message = PlanMessage()
        self._visualized = -np.inf
        self.pub_plan = self.create_publisher(JointTrajectory, "/mpc/joint_trajectory",
                                              qos.COMMAND)
        self.pub_wrench = [self.create_publisher(WrenchStamped, f"/mpc/{s[0]}_foot/wrench_cmd",
                                                 qos.COMMAND) for s in SOLE_FRAMES]
        self.pub_path = self.create_publisher(Path, "/mpc/predicted_com", qos.COMMAND)
        self.pub_markers = self.create_publisher(MarkerArray, "/mpc/markers", qos.COMMAND)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/mpc/diagnostics", qos.COMMAND)
        self.create_subscription(Odometry, "/state_estimate/odom", self._on_estimate, LATEST)
        self._joint_reader = PolledTopics(self)
        self._joint_reader.subscribe(JOINTS_TOPIC, JointState, LATEST)
        self.create_subscription(JointTrajectory, "/gait/contact_schedule", self._on_schedule,
                                 LATEST)
        self.create_subscription(TwistStamped, "/gait/cmd_vel_filtered", self._on_command,
                                 qos.COMMAND)
        # Wakes a tick whose inputs did not all come within input_wait; off while none waits.
        self._wait_timer = self.create_timer(p["input_wait"], self._flush_pending,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._wait_timer.cancel()
        self.create_timer(p["control_period"], self._watch_inputs)
        self.get_logger().info(
            f"centroidal MPC ready: N={config.horizon_nodes}, dt={config.horizon_dt} s, "
            f"{len(config.joints)} joints, start-up {self.mpc.startup_time:.1f} s")
        # Only the control loop runs at real-time priority: the seconds of start-up above
        # would otherwise hold a core from every other process.
        apply_realtime_priority(self, p["realtime_priority"])

    # ---- inputs ----------------------------------------------------------------------
    def _on_estimate(self, msg: Odometry) -> None:
        problem = odometry_problem(msg)
        if problem:
            self._warn("odom", f"/state_estimate/odom refused: {problem}")
            return
        t = stamp_to_seconds(msg.header.stamp)
        self._estimate = BaseEstimate(t, *odometry_arrays(msg))
        self._estimate_received = time.monotonic()
        self.cadence.arrived(t, self._estimate_received)
        if t + EPS >= self._next_tick:
            period = self.params["control_period"]
            self._next_tick = (np.floor(t / period + EPS) + 1.0) * period
            self._pending = (t, time.monotonic())
            self.clock_lag.arrived(t, self.get_clock().now().nanoseconds * 1e-9)
            self._wait_timer.reset()
            self._flush_pending()

    def _take_joints(self) -> None:
        """The newest /joint_states sample, if one came since the last take."""
        taken = self._joint_reader.take(JOINTS_TOPIC)
        if not taken:
            return
        msg = deserialize_message(taken[-1][0], JointState)
        problem = joint_state_problem(msg, MOTOR_JOINTS)
        if problem:
            self._warn("joint_states", f"/joint_states refused: {problem}")
            return
        positions, velocities = joint_state_maps(msg)
        self._joints = JointSample(stamp_to_seconds(msg.header.stamp), positions, velocities)
        self._joints_received = time.monotonic()

    def _on_schedule(self, msg: JointTrajectory) -> None:
        cfg = self.mpc.config
        try:
            self._schedule = contact_schedule_msg.decode(msg, cfg.horizon_nodes, cfg.horizon_dt)
        except contact_schedule_msg.ContactScheduleMessageError as exc:
            self.get_logger().warning(f"contact schedule refused: {exc}",
                                      throttle_duration_sec=THROTTLE)
            return
        self._flush_pending()

    def _on_command(self, msg: TwistStamped) -> None:
        c = (msg.twist.linear.x, msg.twist.linear.y, msg.twist.angular.z)
        if not all(np.isfinite(c)):
            self._warn("cmd_vel_filtered", "/gait/cmd_vel_filtered refused: non-finite command")
            return
        self._command = (*c, stamp_to_seconds(msg.header.stamp))

    # ---- ticks -----------------------------------------------------------------------
    def _inputs(self) -> TickInputs:
        self._take_joints()
        vx, vy, wz, stamp = self._command
        return TickInputs(self._estimate, self._joints, self._schedule, (vx, vy, wz), stamp,
                          time.monotonic() - self._estimate_received)

    def _flush_pending(self) -> None:
        if self._pending is None:
            return
        t, seen = self._pending
        self._take_joints()
        joints_ready = self._joints is not None and self._joints.stamp + EPS >= t
        schedule_ready = self._schedule is not None and self._schedule.t0 + EPS >= t
        waited = time.monotonic() - seen >= self.params["input_wait"] - 1e-3
        if (joints_ready and schedule_ready) or waited:
            self._pending = None
            self._wait_timer.cancel()
            self._run_tick(t, seen)

    def _watch_inputs(self) -> None:
        # Stale on both clocks: in lockstep sim time only moves on the simulator's timeout,
        # and after start-up queued estimates are old in sim time but fresh on the wall.
        now = self.get_clock().now().nanoseconds * 1e-9
        inputs = self._inputs()
        if self.tick.estimate_stale(inputs, now):
            self._publish(self.tick.step(inputs, now), None)

    def _run_tick(self, t: float, seen: float) -> None:
        was_fallen = self.tick.fallen
        outcome = self.tick.step(self._inputs(), t)
        if self.tick.fallen and not was_fallen:
            self.get_logger().error("estimated tilt beyond fall_tilt: fallen; holding the "
                                    "measured posture")
        self._publish(outcome, seen)
        # While the next estimate is still to come: due a period after this one arrived,
        # which is earlier than a period after it was seen when the node was busy then.
        period = self.tick.params.control_period
        due = self.cadence.due(t + period, self.clock_lag.rate)
        self.tick.prepare_next((seen + period if due is None else due) - time.monotonic())

    # ---- outputs ---------------------------------------------------------------------
    def _publish(self, outcome: TickOutcome, seen: float | None) -> None:
        """Publish a tick's command and diagnostics; ``seen`` = wall time its estimate
        arrived (None for a tick of the input watchdog)."""
        for note in outcome.notes:
            self._warn(note, note)
        if outcome.level == Level.WARN:
            self._warn(outcome.reason, outcome.reason if outcome.result is None
                       else f"MPC {outcome.reason}; previous plan shifted")
        # A plan is stamped with the state it answers; planned over a latency, its points
        # (and its sole wrenches) start that much later.
        stamp = seconds_to_stamp(outcome.state_time)
        command = outcome.command()
        if command is not None:
            self.pub_plan.publish(self._plan_message.fill(
                stamp, command.names, command.times, command.positions, command.velocities))
            for pub, msg in zip(self.pub_wrench, mpc_messages.sole_wrenches(
                    seconds_to_stamp(command.wrench_stamp), command.sole_wrenches),
                    strict=True):
                pub.publish(msg)
        level = bytes([int(outcome.level)])
        result = outcome.result
        if result is None or seen is None:
            self.pub_diag.publish(mpc_messages.diagnostics(stamp, level, outcome.reason,
                                                           self.tick.stats))
            return
        now = time.monotonic()
        lag = self.clock_lag.lag(outcome.state_time, seen, now)
        late = self.tick.record_latency(lag)
        latency = now - max(seen, self._joints_received)
        self.pub_diag.publish(mpc_messages.diagnostics(stamp, level, outcome.reason, {
            "solve_time_ms": f"{1e3 * result.solve_time:.2f}",
            "qp_iterations": result.qp_iterations, "cost": f"{result.cost:.6g}",
            "constraint_violation": f"{result.constraint_violation:.3g}",
            "cause": result.cause, "slack": f"{result.slack:.3g}",
            "latency_ms": f"{1e3 * latency:.2f}", "clock_lag_ms": f"{1e3 * lag:.1f}",
            "late": late, "state_time": f"{outcome.state_time:.6f}",
            "prepared": bool(result.extras.get("prepared", False)),
            "prepare_time_ms": f"{1e3 * result.extras.get('prepare_time', 0.0):.2f}",
            **self.tick.stats}))
        if outcome.state_time - self._visualized < self.params["visualization_period"] - EPS:
            return
        self._visualized = outcome.state_time
        plan_stamp = seconds_to_stamp(result.t0)
        self.pub_path.publish(mpc_messages.predicted_path(plan_stamp, result.com))
        data = self.mpc.data
        pin.framesForwardKinematics(self.mpc.model, data, result.q[0])
        corners = np.array([data.oMf[i].translation for i in self._corner_ids])
        self.pub_markers.publish(mpc_messages.markers(
            plan_stamp, corners, result.corner_forces[0], result.footholds))


def main(args: list[str] | None = None) -> int:
    return run_node(CentroidalMpcNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
