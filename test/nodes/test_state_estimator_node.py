"""The state_estimator node as a real process over DDS, fed synthetic sensor topics."""

import math
import time

import numpy as np
import pinocchio as pin
import pytest
from conftest import CONFIG_DIR, wait_for
from gait_estimation_probe import Probe
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.qos import QoSProfile
from sensor_msgs.msg import Imu, JointState
from std_srvs.srv import Trigger

from nao_locomotion.model import MOTOR_JOINTS, SOLE_FRAMES, load_robot_model
from nao_ros_common import qos
from nao_ros_common.conversions import seconds_to_stamp, stamp_to_seconds

pytestmark = pytest.mark.integration
#: Deep queues on the test side: what is checked is the node, not the test's own DDS
#: history while the machine is loaded.
DEEP = QoSProfile(depth=1000, reliability=qos.SENSOR.reliability, history=qos.SENSOR.history)
YAW = 0.5
T0 = 100.0
#: The shipped YAML (a shallow sensor queue, for the wall clock) with a deep queue: the
#: test feeds samples faster than a loaded machine may take them, and counts every one.
DEEP_QUEUE = ("--params-file", str(CONFIG_DIR / "state_estimator.yaml"),
              "-p", "sensor_queue_depth:=500")


def standing_reference():
    """Torso pose of the nominal stance turned by YAW, feet midpoint at the origin."""
    robot = load_robot_model()
    q = robot.nominal_configuration()
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.0, 0.0, YAW)).coeffs()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    mid = 0.5 * sum(data.oMf[robot.frame_id(f)].translation for f in SOLE_FRAMES)
    joints = {j: q[robot.q_index[j]] for j in MOTOR_JOINTS}
    return q[:3] - [mid[0], mid[1], 0.0], q[3:7], joints


class SensorFeed:
    def __init__(self, probe, joints):
        self.joint_pub = probe.publisher(JointState, "/joint_states", DEEP)
        self.imu_pub = probe.publisher(Imu, "/imu", DEEP)
        self.wrench_pub = [probe.publisher(WrenchStamped, f"/{s}/wrench", DEEP)
                           for s in ("l_foot", "r_foot")]
        self.joints = joints

    def connected(self):
        return all(p.get_subscription_count() > 0
                   for p in (self.joint_pub, self.imu_pub, *self.wrench_pub))

    def publish(self, t, quat, forces=(26.0, 26.0), accel=(0.0, 0.0, 9.81),
                gyro=(0.0, 0.0, 0.2), imu=True):
        stamp = seconds_to_stamp(t)
        js = JointState()
        js.header.stamp = stamp
        js.name = list(self.joints)
        js.position = [float(v) for v in self.joints.values()]
        js.velocity = [0.0] * len(js.name)
        # Streams interleave in any order: send the wrenches first.
        for pub, fz in zip(self.wrench_pub, forces, strict=True):
            w = WrenchStamped()
            w.header.stamp = stamp
            w.wrench.force.z = float(fz)
            pub.publish(w)
        if imu:
            m = Imu()
            m.header.stamp = stamp
            m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = (
                float(c) for c in quat)
            m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = gyro
            (m.linear_acceleration.x, m.linear_acceleration.y,
             m.linear_acceleration.z) = accel
            self.imu_pub.publish(m)
        self.joint_pub.publish(js)


def warm_up(feed, probe, quat, node):
    """Publish until the node answers: samples sent before discovery completes are lost."""
    assert wait_for(feed.connected, 20.0), node.output()
    for k in range(500):
        feed.publish(T0 - 10.0 + 0.002 * k, quat)
        if probe.messages("/state_estimate/odom"):
            break
        time.sleep(0.01)
    assert probe.messages("/state_estimate/odom"), node.output()


@pytest.fixture
def probe():
    p = Probe("estimator_probe")
    p.subscribe(Odometry, "/state_estimate/odom", DEEP)
    p.subscribe(JointState, "/state_estimate/contacts", DEEP)
    yield p
    p.close()


