"""Start the closed-loop stack as real node processes and watch it from a test node.

The stack is the simulator in lockstep, the state estimator, the gait scheduler and the
centroidal MPC, each its own process with its YAML from ``config/``, over Fast DDS on
this test run's domain id. The observer node runs in the test process on its own
context: it records ground truth, the fall flag, the gait's filtered command and the
MPC's diagnostics, and publishes ``/cmd_vel`` from a command profile on sim time.
"""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np
import rclpy
from conftest import CONFIG_DIR, wait_for
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist, TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool

from nao_bringup.stack_layout import (
    STACK,
    TIMING_CONFIG,
    Pacing,
    imu_measures_yaw,
    node_overrides,
    ros_args,
)
from nao_ros_common import qos
from nao_ros_common.conversions import stamp_to_seconds

#: sim time (s) between two commands of a profile
COMMAND_PERIOD = 0.05

DEEP = QoSProfile(depth=5000, reliability=ReliabilityPolicy.RELIABLE,
                  history=HistoryPolicy.KEEP_LAST)


def node_args(name: str, overrides: dict[str, str] | None = None) -> list[str]:
    """A node's lockstep command line, as bringup builds it, plus ``overrides``."""
    args = ["--ros-args", "--params-file", str(CONFIG_DIR / f"{name}.yaml"),
            "--params-file", str(CONFIG_DIR / TIMING_CONFIG)]
    args += ros_args(node_overrides(name, Pacing(lockstep=True), imu_measures_yaw(CONFIG_DIR)))
    for key, value in (overrides or {}).items():
        args += ["-p", f"{key}:={value}"]
    return args


def start_stack(start_node, overrides: dict[str, dict[str, str]] | None = None) -> dict:
    """Start the four nodes; ``overrides[node][param] = value`` as ROS arguments."""
    overrides = overrides or {}
    return {name: start_node(pkg, name, *node_args(name, overrides.get(name)))
            for pkg, name in STACK}


class StackObserver:
    """Test-side node: ground truth, fall flag, filtered command, MPC diagnostics."""

    def __init__(self, profile: Callable[[float], tuple[float, float, float]] | None = None):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node("stack_observer", context=self.context)
        self.lock = threading.Lock()
        self.sim_time = 0.0
        self.odom: list[tuple[float, np.ndarray, np.ndarray]] = []
        self.filtered: list[tuple[float, float]] = []
        self.diagnostics: list[tuple[float, dict]] = []
        self.sole_force: dict[str, list[tuple[float, float]]] = {"l": [], "r": []}
        self.fallen = False
        self.profile = profile
        #: sim time (s) of the first MPC answer; profiles run on time since then
        self.control_start: float | None = None
        n = self.node
        n.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        n.create_subscription(Odometry, "/sim/ground_truth/odom", self._on_odom, DEEP)
        n.create_subscription(Bool, "/sim/fallen", self._on_fallen, qos.LATCHED)
        n.create_subscription(TwistStamped, "/gait/cmd_vel_filtered", self._on_filtered, DEEP)
        n.create_subscription(DiagnosticArray, "/mpc/diagnostics", self._on_diag, DEEP)
        for side in self.sole_force:
            n.create_subscription(WrenchStamped, f"/{side}_foot/wrench",
                                  self._sole_callback(side), DEEP)
        self.cmd_pub = n.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
        self._last_cmd_time = -1.0
        self._next_sample = 0  # index of the profile's next grid point to send
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(n)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _on_clock(self, msg: Clock) -> None:
        t = stamp_to_seconds(msg.clock)
        with self.lock:
            self.sim_time = t
        if self.profile is None:
            return
        start = self.control_start
        if start is None:
            if t - self._last_cmd_time >= COMMAND_PERIOD:
                self._last_cmd_time = t
                self.publish_command(0.0, 0.0, 0.0)
            return
        # Every point of the profile's grid is sent, in order, even when this thread
        # fell behind the clock: a short burst (a NaN) must not be skipped.
        k = max(self._next_sample, 0)
        while start + k * COMMAND_PERIOD <= t:
            self.publish_command(*self.profile(k * COMMAND_PERIOD))
            k += 1
        self._next_sample = k

    def publish_command(self, vx: float, vy: float, wz: float) -> None:
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        self.cmd_pub.publish(msg)

    def _on_odom(self, msg: Odometry) -> None:
        p, v = msg.pose.pose.position, msg.twist.twist.linear
        with self.lock:
            self.odom.append((stamp_to_seconds(msg.header.stamp), np.array([p.x, p.y, p.z]),
                              np.array([v.x, v.y, v.z])))

    def _sole_callback(self, side: str):
        def store(msg: WrenchStamped) -> None:
            with self.lock:
                self.sole_force[side].append((stamp_to_seconds(msg.header.stamp),
                                              msg.wrench.force.z))
        return store

    def unloaded_time(self, side: str, t0: float, t1: float, threshold: float = 1.0) -> float:
        """Sim time (s) within [t0, t1] that a sole carried less than ``threshold`` N."""
        with self.lock:
            samples = np.array([(t, f) for t, f in self.sole_force[side] if t0 <= t <= t1])
        if len(samples) < 2:
            return 0.0
        dt = np.median(np.diff(samples[:, 0]))
        return float(dt * np.count_nonzero(samples[:, 1] < threshold))

    def _on_fallen(self, msg: Bool) -> None:
        self.fallen = self.fallen or msg.data

    def _on_filtered(self, msg: TwistStamped) -> None:
        with self.lock:
            self.filtered.append((stamp_to_seconds(msg.header.stamp), msg.twist.linear.x))

    def _on_diag(self, msg: DiagnosticArray) -> None:
        status = msg.status[0]
        if self.control_start is None and any(kv.key == "solve_time_ms" for kv in status.values):
            self.control_start = stamp_to_seconds(msg.header.stamp)
        with self.lock:
            self.diagnostics.append((stamp_to_seconds(msg.header.stamp),
                                     {"message": status.message,
                                      **{kv.key: kv.value for kv in status.values}}))

    def wait_control(self, wall_timeout: float) -> float:
        """Wait for the MPC's first answer; its sim time (s)."""
        if not wait_for(lambda: self.control_start is not None, wall_timeout, period=0.1):
            raise AssertionError("the MPC never answered a tick")
        return self.control_start

    def latest_odom_time(self) -> float:
        with self.lock:
            return self.odom[-1][0] if self.odom else -1.0

    def wait_sim_time(self, t: float, wall_timeout: float) -> bool:
        """Wait until ground truth stamped at or after ``t`` (s) has been received."""
        return wait_for(lambda: self.latest_odom_time() >= t, wall_timeout, period=0.1)

    def position_at(self, t: float) -> np.ndarray:
        """Ground-truth torso position (m, world) at the first sample at or after t."""
        with self.lock:
            for stamp, p, _ in self.odom:
                if stamp >= t:
                    return p
        raise AssertionError(f"no ground truth at or after {t} s")

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
        self.thread.join(timeout=5.0)
