"""The mujoco_sim node as a real process over DDS (loopback, own domain id)."""

from __future__ import annotations

import json
import re
import struct
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
import rclpy
from conftest import CONFIG_DIR, wait_for
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Bool, String
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_locomotion.model import MOTOR_JOINTS, NOMINAL_JOINT_ANGLES
from nao_ros_common import qos
from nao_ros_common.conversions import seconds_to_duration, stamp_to_seconds

pytestmark = pytest.mark.integration

SENSORS = {"/joint_states": JointState, "/imu": Imu, "/l_foot/wrench": WrenchStamped,
           "/r_foot/wrench": WrenchStamped, "/sim/ground_truth/odom": Odometry}
LATCHED = {"/sim/fallen": Bool, "/robot_description": String}
PERIOD = 0.02
RATE = 100.0  # the shipped publish_rate (NAO's DCM cycle)
#: The test subscriber takes sensor messages raw (deserialising thousands per second
#: in Python would make the test, not the simulator, the bottleneck) with a deep
#: history, so the rates measured are the simulator's.
DEEP = QoSProfile(depth=2000, reliability=ReliabilityPolicy.RELIABLE,
                  history=HistoryPolicy.KEEP_LAST)


def ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Controller:
    """A test-side node: records every topic and can answer control ticks like an MPC."""

    def __init__(self, answer_ticks: bool):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node("sim_test_controller", context=self.context)
        self.lock = threading.Lock()
        self.received = {t: [] for t in [*SENSORS, *LATCHED, "/clock"]}
        self.answered_ns = -1
        self.asked_ns = -1
        self.stop_after_ns = 1 << 62
        self.first_answer_ns: int | None = None
        self.answer_span_ns = 1 << 62
        self.answer_delay = 0.0  # wall s between a tick's clock and its plan
        self.allowed_lag_ns = 0  # how far past the answered period the clock may run
        self.violations = []
        for topic, kind in SENSORS.items():
            self.node.create_subscription(kind, topic, self._store(topic), DEEP, raw=True)
        for topic, kind in LATCHED.items():
            self.node.create_subscription(kind, topic, self._store(topic), qos.LATCHED)
        self.node.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        self.plan_pub = self.node.create_publisher(JointTrajectory, "/mpc/joint_trajectory",
                                                   qos.COMMAND)
        self.push_pub = self.node.create_publisher(WrenchStamped, "/sim/external_wrench",
                                                   qos.COMMAND)
        self.wrench_pub = self.node.create_publisher(WrenchStamped, "/mpc/l_foot/wrench_cmd",
                                                     qos.COMMAND)
        self.reset_client = self.node.create_client(Trigger, "/mujoco_sim/reset")
        self.answer_ticks = answer_ticks
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _store(self, topic):
        def store(msg):
            with self.lock:
                self.received[topic].append(msg)
        return store

    def _on_clock(self, msg: Clock) -> None:
        t = ns(msg.clock)
        with self.lock:
            self.received["/clock"].append(t)
        if not self.answer_ticks:
            return
        # Lockstep contract: nothing past the next tick before this tick's plan.
        with self.lock:
            answered = self.answered_ns
        if answered >= 0 and t > answered + PERIOD * 1e9 + self.allowed_lag_ns + 1:
            self.violations.append((answered, t))
        tick = int(PERIOD * 1e9)
        if t % tick == 0 and t > self.asked_ns and t <= self.stop_after_ns:
            if self.first_answer_ns is None:
                self.first_answer_ns = t
                self.stop_after_ns = min(self.stop_after_ns, t + self.answer_span_ns)
            self.asked_ns = t
            if self.answer_delay > 0.0:
                threading.Timer(self.answer_delay, self._answer, (msg.clock, t)).start()
            else:
                self._answer(msg.clock, t)

    def _answer(self, stamp, t: int) -> None:
        with self.lock:
            self.answered_ns = max(self.answered_ns, t)
        self.plan_pub.publish(standing_plan(stamp))

    def messages(self, topic):
        with self.lock:
            msgs = list(self.received[topic])
        if topic in SENSORS:
            return [deserialize_message(m, SENSORS[topic]) for m in msgs]
        return msgs

    def stamps(self, topic) -> np.ndarray:
        """Header stamps (s) of a raw sensor topic: the header leads each message's CDR."""
        with self.lock:
            raw = list(self.received[topic])
        return np.array([(lambda s, n: s + 1e-9 * n)(*struct.unpack_from("<iI", m, 4))
                         for m in raw])

    def last(self, topic):
        with self.lock:
            return deserialize_message(self.received[topic][-1], SENSORS[topic])

    def sim_time(self) -> float:
        clocks = self.messages("/clock")
        return clocks[-1] * 1e-9 if clocks else -1.0

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=5.0)


