"""Drive a named walking scenario through the running nodes and print its figures.

Run next to the stack, e.g.::

    bringup --lockstep --no-record &   # no --profile
    python -m nao_bringup.scenario_driver walk_fwd_0.2 --seed 1

On sim time it publishes the scenario's ``/cmd_vel`` requests (50 Hz) and pushes on
``/sim/external_wrench``, samples what happened once per 20 ms control tick —
ground-truth torso (``/sim/ground_truth/odom``), the estimate, joint states, FSR sole
forces, the schedule and the MPC diagnostics — and at the end prints one JSON line of
the same figures as ``scripts/run_scenarios.py`` (:func:`scenarios.evaluate`). Sole poses
are the forward kinematics of the true torso pose and the measured joint angles; a sole
is loaded by its FSR force; "standing" means a schedule with both soles in stance over
its whole horizon.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np
import pinocchio as pin
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool
from trajectory_msgs.msg import JointTrajectory

from nao_locomotion.loop.mpc_observation import mpc_observation
from nao_locomotion.loop.scenarios import SCENARIOS, Scenario, evaluate
from nao_locomotion.loop.stack_loop import TickRecord
from nao_locomotion.model import MOTOR_JOINTS, SOLE_FRAMES, load_robot_model
from nao_ros_common import contact_schedule_msg, qos
from nao_ros_common.discovery import localhost_by_default

TICK = 0.02  #: s, the control period the records are sampled at


def _stamp(header) -> float:
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


def _pose(msg: Odometry):
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    t, w = msg.twist.twist.linear, msg.twist.twist.angular
    return (np.array([p.x, p.y, p.z]), np.array([q.x, q.y, q.z, q.w]),
            np.array([t.x, t.y, t.z]), np.array([w.x, w.y, w.z]))


class ScenarioDriver(Node):
    """Publishes the scenario's commands and pushes; collects one TickRecord per tick."""

    def __init__(self, scenario: Scenario):
        super().__init__("scenario_driver", parameter_overrides=[
            Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self.scenario = scenario
        self.robot = load_robot_model()
        self.data = self.robot.model.createData()
        self.records: list[TickRecord] = []
        self.t_start: float | None = None
        self.done = False
        self._pushes = sorted(scenario.push_times().items())
        self._truth = self._estimate = self._joints = self._schedule = None
        self._diag: dict[str, str] = {}
        self._force = np.zeros(2)
        self._peak = np.zeros(len(MOTOR_JOINTS))
        self._fallen = False
        self._cmd = self.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
        self._push = self.create_publisher(WrenchStamped, "/sim/external_wrench", qos.COMMAND)
        sub = self.create_subscription
        sub(Clock, "/clock", self._on_clock, qos.CLOCK)
        sub(Odometry, "/sim/ground_truth/odom", self._on_truth, qos.SENSOR)
        sub(Odometry, "/state_estimate/odom", lambda m: setattr(self, "_estimate", m), qos.SENSOR)
        sub(JointState, "/joint_states", self._on_joints, qos.SENSOR)
        sub(JointTrajectory, "/gait/contact_schedule", self._on_schedule, qos.COMMAND)
        sub(DiagnosticArray, "/mpc/diagnostics", self._on_diag, qos.COMMAND)
        sub(Bool, "/sim/fallen", lambda m: setattr(self, "_fallen", bool(m.data)), qos.LATCHED)
        for i, sole in enumerate(SOLE_FRAMES):
            sub(WrenchStamped, f"/{sole[0]}_foot/wrench",
                lambda m, i=i: self._force.__setitem__(i, m.wrench.force.z), qos.SENSOR)

    def _on_clock(self, msg: Clock) -> None:
        t = msg.clock.sec + 1e-9 * msg.clock.nanosec
        if self.t_start is None:
            return
        rel = t - self.t_start
        vx, vy, wz = self.scenario.request(rel)
        cmd = Twist()
        cmd.linear.x, cmd.linear.y, cmd.angular.z = vx, vy, wz
        self._cmd.publish(cmd)
        while self._pushes and self._pushes[0][0] <= rel:
            _, force = self._pushes.pop(0)
            push = WrenchStamped()
            push.header.stamp = msg.clock
            push.header.frame_id = "world"
            push.wrench.force.x, push.wrench.force.y, push.wrench.force.z = force
            self._push.publish(push)
            self.get_logger().info(f"push {force} N at {rel:.2f} s")

    def _on_schedule(self, msg: JointTrajectory) -> None:
        try:
            self._schedule = contact_schedule_msg.decode(msg)
        except contact_schedule_msg.ContactScheduleMessageError as exc:
            self.get_logger().warning(f"contact schedule refused: {exc}",
                                      throttle_duration_sec=2.0)

    def _on_joints(self, msg: JointState) -> None:
        self._joints = msg
        index = {n: i for i, n in enumerate(msg.name)}
        speeds = [abs(msg.velocity[index[n]]) if n in index else 0.0 for n in MOTOR_JOINTS]
        self._peak = np.maximum(self._peak, speeds)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        for status in msg.status:
            if status.name == "centroidal_mpc":
                self._diag = {kv.key: kv.value for kv in status.values}
                self._diag["_status"] = status.message
                self._diag["_ok"] = status.level in (0, b"\x00")

    def _on_truth(self, msg: Odometry) -> None:
        t = _stamp(msg.header)
        self._truth = msg
        if self.t_start is None:
            if self._estimate is not None and self._joints is not None:
                self.t_start = t
            return
        rel = t - self.t_start
        if rel + 1e-9 >= TICK * (len(self.records) + 1):
            self.records.append(self._record(rel))
        if rel >= self.scenario.duration + self.scenario.offset or (
                self._fallen and self.records and self.records[-1].fallen):
            self.done = True

    def _record(self, rel: float) -> TickRecord:
        pos, quat, lin, ang = _pose(self._truth)
        est_pos, est_quat, est_lin, _ = _pose(self._estimate)
        names = list(self._joints.name)
        q_j = dict(zip(names, self._joints.position, strict=False))
        v_j = dict(zip(names, self._joints.velocity, strict=False))
        q, _ = mpc_observation(self.robot, pos, quat, lin, ang, q_j, v_j)
        model = self.robot.model
        pin.framesForwardKinematics(model, self.data, q)
        soles = [self.data.oMf[self.robot.frame_id(s)] for s in SOLE_FRAMES]
        rot = pin.Quaternion(quat[3], *quat[:3]).matrix()
        est_rot = pin.Quaternion(est_quat[3], *est_quat[:3]).matrix()
        schedule = np.ones(2) if self._schedule is None else self._schedule.contact[0].copy()
        standing = self._schedule is not None and bool(np.all(self._schedule.contact == 1.0))
        peak, self._peak = self._peak, np.zeros(len(MOTOR_JOINTS))
        diag = self._diag
        return TickRecord(
            t=rel, command=self.scenario.request(rel), true_position=pos,
            true_velocity_world=rot @ lin, true_yaw=math.atan2(rot[1, 0], rot[0, 0]),
            true_orientation=quat,
            true_sole_position=np.array([s.translation for s in soles]),
            true_sole_yaw=np.array([math.atan2(s.rotation[1, 0], s.rotation[0, 0])
                                    for s in soles]),
            estimated_position=est_pos, estimated_velocity_world=est_rot @ est_lin,
            estimated_orientation=est_quat, joint_speed_peak=peak,
            gait_mode="standing" if standing else "walking", schedule_contact=schedule,
            footholds=np.full((2, 3), np.nan),
            measured_contact=self._force > 5.0, true_sole_force_z=self._force.copy(),
            mpc_ok=bool(diag.get("_ok", False)), mpc_status=str(diag.get("_status", "")),
            solve_time=1e-3 * float(diag.get("solve_time_ms", "nan")),
            qp_iterations=int(diag.get("qp_iterations", 0)), fallen=self._fallen)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenario", choices=sorted(SCENARIOS))
    parser.add_argument("--seed", type=int, default=0, help="start phase (IMU noise is the "
                        "simulator's own parameter)")
    parser.add_argument("--duration", type=float, help="cut the scenario to this (s)")
    args, ros_args = parser.parse_known_args(argv)
    scenario = SCENARIOS[args.scenario].with_seed(args.seed)
    if args.duration:
        scenario = scenario.shortened(args.duration)
    localhost_by_default()
    rclpy.init(args=ros_args)
    node = ScenarioDriver(scenario)
    try:
        while rclpy.ok() and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    records = node.records
    node.destroy_node()
    rclpy.try_shutdown()
    if len(records) < 2:
        print(json.dumps({"scenario": scenario.name, "error": "no data recorded"}))
        return 1
    figures = evaluate(scenario, records)
    figures["source"] = "ros"
    print(json.dumps({k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                      for k, v in figures.items()}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