def test_estimator_node_publishes_odom_and_contacts(start_node, probe):
    node = start_node("nao_mpc_ros", "state_estimator", "--ros-args",
                      *DEEP_QUEUE)
    position, quat, joints = standing_reference()
    feed = SensorFeed(probe, joints)
    warm_up(feed, probe, quat, node)
    n = 200
    for k in range(n):
        forces = (26.0, 26.0) if k < 150 else (50.0, 1.0)   # right sole unloaded at the end
        feed.publish(T0 + 0.002 * k, quat, forces)
        time.sleep(0.002)
    # The estimate: at the first sample of every 20 ms period (the MPC's tick).
    samples = T0 + 0.002 * np.arange(n)
    index = np.floor(samples / 0.02 + 1e-6)
    firsts = samples[np.r_[True, index[1:] != index[:-1]]]
    last_stamp = seconds_to_stamp(firsts[-1])
    assert wait_for(lambda: probe.messages("/state_estimate/odom")[-1].header.stamp ==
                    last_stamp, 10.0), node.output()
    odoms = [m for m in probe.messages("/state_estimate/odom")
             if stamp_to_seconds(m.header.stamp) >= T0]
    stamps = [stamp_to_seconds(m.header.stamp) for m in odoms]
    np.testing.assert_allclose(stamps, firsts, atol=1e-9)
    last = odoms[-1]
    assert (last.header.frame_id, last.child_frame_id) == ("odom", "torso")
    p = last.pose.pose.position
    np.testing.assert_allclose([p.x, p.y, p.z], position, atol=2e-3)
    o = last.pose.pose.orientation
    assert abs(np.dot([o.x, o.y, o.z, o.w], quat)) == pytest.approx(1.0, abs=1e-9)
    v = last.twist.twist.linear
    assert math.hypot(v.x, v.y, v.z) < 0.02
    assert last.twist.twist.angular.z == pytest.approx(0.2)
    cov = np.array(last.pose.covariance).reshape(6, 6)
    assert np.all(np.diag(cov)[:3] > 0.0)
    # Contacts: at the first sample of every 20 ms period and when a flag changes.
    contacts = [m for m in probe.messages("/state_estimate/contacts")
                if stamp_to_seconds(m.header.stamp) >= T0]
    times = np.array([stamp_to_seconds(m.header.stamp) for m in contacts])
    periods = np.floor(times / 0.02 + 1e-6)
    expected = np.unique(np.floor((T0 + 0.002 * np.arange(n)) / 0.02 + 1e-6))
    np.testing.assert_array_equal(np.unique(periods), expected)
    flags = [tuple(m.position) for m in contacts]
    changes = [k for k in range(1, len(flags)) if flags[k] != flags[k - 1]]
    assert len(contacts) == len(expected) + sum(periods[k] == periods[k - 1] for k in changes)
    assert contacts[0].name == ["l_sole", "r_sole"]
    assert all(f == (1.0, 1.0) for f, t in zip(flags, times, strict=True)
               if t < T0 + 0.002 * 150 - 1e-9)
    assert flags[-1] == (1.0, 0.0)
    assert len(changes) == 1 and times[changes[0]] >= T0 + 0.002 * 150 - 1e-9
    assert list(contacts[-1].effort) == [50.0, 1.0]

    # ~/reset: the next sample initialises the filter again (and says so in the log).
    client = probe.node.create_client(Trigger, "/state_estimator/reset")
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(Trigger.Request())
    assert wait_for(future.done, 10.0) and future.result().success
    feed.publish(T0 + 0.002 * n, quat)
    assert wait_for(lambda: "estimator restarted" in node.output(), 10.0), node.output()
    assert node.alive()


def test_estimator_node_refuses_bad_samples_and_reports_silent_streams(start_node, probe):
    # Every sample published: which sample was refused shows in the stamps.
    node = start_node("nao_mpc_ros", "state_estimator", "--ros-args",
                      *DEEP_QUEUE, "-p", "stale_timeout:=0.5", "-p",
                      "publish_every_sample:=true")
    _, quat, joints = standing_reference()
    feed = SensorFeed(probe, joints)
    warm_up(feed, probe, quat, node)
    for k in range(20):
        feed.publish(T0 + 0.002 * k, quat)
        time.sleep(0.002)
    assert wait_for(lambda: probe.messages("/state_estimate/odom")[-1].header.stamp ==
                    seconds_to_stamp(T0 + 0.038), 10.0)
    probe.received["/state_estimate/odom"].clear()
    feed.publish(T0 + 0.040, quat, accel=(math.nan, 0.0, 9.81))
    feed.publish(T0 + 0.042, quat, forces=(math.inf, 26.0))
    feed.publish(T0 + 0.044, quat)
    assert wait_for(lambda: len(probe.messages("/state_estimate/odom")) == 1, 10.0)
    assert stamp_to_seconds(probe.messages("/state_estimate/odom")[-1].header.stamp) == \
        pytest.approx(T0 + 0.044)
    assert wait_for(lambda: "refused: non-finite accelerometer" in node.output(), 5.0)
    # The IMU goes silent while the other streams flow: nothing is published.
    for k in range(400):
        feed.publish(T0 + 0.046 + 0.002 * k, quat, imu=False)
        time.sleep(0.003)
    assert len(probe.messages("/state_estimate/odom")) == 1
    assert wait_for(lambda: "['imu'] silent" in node.output(), 5.0), node.output()
    assert node.alive()


def test_estimator_node_refuses_inconsistent_contact_thresholds(start_node):
    node = start_node("nao_mpc_ros", "state_estimator", "--ros-args",
                      *DEEP_QUEUE, "-p",
                      "contact_off_force:=20.0")
    assert node.proc.wait(30.0) == 2
    assert "contact_off_force (20.0 N) must be below contact_on_force" in node.output()