def standing_plan(stamp, positions=None, names=None):
    msg = JointTrajectory()
    msg.header.stamp = stamp
    msg.joint_names = list(names or MOTOR_JOINTS)
    for k in range(3):
        pt = JointTrajectoryPoint()
        pt.positions = positions or [NOMINAL_JOINT_ANGLES.get(n, 0.0) for n in msg.joint_names]
        pt.velocities = [0.0] * len(pt.positions)
        pt.time_from_start = seconds_to_duration(0.025 * k)
        msg.points.append(pt)
    return msg


@pytest.fixture
def controller(request):
    c = Controller(answer_ticks=getattr(request, "param", False))
    yield c
    c.close()


def start_sim(start_node, *params):
    args = ["--ros-args", "--params-file", str(CONFIG_DIR / "mujoco_sim.yaml")]
    for p in params:
        args += ["-p", p]
    return start_node("nao_sim_bridge", "mujoco_sim", *args)


LISTENER = textwrap.dedent("""
    import json, sys, time
    import rclpy
    from rclpy.node import Node
    from nao_ros_common import qos
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import Bool, String
    topics = {"/clock": (Clock, qos.CLOCK), "/joint_states": (JointState, qos.SENSOR),
              "/imu": (Imu, qos.SENSOR), "/l_foot/wrench": (WrenchStamped, qos.SENSOR),
              "/r_foot/wrench": (WrenchStamped, qos.SENSOR),
              "/sim/ground_truth/odom": (Odometry, qos.SENSOR),
              "/sim/fallen": (Bool, qos.LATCHED), "/robot_description": (String, qos.LATCHED)}
    rclpy.init()
    node = Node("listener")
    counts = dict.fromkeys(topics, 0)
    for name, (kind, profile) in topics.items():
        def count(msg, name=name):
            counts[name] += 1
        node.create_subscription(kind, name, count, profile)
    # Until every topic came (or the timeout): the simulator may take long to start.
    end = time.monotonic() + float(sys.argv[1])
    while time.monotonic() < end and not all(counts.values()):
        rclpy.spin_once(node, timeout_sec=0.05)
    print(json.dumps(counts))
""")


@pytest.mark.parametrize("controller", [True], indirect=True)
def test_lockstep_rates_clock_and_a_second_subscriber(start_node, controller, tmp_path):
    listener = subprocess.Popen([sys.executable, "-c", LISTENER, "90"],
                                stdout=subprocess.PIPE, text=True)
    # The sim free-runs until it discovers the test's plan publisher; from the first
    # tick answered, answer 2 s of ticks; lockstep then holds the sim (timeout 30 s).
    controller.answer_span_ns = 2_000_000_000
    # ideal: the FSR sum below is exact there (nao's pads have offsets, nonlinearity).
    sim = start_sim(start_node, "pacing:=lockstep", "lockstep_timeout:=30.0",
                    "profile:=ideal")
    try:
        assert wait_for(lambda: controller.first_answer_ns is not None, 60.0), sim.output()
        end = (controller.first_answer_ns + controller.answer_span_ns) * 1e-9
        assert wait_for(lambda: controller.sim_time() >= end, 60.0), sim.output()
        assert wait_for(lambda: all(len(controller.stamps(t)) and controller.stamps(t)[-1]
                                    >= end for t in SENSORS), 30.0)
    finally:
        out, _ = listener.communicate(timeout=120)
    assert sim.alive()
    assert not controller.violations, controller.violations[:5]

    clocks = np.array(controller.messages("/clock"))
    assert np.all(np.diff(clocks) > 0), "clock not strictly increasing"

    # Rates in sim time over the 2 s answered in lockstep.
    start = controller.first_answer_ns * 1e-9
    for topic in SENSORS:
        stamps = controller.stamps(topic)
        window = stamps[(stamps > start) & (stamps <= end)]
        assert len(window) / (end - start) == pytest.approx(RATE, rel=0.05), topic
        assert np.all(np.diff(stamps) > 0), topic
    js = controller.last("/joint_states")
    assert list(js.name) == list(MOTOR_JOINTS)
    assert len(js.position) == len(js.velocity) == len(js.effort) == 25
    assert controller.last("/l_foot/wrench").header.frame_id == "l_sole"
    odom = controller.last("/sim/ground_truth/odom")
    assert (odom.header.frame_id, odom.child_frame_id) == ("world", "torso")
    assert odom.pose.pose.position.z > 0.28
    # Standing: the FSR wrenches carry the weight (5.305 kg).
    wl, wr = (controller.last(t).wrench.force.z for t in ("/l_foot/wrench", "/r_foot/wrench"))
    assert wl + wr == pytest.approx(5.305 * 9.81, rel=0.02)
    imu = controller.last("/imu")
    assert imu.linear_acceleration.z == pytest.approx(9.81, abs=0.2)
    assert [m.data for m in controller.messages("/sim/fallen")] == [False]
    assert "<robot" in controller.messages("/robot_description")[0].data

    counts = json.loads(out)
    assert all(n > 0 for n in counts.values()), counts


