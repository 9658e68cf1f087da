"""``gait_scheduler``: the contact schedule over the MPC horizon, every control tick.

Subscribes ``/cmd_vel`` (geometry_msgs/Twist: linear.x, linear.y in m/s, angular.z in
rad/s; the other components are ignored) and ``/state_estimate/contacts``
(sensor_msgs/JointState from the estimator, position = contact flags) for touchdown
events and, with ``recovery_steps``, the newest ``/state_estimate/odom`` and
``/joint_states`` at each tick (read without callbacks): the estimated CoM, its velocity
and the sole corners, from which a capture point beyond the support polygon starts a
recovery step (:mod:`nao_locomotion.gait.capture_step`). At every multiple of
``control_period`` of the clock in use (sim time under the simulator) it publishes, on
the first contact message or clock reading at or after k * control_period (the
estimator sends a contact message per period, so in lockstep the tick of t_k uses the
contact measured at t_k):

* ``/gait/contact_schedule`` (trajectory_msgs/JointTrajectory, encoded by
  :mod:`nao_ros_common.contact_schedule_msg`): the schedule over the MPC horizon from
  the tick's time;
* ``/gait/cmd_vel_filtered`` (geometry_msgs/TwistStamped, frame "torso"): the clamped,
  acceleration-limited command the schedule was made for (the MPC should track it).

Services (std_srvs/Trigger):

* ``/stop``: a standing stop, whatever publishes ``/cmd_vel``: the command ramps to zero
  at the deceleration limits, the gait finishes its step (and its closing steps) and
  stands; ``/cmd_vel`` is ignored until ``/resume``;
* ``/resume``: ``/cmd_vel`` is followed again, from its next message;
* ``~/reset``: back to standing with a zero command (as after the clock going back).

Non-finite ``/cmd_vel`` is refused (the previous command stays), out-of-limit values are
clamped; both with a rate-limited warning. A request older than ``command_timeout``
(1 s) is replaced by zero: the robot stops when its teleop dies or goes quiet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from nao_locomotion.gait import (
    BalanceObservation,
    CommandFilterParams,
    GaitObservation,
    GaitParams,
    GaitScheduler,
    VelocityCommandFilter,
)
from nao_locomotion.loop.balance_observation import BalanceKinematics
from nao_locomotion.model import MOTOR_JOINTS, load_robot_model
from nao_locomotion.parameters import Param, build, param, same_param, schema
from nao_locomotion.stack_timing import StackTiming
from nao_ros_common import contact_schedule_msg, contacts_msg, qos
from nao_ros_common.conversions import (
    joint_state_maps,
    odometry_arrays,
    seconds_to_stamp,
    stamp_to_seconds,
    twist_tuple,
)
from nao_ros_common.message_checks import joint_state_problem, odometry_problem
from nao_ros_common.parameters import declare_schema
from nao_ros_common.polled_topics import PolledTopics
from nao_ros_common.process_priority import NICE_ADJUSTMENT_DOC, apply_nice_adjustment
from nao_ros_common.runner import run_node


@dataclass(frozen=True)
class GaitNodeParams:
    """What the node adds: its tick period (the stack's control period), measured contact."""

    control_period: float = same_param(StackTiming, "control_period")
    use_measured_contact: bool = param(True, "", "end swings early/late from "
                                       "/state_estimate/contacts")
    contact_timeout: float = param(0.1, "s", "measured contact older than this (clock in "
                                   "use) is not used", 0.001, 10.0)
    nice_adjustment: int = param(-10, *NICE_ADJUSTMENT_DOC)


NODE_SCHEMA: tuple[Param, ...] = schema(CommandFilterParams, GaitParams, GaitNodeParams)
THROTTLE = 2.0
LATEST_COMMAND = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                            history=HistoryPolicy.KEEP_LAST)
ESTIMATE_TOPIC, JOINTS_TOPIC = "/state_estimate/odom", "/joint_states"


