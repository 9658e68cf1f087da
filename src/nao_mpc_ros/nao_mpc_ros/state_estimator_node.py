"""``state_estimator``: base pose and twist from /imu, /joint_states and the foot wrenches.

Subscribes ``/imu`` (sensor_msgs/Imu), ``/joint_states`` (sensor_msgs/JointState),
``/l_foot/wrench`` and ``/r_foot/wrench`` (geometry_msgs/WrenchStamped, sole frame:
force z = normal force, torque x/y about the sole origin = centre of pressure).
Messages are matched by stamp into samples; each sample is one
:class:`~nao_locomotion.estimation.StateEstimator` step. Publishes, stamped with the
sample's time:

* ``/state_estimate/odom`` (nav_msgs/Odometry): frame "odom" (the estimator's own,
  drifting frame), child "torso"; pose = torso in odom; twist linear and angular in
  torso axes; covariances from the filter (pose: position block, orientation block from
  the IMU; twist: linear block in torso axes, angular block from the IMU); at the first
  sample of every ``control_period`` (the MPC's tick), or at every sample with
  ``publish_every_sample``;
* ``/state_estimate/contacts`` (sensor_msgs/JointState, encoded by
  :mod:`nao_ros_common.contacts_msg`): the contact flags the estimator used and the
  measured normal forces; published when a flag changes and at the first sample of every
  ``control_period`` (the gait scheduler ticks on it), not at every sample.

Service ``~/reset`` (std_srvs/Trigger) restarts the filter (the next sample initialises
it); it also restarts by itself after a sample gap, a clock going back, or a jump of the
stance kinematics (the robot was moved, as by the simulator's reset).

No estimate is published from an incomplete or refused sample (non-finite values,
joint states that do not name exactly the 25 motor joints with matching array lengths
(:func:`~nao_ros_common.message_checks.joint_state_problem`), a sensor stream gone
silent): the node warns, rate-limited, and
waits; it never extrapolates. It never reads ground truth.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger

from nao_locomotion.estimation import (
    BaseState,
    EstimatorObservation,
    EstimatorParams,
    Sample,
    SampleSynchronizer,
    StateEstimator,
)
from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.parameters import Param, build, param, same_param, schema
from nao_locomotion.stack_timing import StackTiming
from nao_mpc_ros.estimator_messages import OdometryMessage
from nao_ros_common import contacts_msg, qos
from nao_ros_common.conversions import stamp_to_seconds
from nao_ros_common.message_checks import joint_state_problem
from nao_ros_common.parameters import declare_schema
from nao_ros_common.process_priority import NICE_ADJUSTMENT_DOC, apply_nice_adjustment
from nao_ros_common.runner import run_node


@dataclass(frozen=True)
class EstimatorNodeParams:
    """What the node adds to the estimator: sample matching, stream watch, queues, the
    contacts' period (the stack's control period: the gait scheduler ticks on them)."""

    sync_tolerance: float = param(5e-4, "s", "largest stamp difference between the "
                                  "messages of one sample", 0.0, 0.1)
    stale_timeout: float = param(1.0, "s (wall)", "a sensor stream silent this long is "
                                 "reported stale", 0.01, 60.0)
    sensor_queue_depth: int = param(
        5, "messages", "history per sensor subscription: shallow on the wall clock, so a "
        "node that falls behind drops old samples instead of fusing a growing backlog; deep "
        "in lockstep and bounded real time (bringup and the launch file set 500: the "
        "simulator may send a control period in one burst)", 1, 10000)
    publish_every_sample: bool = param(
        False, "", "publish /state_estimate/odom at every sensor sample instead of at the "
        "first sample of each control period: the MPC reads one estimate per tick, and "
        "each message costs every subscriber a wake-up")
    control_period: float = same_param(StackTiming, "control_period")
    nice_adjustment: int = param(-10, *NICE_ADJUSTMENT_DOC)


NODE_SCHEMA: tuple[Param, ...] = schema(EstimatorParams, EstimatorNodeParams)
STREAMS = ("joint_states", "imu", "l_foot", "r_foot")
THROTTLE = 2.0


def _imu_covariance(values) -> np.ndarray | None:
    """The 3x3 covariance of an Imu field, None when unknown (element 0 = -1)."""
    cov = np.asarray(values, dtype=float).reshape(3, 3)
    return None if cov[0, 0] < 0.0 else cov


class StateEstimatorNode(Node):
    def __init__(self):
        super().__init__("state_estimator")
        self.params = declare_schema(self, NODE_SCHEMA)
        apply_nice_adjustment(self, self.params["nice_adjustment"])
        self.estimator = StateEstimator(build(EstimatorParams, self.params))
        self.sync = SampleSynchronizer(STREAMS, self.params["sync_tolerance"])
        self.odom_pub = self.create_publisher(Odometry, "/state_estimate/odom", qos.SENSOR)
        self.contact_pub = self.create_publisher(JointState, "/state_estimate/contacts",
                                                 qos.SENSOR)
        self._odom_msg = OdometryMessage()
        self._contacts_msg = contacts_msg.ContactsMessage()
        sensor_in = QoSProfile(depth=self.params["sensor_queue_depth"],
                               reliability=qos.SENSOR.reliability, history=qos.SENSOR.history)
        self.create_subscription(JointState, "/joint_states",
                                 lambda m: self._on("joint_states", m), sensor_in)
        self.create_subscription(Imu, "/imu", lambda m: self._on("imu", m), sensor_in)
        self.create_subscription(WrenchStamped, "/l_foot/wrench",
                                 lambda m: self._on("l_foot", m), sensor_in)
        self.create_subscription(WrenchStamped, "/r_foot/wrench",
                                 lambda m: self._on("r_foot", m), sensor_in)
        self._received = dict.fromkeys(STREAMS)
        self._started = time.monotonic()
        self._dropped_reported = 0
        self.create_timer(0.25, self._check_streams,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.create_service(Trigger, "~/reset", self._on_reset)
        self._published = 0
        self._odom_period: int | None = None  # control period of the last estimate sent
        self._contacts_sent: tuple[tuple[bool, ...], int] | None = None  # (flags, period index)
        self.get_logger().info("estimating from /imu, /joint_states, /l_foot/wrench, "
                               "/r_foot/wrench")

    def _on_reset(self, _request, response):
        self.estimator.reset()
        self.sync.reset()
        response.success = True
        response.message = "estimator reset: the next sample initialises it"
        self.get_logger().info(response.message)
        return response

    def _on(self, key: str, msg) -> None:
        if key == "joint_states":
            problem = joint_state_problem(msg, MOTOR_JOINTS)
            if problem:
                self.get_logger().warning(f"/joint_states refused: {problem}",
                                          throttle_duration_sec=THROTTLE)
                return
        self._received[key] = time.monotonic()
        for sample in self.sync.add(key, stamp_to_seconds(msg.header.stamp), msg):
            self._process(sample)

    def _process(self, sample: Sample) -> None:
        joints: JointState = sample.messages["joint_states"]
        imu: Imu = sample.messages["imu"]
        names = tuple(joints.name)
        velocities = (np.asarray(joints.velocity) if len(joints.velocity) == len(names)
                      else None)
        o, w, a = imu.orientation, imu.angular_velocity, imu.linear_acceleration
        obs = EstimatorObservation(
            joint_names=names, joint_positions=np.asarray(joints.position),
            joint_velocities=velocities,
            imu_orientation=np.array([o.x, o.y, o.z, o.w]),
            imu_angular_velocity=np.array([w.x, w.y, w.z]),
            imu_linear_acceleration=np.array([a.x, a.y, a.z]),
            sole_normal_force=np.array([sample.messages[k].wrench.force.z
                                        for k in ("l_foot", "r_foot")]),
            sole_torque=np.array([[sample.messages[k].wrench.torque.x,
                                   sample.messages[k].wrench.torque.y]
                                  for k in ("l_foot", "r_foot")]),
            orientation_covariance=_imu_covariance(imu.orientation_covariance))
        state = self.estimator.step(obs, sample.t)
        if not state.valid:
            self.get_logger().warning(f"sensor sample at {sample.t:.3f} s refused: "
                                      f"{state.reason}; no estimate published",
                                      throttle_duration_sec=THROTTLE)
            return
        if state.restarted and self._published:
            self.get_logger().info(f"estimator restarted at {sample.t:.3f} s (sample gap, "
                                   "clock reset or the robot moved)")
        # Contacts first: the gait scheduler ticks on them and the MPC waits for its
        # schedule, so they lead the estimate the MPC ticks on.
        index = int(np.floor(sample.t / self.params["control_period"] + 1e-6))
        self._publish_contacts(state, joints.header.stamp, index)
        if self.params["publish_every_sample"] or index != self._odom_period:
            self._odom_period = index
            self._publish(state, joints.header.stamp,
                          _imu_covariance(imu.angular_velocity_covariance))
        self._published += 1

    def _publish(self, s: BaseState, stamp, gyro_cov: np.ndarray | None) -> None:
        self.odom_pub.publish(self._odom_msg.fill(s, stamp, gyro_cov))

    def _publish_contacts(self, s: BaseState, stamp, index: int) -> None:
        # Every sample would be 100 messages/s for a 50 Hz reader: on change and per period.
        flags = tuple(bool(c) for c in s.contact)
        if self._contacts_sent == (flags, index):
            return
        self._contacts_sent = (flags, index)
        self.contact_pub.publish(self._contacts_msg.fill(flags, s.sole_normal_force, stamp))

    def _check_streams(self) -> None:
        now = time.monotonic()
        timeout = self.params["stale_timeout"]
        ages = {k: now - (t if t is not None else self._started)
                for k, t in self._received.items()}
        silent = [k for k, age in ages.items() if age > timeout]
        flowing = [k for k, age in ages.items() if age < 0.5 * timeout]
        if self.sync.dropped > self._dropped_reported:
            self._dropped_reported = self.sync.dropped
            self.get_logger().warning(f"{self.sync.dropped} incomplete sensor samples "
                                      "dropped so far", throttle_duration_sec=THROTTLE)
        if not silent:
            return
        if not flowing:
            self.get_logger().warning(f"no sensor data for over {timeout:.1f} s (simulator "
                                      "paused or not running); no estimate published",
                                      throttle_duration_sec=THROTTLE * 5)
        else:
            self.get_logger().warning(f"sensor streams {silent} silent for over "
                                      f"{timeout:.1f} s while others flow; no estimate "
                                      "published", throttle_duration_sec=THROTTLE)


def main(args: list[str] | None = None) -> int:
    return run_node(StateEstimatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