def test_bad_commands_are_refused_without_crash_and_watchdog_reports(start_node, controller):
    sim = start_sim(start_node, "pacing:=realtime", "command_timeout:=0.2")
    assert wait_for(lambda: controller.sim_time() > 0.5, 30.0), sim.output()
    assert wait_for(lambda: controller.plan_pub.get_subscription_count() > 0, 10.0)
    assert wait_for(lambda: controller.push_pub.get_subscription_count() > 0, 10.0)
    now = Clock()

    def stamp():
        t = controller.messages("/clock")[-1]
        now.clock.sec, now.clock.nanosec = divmod(t, 1_000_000_000)
        return now.clock

    nan = [NOMINAL_JOINT_ANGLES.get(n, 0.0) for n in MOTOR_JOINTS]
    nan[5] = float("nan")
    controller.plan_pub.publish(standing_plan(stamp(), positions=nan))
    assert wait_for(lambda: "NaN" in sim.output(), 10.0), sim.output()
    # Refusals are logged rate-limited (one line per 2 s and call site).
    time.sleep(2.5)
    controller.plan_pub.publish(standing_plan(stamp(), positions=[0.0], names=["LToe"]))
    bad_wrench = WrenchStamped()
    bad_wrench.header.frame_id = "l_sole"
    bad_wrench.wrench.force.z = float("inf")
    controller.wrench_pub.publish(bad_wrench)
    bad_push = WrenchStamped()
    bad_push.header.frame_id = "torso"
    controller.push_pub.publish(bad_push)
    assert wait_for(lambda: sim.output().count("refused") >= 4, 10.0), sim.output()
    out = sim.output()
    assert "NaN" in out and "unknown joints" in out and "'world'" in out

    controller.plan_pub.publish(standing_plan(stamp()))
    assert wait_for(lambda: "watchdog" in sim.output(), 10.0), sim.output()
    t_before = controller.sim_time()
    assert wait_for(lambda: controller.sim_time() > t_before + 1.0, 10.0)
    assert sim.alive()
    assert [m.data for m in controller.messages("/sim/fallen")] == [False]


def test_push_moves_the_torso_a_shove_fells_it_and_reset_restores_it(start_node, controller):
    sim = start_sim(start_node, "pacing:=realtime", "push_duration:=0.1")
    assert wait_for(lambda: controller.sim_time() > 0.5, 30.0), sim.output()
    assert wait_for(lambda: controller.push_pub.get_subscription_count() > 0, 10.0)
    x0 = controller.last("/sim/ground_truth/odom").pose.pose.position.x
    push = WrenchStamped()
    push.header.frame_id = "world"
    push.wrench.force.x = 20.0
    t_push = controller.sim_time()
    controller.push_pub.publish(push)
    assert wait_for(lambda: controller.sim_time() > t_push + 0.5, 10.0)

    def after(t):
        return [m for m in controller.messages("/sim/ground_truth/odom")
                if stamp_to_seconds(m.header.stamp) > t]
    peak_vx = max(m.twist.twist.linear.x for m in after(t_push))
    peak_dx = max(m.pose.pose.position.x for m in after(t_push)) - x0
    assert peak_vx > 0.03, peak_vx
    assert peak_dx > 0.002, peak_dx

    assert controller.reset_client.wait_for_service(timeout_sec=10.0)
    future = controller.reset_client.call_async(Trigger.Request())
    assert wait_for(future.done, 10.0)
    assert future.result().success
    t_reset = controller.sim_time()
    assert wait_for(lambda: controller.sim_time() > t_reset + 0.2, 10.0)
    x_after = after(t_reset)[-1].pose.pose.position.x
    assert x_after == pytest.approx(x0, abs=2e-3)
    # A hard, long shove fells the robot: /sim/fallen turns true; reset stands it up.
    shove = WrenchStamped()
    shove.header.frame_id = "world"
    shove.wrench.force.y = 60.0
    for _ in range(5):
        controller.push_pub.publish(shove)
        time.sleep(0.1)
    assert wait_for(lambda: any(m.data for m in controller.messages("/sim/fallen")), 15.0), \
        sim.output()
    future = controller.reset_client.call_async(Trigger.Request())
    assert wait_for(future.done, 10.0) and future.result().success
    assert wait_for(lambda: not controller.messages("/sim/fallen")[-1].data, 10.0)
    assert [m.data for m in controller.messages("/sim/fallen")] == [False, True, False]

    clocks = np.array(controller.messages("/clock"))
    assert np.all(np.diff(clocks) > 0)
    assert sim.alive()


