"""Bad input rows of the fault table: a rogue publisher on the topics the estimator, the
MPC and the gait scheduler subscribe to. Each bad sample gets a rate-limited warning,
is refused (nothing is computed from it) and the node keeps running.

The nodes are real processes over DDS, started once per module; each test is one row.
Rows already covered elsewhere: NaN/inf ``/cmd_vel`` (test_gait_scheduler_node), NaN
accelerometer and infinite sole force (test_state_estimator_node), NaN or unknown-joint
plans, NaN sole wrench commands, wrong-frame pushes (test_sim_node); the simulator's
new rows are in test/integration/test_sim_bad_input.py.
"""

from __future__ import annotations

import math
import subprocess
import sys
import time

import pytest
from conftest import CONFIG_DIR, NodeProcess, wait_for
from gait_estimation_probe import Probe
from geometry_msgs.msg import TwistStamped, WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Imu, JointState
from test_state_estimator_node import DEEP, DEEP_QUEUE, T0, SensorFeed, standing_reference
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_locomotion.model import MOTOR_JOINTS
from nao_ros_common import qos
from nao_ros_common.conversions import seconds_to_duration, seconds_to_stamp, stamp_to_seconds
from nao_ros_common.message_checks import joint_state_problem

pytestmark = pytest.mark.integration
#: rclpy's throttle in the nodes (s): at most one line per call site per period.
THROTTLE = 2.0
TIMING = str(CONFIG_DIR / "stack_timing.yaml")


def refusals(node: NodeProcess, text: str) -> int:
    return sum(text in line for line in node.output().splitlines())


def rate_limited(node: NodeProcess, text: str, seconds: float) -> bool:
    """At least one line with ``text`` and no more than the throttle allows."""
    n = refusals(node, text)
    return 1 <= n <= seconds / THROTTLE + 2


@pytest.fixture(scope="module")
def nodes(tmp_path_factory):
    log_dir = tmp_path_factory.mktemp("bad_input")
    started = {
        "state_estimator": NodeProcess("nao_mpc_ros", "state_estimator",
                                       ["--ros-args", *DEEP_QUEUE, "-p",
                                        "publish_every_sample:=true"], log_dir),
        "centroidal_mpc": NodeProcess("nao_mpc_ros", "centroidal_mpc", [
            "--ros-args", "--params-file", str(CONFIG_DIR / "centroidal_mpc.yaml"),
            "--params-file", TIMING], log_dir),
        "gait_scheduler": NodeProcess("nao_mpc_ros", "gait_scheduler", [
            "--ros-args", "--params-file", str(CONFIG_DIR / "gait_scheduler.yaml"),
            "--params-file", TIMING], log_dir),
    }
    assert wait_for(lambda: "centroidal MPC ready" in started["centroidal_mpc"].output(),
                    120.0), started["centroidal_mpc"].output()
    yield started
    for node in started.values():
        node.stop()


@pytest.fixture(scope="module")
def probe():
    p = Probe("rogue_publisher")
    p.subscribe(Odometry, "/state_estimate/odom", DEEP)
    p.subscribe(JointTrajectory, "/gait/contact_schedule", qos.COMMAND)
    yield p
    p.close()


@pytest.fixture(scope="module")
def feed(nodes, probe):
    """A sensor feed the estimator answers (warmed up: discovery done)."""
    _, quat, joints = standing_reference()
    f = SensorFeed(probe, joints)
    f.quat = quat
    f.t = T0
    # The MPC takes /joint_states too: both readers must have matched before a case runs.
    assert wait_for(lambda: f.connected() and f.joint_pub.get_subscription_count() >= 2,
                    20.0)
    for _ in range(500):
        f.publish(f.t, quat)
        f.t += 0.002
        if probe.messages("/state_estimate/odom"):
            break
        time.sleep(0.01)
    assert probe.messages("/state_estimate/odom"), nodes["state_estimator"].output()
    return f


def estimates_at(probe, t: float) -> int:
    return sum(abs(stamp_to_seconds(m.header.stamp) - t) < 1e-6
               for m in probe.messages("/state_estimate/odom"))


def refused_samples(feed, probe, publish_bad, seconds: float = 2.5) -> list[float]:
    """Publish bad samples (``publish_bad(t)``) at 100 Hz for ``seconds``, then a good
    one; returns the bad stamps after the good one's estimate came back."""
    bad = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        publish_bad(feed.t)
        bad.append(feed.t)
        feed.t += 0.01
        time.sleep(0.01)
    good = feed.t
    feed.publish(good, feed.quat)
    feed.t += 0.01
    assert wait_for(lambda: estimates_at(probe, good) == 1, 10.0)
    return bad


def joint_state(names, positions=None, velocities=None, t=0.0) -> JointState:
    msg = JointState()
    msg.header.stamp = seconds_to_stamp(t)
    msg.name = list(names)
    msg.position = [0.1] * len(names) if positions is None else list(positions)
    msg.velocity = [0.0] * len(names) if velocities is None else list(velocities)
    return msg


