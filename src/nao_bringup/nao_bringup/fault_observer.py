"""A test-side rclpy node that watches a walking stack and drives its ``/cmd_vel``.

Used by ``scripts/node_deaths.py`` (the fault table's node-death rows): on sim time it
publishes ``speed`` m/s forward at 20 Hz from 0.5 s after the MPC's first plan, and keeps
what the rows are judged on: ground-truth position and horizontal speed, both soles' normal
forces, the fallen flag, when each node's output topic was last seen (wall and sim time;
the gait scheduler's filtered command only while it is non-zero),
the MPC's plans, and clients of the gait scheduler's ``/stop`` and ``/resume``.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool
from std_srvs.srv import Trigger

from nao_ros_common import qos
from nao_ros_common.conversions import stamp_to_seconds

LOADED = 5.0  # N: a sole carries weight
SWING = 1.0  # N: a sole is in the air
STILL = 0.02  # m/s
#: A filtered forward command above this (m/s) is the gait scheduler following /cmd_vel.
MOVING = 0.01


class Observer:
    """Watches the stack on sim time and publishes the walking command at 20 Hz."""

    def __init__(self, speed: float):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = n = Node("node_deaths_observer", context=self.context)
        self.speed = speed
        self.lock = threading.Lock()
        self.sim_time = 0.0
        self.fallen = False
        self.control_start: float | None = None
        self.force = {"l": 0.0, "r": 0.0}
        self.position = np.zeros(3)
        self.speed_xy = 0.0
        #: topic -> (wall, sim time) of its latest message
        self.seen: dict[str, tuple[float, float]] = {}
        self.plans: list[tuple[float, float]] = []  # (wall, sim time) of MPC plans
        self._last_cmd = -1.0
        self.cmd = n.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
        n.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        n.create_subscription(Bool, "/sim/fallen", self._on_fallen, qos.LATCHED)
        n.create_subscription(Odometry, "/sim/ground_truth/odom", self._on_truth, qos.SENSOR)
        n.create_subscription(DiagnosticArray, "/mpc/diagnostics", self._on_diag, qos.COMMAND)
        n.create_subscription(Odometry, "/state_estimate/odom",
                              lambda _: self._saw("/state_estimate/odom"), qos.SENSOR)
        n.create_subscription(TwistStamped, "/gait/cmd_vel_filtered", self._on_filtered,
                              qos.COMMAND)
        for side in self.force:
            n.create_subscription(WrenchStamped, f"/{side}_foot/wrench",
                                  self._on_wrench(side), qos.SENSOR)
        self.services = {name: n.create_client(Trigger, f"/{name}")
                         for name in ("stop", "resume")}
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(n)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _saw(self, topic: str) -> None:
        with self.lock:
            self.seen[topic] = (time.monotonic(), self.sim_time)

    def _on_filtered(self, msg: TwistStamped) -> None:
        # Seen only while it moves: a respawned gait scheduler is back once it follows
        # /cmd_vel again, not at its first (standing) schedule.
        if abs(msg.twist.linear.x) > MOVING:
            self._saw("/gait/cmd_vel_filtered")

    def _on_clock(self, msg: Clock) -> None:
        t = stamp_to_seconds(msg.clock)
        with self.lock:
            self.sim_time = t
        if t - self._last_cmd >= 0.05:
            self._last_cmd = t
            walking = self.control_start is not None and t >= self.control_start + 0.5
            out = Twist()
            out.linear.x = self.speed if walking else 0.0
            self.cmd.publish(out)

    def _on_fallen(self, msg: Bool) -> None:
        self.fallen = self.fallen or msg.data

    def _on_truth(self, msg: Odometry) -> None:
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        with self.lock:
            self.position = np.array([p.x, p.y, p.z])
            self.speed_xy = float(np.hypot(v.x, v.y))

    def _on_wrench(self, side: str):
        def store(msg: WrenchStamped) -> None:
            self.force[side] = msg.wrench.force.z
        return store

    def _on_diag(self, msg: DiagnosticArray) -> None:
        if not any(kv.key == "solve_time_ms" for kv in msg.status[0].values):
            return
        t = stamp_to_seconds(msg.header.stamp)
        with self.lock:
            if self.control_start is None:
                self.control_start = t
            self.plans.append((time.monotonic(), t))
            self.seen["/mpc/diagnostics"] = (time.monotonic(), t)

    def standing_still(self) -> bool:
        return (self.speed_xy < STILL and self.force["l"] > LOADED
                and self.force["r"] > LOADED)

    def swinging(self) -> bool:
        return min(self.force.values()) < SWING

    def call(self, name: str, timeout: float = 30.0) -> str:
        client = self.services[name]
        if not client.wait_for_service(timeout_sec=timeout):
            raise RuntimeError(f"/{name} not offered")
        future = client.call_async(Trigger.Request())
        if not wait(future.done, timeout):
            raise RuntimeError(f"/{name} did not answer")
        response = future.result()
        return f"{response.success}: {response.message}"

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def wait(predicate, timeout: float, period: float = 0.02) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(period)
    return bool(predicate())