@pytest.mark.parametrize("param,reason", [("control_mode:=stiff", "control_mode"),
                                          ("timestep:=0.0015", "whole number of timesteps")])
def test_bad_parameters_are_refused_at_start(start_node, param, reason):
    sim = start_sim(start_node, param)
    assert wait_for(lambda: not sim.alive(), 30.0)
    assert sim.proc.returncode == 2
    assert "refusing to start" in sim.output() and reason in sim.output()


@pytest.mark.parametrize("controller", [True], indirect=True)
def test_bounded_real_time_slows_down_for_a_slow_controller(start_node, controller):
    # A controller three times slower than real time (60 ms per 20 ms tick), then silent.
    controller.answer_delay = 0.06
    controller.allowed_lag_ns = 1 << 62  # not checked until the sim takes its plans
    controller.answer_span_ns = 2_000_000_000
    sim = start_sim(start_node, "pacing:=realtime", "max_controller_lag:=0.02",
                    "lockstep_timeout:=2.0", "stats_period:=1.0")
    assert wait_for(lambda: controller.plan_pub.get_subscription_count() > 0, 60.0)
    assert wait_for(lambda: re.search(r"waited for the controller [1-9]", sim.output()),
                    30.0), sim.output()
    time.sleep(0.2)
    with controller.lock:
        controller.violations.clear()
        controller.allowed_lag_ns = 20_000_000
    start, wall0 = controller.sim_time(), time.monotonic()
    time.sleep(1.5)
    rtf = (controller.sim_time() - start) / (time.monotonic() - wall0)
    # Paced by the controller: 20 ms of sim time per 60 ms answer (not the wall clock).
    assert 0.2 <= rtf <= 0.5, rtf
    assert not controller.violations, controller.violations[:5]
    # Silent controller (its publisher stays): one bounded wait, then real time again.
    assert wait_for(lambda: controller.sim_time() * 1e9 > controller.stop_after_ns, 30.0)
    released = sim.output().count("past the controller lag bound: advancing")
    assert wait_for(lambda: sim.output().count("past the controller lag bound: advancing")
                    > released, 30.0), sim.output()
    t_silent = controller.sim_time()
    time.sleep(1.5)
    # Released: it moves again (held at the bound it would not move at all).
    assert controller.sim_time() - t_silent > 0.3
    assert sim.alive()


def test_lockstep_waits_for_a_silent_controller_only_up_to_the_timeout(start_node, controller):
    # The test's plan publisher exists but never answers.
    sim = start_sim(start_node, "pacing:=lockstep", "lockstep_timeout:=0.25")
    assert wait_for(lambda: "lockstep: no plan" in sim.output(), 30.0), sim.output()
    # From the first /clock the test has: before it sim_time() is -1, and the 0.16 s the
    # world then ran read as 1.16 s (the flaky failures of this test).
    assert wait_for(lambda: controller.sim_time() >= 0.0, 30.0)
    t0, wall0 = controller.sim_time(), time.monotonic()
    time.sleep(2.0)
    advanced = controller.sim_time() - t0
    ticks = advanced / PERIOD
    # One control period per timeout (0.25 s): about 8 ticks in 2 s, far from free-running.
    assert 3 <= ticks <= 9, (advanced, time.monotonic() - wall0)
    assert sim.alive()