BAD_JOINT_STATES = {
    "missing": (joint_state(MOTOR_JOINTS[:-1]), f"missing joints ['{MOTOR_JOINTS[-1]}']"),
    "extra_unknown": (joint_state([*MOTOR_JOINTS, "LToe"]), "unknown joints ['LToe']"),
    "repeated": (joint_state([*MOTOR_JOINTS[:-1], MOTOR_JOINTS[0]]), "repeated joint names"),
    "short_positions": (joint_state(MOTOR_JOINTS, positions=[0.1] * 24),
                        "24 position values for 25 names"),
    "long_velocities": (joint_state(MOTOR_JOINTS, velocities=[0.0] * 26),
                        "26 velocity values for 25 names"),
    "nan": (joint_state(MOTOR_JOINTS, positions=[math.nan] + [0.1] * 24),
            "non-finite position"),
}


@pytest.mark.parametrize("case", sorted(BAD_JOINT_STATES))
def test_joint_state_check_names_the_problem(case):
    msg, reason = BAD_JOINT_STATES[case]
    assert joint_state_problem(msg, MOTOR_JOINTS) == reason
    assert joint_state_problem(joint_state(MOTOR_JOINTS[::-1]), MOTOR_JOINTS) == ""
    assert joint_state_problem(joint_state(MOTOR_JOINTS, velocities=[]), MOTOR_JOINTS) == ""


def publish_sample(feed, t: float, quat=None, forces=(26.0, 26.0),
                   joints: JointState | None = None) -> None:
    """One sensor sample at ``t``; ``joints`` replaces its joint states (stamped ``t``)."""
    if joints is None:
        feed.publish(t, feed.quat if quat is None else quat, forces)
        return
    for pub, fz in zip(feed.wrench_pub, forces, strict=True):
        w = WrenchStamped()
        w.header.stamp = seconds_to_stamp(t)
        w.wrench.force.z = float(fz)
        pub.publish(w)
    imu = Imu()
    imu.header.stamp = seconds_to_stamp(t)
    imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = (
        float(c) for c in feed.quat)
    imu.linear_acceleration.z = 9.81
    feed.imu_pub.publish(imu)
    joints.header.stamp = seconds_to_stamp(t)
    feed.joint_pub.publish(joints)


@pytest.mark.parametrize("case", sorted(BAD_JOINT_STATES))
def test_bad_joint_states_are_refused_by_estimator_and_mpc(nodes, probe, feed, case):
    template, reason = BAD_JOINT_STATES[case]
    text = f"/joint_states refused: {reason}"
    before = {n: refusals(nodes[n], text) for n in ("state_estimator", "centroidal_mpc")}
    start = time.monotonic()
    bad = refused_samples(feed, probe, lambda t: publish_sample(feed, t, joints=template))
    elapsed = time.monotonic() - start
    assert all(estimates_at(probe, t) == 0 for t in bad)
    for name in ("state_estimator", "centroidal_mpc"):
        node = nodes[name]
        assert node.alive(), node.output()
        assert wait_for(lambda n=node, b=before[name]: refusals(n, text) > b, 5.0), \
            node.output()[-3000:]
        assert refusals(node, text) - before[name] <= elapsed / THROTTLE + 2


@pytest.mark.parametrize("quat, reason", [
    ((math.nan, 0.0, 0.0, 1.0), "non-finite IMU orientation"),
    ((0.0, 0.0, 0.0, 2.0), "IMU quaternion norm 2 is not 1"),
    ((0.0, 0.0, 0.0, 0.0), "IMU quaternion norm 0 is not 1"),
], ids=["nan", "norm2", "zero"])
def test_bad_imu_is_refused(nodes, probe, feed, quat, reason):
    start = time.monotonic()
    bad = refused_samples(feed, probe, lambda t: publish_sample(feed, t, quat=quat))
    node = nodes["state_estimator"]
    assert all(estimates_at(probe, t) == 0 for t in bad)
    assert node.alive() and rate_limited(node, reason, time.monotonic() - start + 60), \
        node.output()[-3000:]


def test_nan_sole_wrench_is_refused(nodes, probe, feed):
    bad = refused_samples(feed, probe,
                          lambda t: publish_sample(feed, t, forces=(math.nan, 26.0)))
    node = nodes["state_estimator"]
    assert all(estimates_at(probe, t) == 0 for t in bad)
    assert node.alive() and "refused: non-finite sole forces" in node.output()


def schedule(names, points=26, values=2) -> JointTrajectory:
    msg = JointTrajectory()
    msg.joint_names = list(names)
    for k in range(points):
        pt = JointTrajectoryPoint()
        pt.positions = [1.0] * values
        pt.velocities = [0.0] * values
        pt.effort = [0.0] * values
        pt.time_from_start = seconds_to_duration(0.02 * k)
        msg.points.append(pt)
    return msg