class GaitSchedulerNode(Node):
    def __init__(self):
        super().__init__("gait_scheduler")
        self.params = declare_schema(self, NODE_SCHEMA)
        apply_nice_adjustment(self, self.params["nice_adjustment"])
        self.filter = VelocityCommandFilter(build(CommandFilterParams, self.params))
        self.scheduler = GaitScheduler(build(GaitParams, self.params))
        self._contact: tuple[float, tuple[bool, bool]] | None = None
        self.schedule_pub = self.create_publisher(JointTrajectory, "/gait/contact_schedule",
                                                  qos.COMMAND)
        self.command_pub = self.create_publisher(TwistStamped, "/gait/cmd_vel_filtered",
                                                 qos.COMMAND)
        # Both messages are refilled every tick (publish serialises them at once).
        self._schedule_msg = contact_schedule_msg.ContactScheduleMessage()
        self._command_msg = TwistStamped()
        self._command_msg.header.frame_id = "torso"
        # Only the newest request counts: a flood of /cmd_vel then costs one take per
        # wake-up instead of a callback per message, and cannot starve the ticks.
        self.create_subscription(Twist, "/cmd_vel", self._on_cmd_vel, LATEST_COMMAND)
        if self.params["use_measured_contact"]:
            self.create_subscription(JointState, "/state_estimate/contacts",
                                     self._on_contacts, qos.SENSOR)
        self._recovery_steps = 0
        self._balance_reader: PolledTopics | None = None
        self._estimate: tuple[float, tuple[np.ndarray, ...]] | None = None
        self._joints: tuple[float, dict[str, float], dict[str, float]] | None = None
        if self.params["recovery_steps"]:
            self._kinematics = BalanceKinematics(load_robot_model())
            self._balance_reader = PolledTopics(self)
            self._balance_reader.subscribe(ESTIMATE_TOPIC, Odometry, LATEST_COMMAND)
            self._balance_reader.subscribe(JOINTS_TOPIC, JointState, LATEST_COMMAND)
        self._t_last: float | None = None
        self._tick_index: int | None = None
        # Ticks sit on the grid k * control_period of the clock (where the MPC's ticks are),
        # whenever the node started: publish on crossing. The contact messages drive the
        # ticks; the clock poll is the fallback when they do not come (a coarse one then,
        # as each poll is an executor wake-up).
        poll = 0.5 if self.params["use_measured_contact"] else 0.1
        self.create_timer(poll * self.params["control_period"], self._poll)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_service(Trigger, "/stop", self._on_stop)
        self.create_service(Trigger, "/resume", self._on_resume)
        self.get_logger().info(
            f"gait: swing {self.params['swing_duration']} s, double support "
            f"{self.params['double_support_duration']} s, horizon "
            f"{self.params['horizon_nodes']} x {self.params['horizon_dt']} s")

    def _reset(self) -> None:
        self.filter.reset()
        self.scheduler.reset()
        self._contact = None
        self._estimate = self._joints = None
        self._recovery_steps = 0

    def _on_reset(self, _request, response):
        self._reset()
        response.success = True
        response.message = "gait reset: standing, command zero"
        self.get_logger().info(response.message)
        return response

    def _on_stop(self, _request, response):
        speed = self.filter.command
        self.filter.stop()
        response.success = True
        response.message = (f"stopping from vx {speed.vx:.2f} m/s, vy {speed.vy:.2f} m/s, "
                            f"wz {speed.wz:.2f} rad/s: the gait finishes its step and "
                            "stands; /cmd_vel ignored until /resume")
        self.get_logger().warning(response.message)
        return response

    def _on_resume(self, _request, response):
        response.success = self.filter.stopped
        self.filter.resume()
        response.message = ("resumed: /cmd_vel followed from its next message"
                            if response.success else "not stopped: nothing to resume")
        self.get_logger().info(response.message)
        return response

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_cmd_vel(self, msg: Twist) -> None:
        verdict = self.filter.request(*twist_tuple(msg), self._now())
        # A call site per kind of warning: rclpy throttles each on its own.
        if not verdict.accepted:  # noqa: SIM114
            self.get_logger().warning(f"/cmd_vel {verdict.reason}",
                                      throttle_duration_sec=THROTTLE)
        elif verdict.clamped:
            self.get_logger().warning(f"/cmd_vel {verdict.reason}",
                                      throttle_duration_sec=THROTTLE)

    def _on_contacts(self, msg: JointState) -> None:
        try:
            contacts = contacts_msg.decode(msg)
        except contacts_msg.ContactsMessageError as exc:
            self.get_logger().warning(f"/state_estimate/contacts refused: {exc}",
                                      throttle_duration_sec=THROTTLE)
            return
        self._contact = (contacts.t, contacts.contact)
        self._poll(contacts.t)

    def _measured(self, t: float) -> tuple[bool, bool] | None:
        if self._contact is None:
            return None
        stamp, flags = self._contact
        if abs(t - stamp) > self.params["contact_timeout"]:
            self.get_logger().warning("measured contact is stale; nominal step timing",
                                      throttle_duration_sec=THROTTLE)
            return None
        return flags

    def _balance(self, t: float) -> BalanceObservation | None:
        """The balance state of the newest estimate and joint states, when both are within
        ``contact_timeout`` of ``t`` (else no recovery steps this tick)."""
        reader = self._balance_reader
        if reader is None:
            return None
        for taken in reader.take(ESTIMATE_TOPIC)[-1:]:
            msg = deserialize_message(taken[0], Odometry)
            problem = odometry_problem(msg)
            if problem:
                self.get_logger().warning(f"{ESTIMATE_TOPIC} refused: {problem}",
                                          throttle_duration_sec=THROTTLE)
            else:
                self._estimate = (stamp_to_seconds(msg.header.stamp), odometry_arrays(msg))
        for taken in reader.take(JOINTS_TOPIC)[-1:]:
            msg = deserialize_message(taken[0], JointState)
            problem = joint_state_problem(msg, MOTOR_JOINTS)
            if problem:
                self.get_logger().warning(f"{JOINTS_TOPIC} refused: {problem}",
                                          throttle_duration_sec=THROTTLE)
            else:
                self._joints = (stamp_to_seconds(msg.header.stamp), *joint_state_maps(msg))
        if self._estimate is None or self._joints is None:
            return None
        timeout = self.params["contact_timeout"]
        if max(abs(t - self._estimate[0]), abs(t - self._joints[0])) > timeout:
            return None
        return self._kinematics.observe(*self._estimate[1], *self._joints[1:])

    def _poll(self, t_event: float = -np.inf) -> None:
        """Tick if the clock (or an event stamped ahead of it, s) crossed the grid."""
        t = max(self._now(), t_event)
        # Contact stamps run a little ahead of the clock, so going back within a period is
        # not a reset of the clock.
        if self._t_last is not None and t < self._t_last - self.params["control_period"]:
            self.get_logger().warning("clock went back: gait and command filter reset")
            self._reset()
            self._tick_index = None
        elif self._t_last is not None and t < self._t_last:
            return
        self._t_last = t
        index = int(np.floor(t / self.params["control_period"] + 1e-6))
        if index == self._tick_index:
            return
        self._tick_index = index
        self._tick(t)

    def _tick(self, t: float) -> None:
        command = self.filter.step(t)
        schedule = self.scheduler.step(
            GaitObservation(command, self._measured(t), self._balance(t)), t)
        if self.scheduler.recovery_steps != self._recovery_steps:
            self._recovery_steps = self.scheduler.recovery_steps
            self.get_logger().info(f"recovery step {self._recovery_steps} at {t:.2f} s")
        stamp = seconds_to_stamp(t)
        self.schedule_pub.publish(self._schedule_msg.fill(schedule, stamp))
        out = self._command_msg
        out.header.stamp = stamp
        out.twist.linear.x = command.command.vx
        out.twist.linear.y = command.command.vy
        out.twist.angular.z = command.command.wz
        self.command_pub.publish(out)


def main(args: list[str] | None = None) -> int:
    return run_node(GaitSchedulerNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