@pytest.mark.parametrize("msg, reason", [
    (schedule(["l_foot", "r_foot"]), "joint_names ['l_foot', 'r_foot'] are not"),
    (schedule(["l_sole", "r_sole"], values=3), "point 0 has 3 positions, not 2"),
    (schedule(["l_sole", "r_sole"], points=10), "horizon 9 x 0.02 s is not the expected"),
], ids=["names", "values", "points"])
def test_bad_contact_schedule_is_refused_by_mpc(nodes, probe, msg, reason):
    pub = probe.publisher(JointTrajectory, "/gait/contact_schedule", qos.COMMAND)
    node = nodes["centroidal_mpc"]
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    end = time.monotonic() + 2.5
    while time.monotonic() < end:
        pub.publish(msg)
        time.sleep(0.01)
    assert wait_for(lambda: reason in node.output(), 5.0), node.output()[-3000:]
    assert node.alive() and rate_limited(node, "contact schedule refused", 600.0)


@pytest.mark.parametrize("msg, reason", [
    (joint_state(["l_foot", "r_sole"]), "names ['l_foot', 'r_sole'] are not"),
    (joint_state(["l_sole", "r_sole"], positions=[1.0]), "1 position values for 2 names"),
], ids=["names", "lengths"])
def test_bad_contacts_are_refused_by_gait_scheduler(nodes, probe, msg, reason):
    pub = probe.publisher(JointState, "/state_estimate/contacts", qos.SENSOR)
    node = nodes["gait_scheduler"]
    assert wait_for(lambda: pub.get_subscription_count() > 0, 10.0)
    # Longer than the throttle: the previous case's refusal (same call site) may have
    # spoken just before this one starts.
    end = time.monotonic() + THROTTLE + 0.5
    while time.monotonic() < end:
        pub.publish(msg)
        time.sleep(0.01)
    assert wait_for(lambda: reason in node.output(), 5.0), node.output()[-3000:]
    assert node.alive()


def test_bad_estimate_and_filtered_command_are_refused_by_mpc(nodes, probe):
    node = nodes["centroidal_mpc"]
    odom_pub = probe.publisher(Odometry, "/state_estimate/odom", qos.SENSOR)
    cmd_pub = probe.publisher(TwistStamped, "/gait/cmd_vel_filtered", qos.COMMAND)
    assert wait_for(lambda: odom_pub.get_subscription_count() > 0
                    and cmd_pub.get_subscription_count() > 0, 10.0)
    nan_odom, tilted = Odometry(), Odometry()
    nan_odom.pose.pose.position.x = math.nan
    nan_odom.pose.pose.orientation.w = 1.0
    tilted.pose.pose.orientation.w = 3.0
    cmd = TwistStamped()
    cmd.twist.linear.x = math.inf
    for msg, pub in ((nan_odom, odom_pub), (cmd, cmd_pub)):
        for _ in range(50):
            pub.publish(msg)
            time.sleep(0.01)
    assert wait_for(lambda: "/state_estimate/odom refused: non-finite pose" in node.output()
                    and "/gait/cmd_vel_filtered refused: non-finite" in node.output(), 5.0), \
        node.output()[-3000:]
    time.sleep(THROTTLE + 0.1)
    for _ in range(50):
        odom_pub.publish(tilted)
        time.sleep(0.01)
    assert wait_for(lambda: "orientation quaternion norm 3 is not 1" in node.output(), 5.0)
    assert node.alive()


FLOODER = """
import sys, time
import rclpy
from geometry_msgs.msg import Twist
from nao_ros_common import qos
rclpy.init()
node = rclpy.create_node("cmd_vel_flooder")
pub = node.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
while pub.get_subscription_count() == 0:
    time.sleep(0.01)
msg, sent, end = Twist(), 0, time.monotonic() + float(sys.argv[1])
msg.linear.x = 0.1
while time.monotonic() < end:
    pub.publish(msg)
    sent += 1
print(sent, flush=True)
"""


def test_cmd_vel_flood_leaves_the_gait_ticking(nodes, probe):
    """Another process floods /cmd_vel as fast as it can: the schedule keeps coming."""
    node = nodes["gait_scheduler"]
    seconds = 4.0
    flooder = subprocess.Popen([sys.executable, "-c", FLOODER, str(seconds)],
                               stdout=subprocess.PIPE, text=True)
    try:
        time.sleep(1.0)  # the flooder's discovery
        start = len(probe.messages("/gait/contact_schedule"))
        time.sleep(2.0)
        rate = (len(probe.messages("/gait/contact_schedule")) - start) / 2.0
        sent = int(flooder.communicate(timeout=30)[0].split()[-1])
    finally:
        flooder.kill()
    assert sent > 1000, sent
    assert node.alive()
    # The gait ticks every 20 ms of its clock; a flood that starved it would stop them (a
    # loaded machine slows them, hence the margin).
    assert rate > 20.0, (rate, sent)
