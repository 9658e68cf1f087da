"""The state estimator's refilled messages are the ones built afresh, field by field."""

import numpy as np
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from nao_locomotion.estimation import BaseState
from nao_mpc_ros.estimator_messages import OdometryMessage
from nao_ros_common.contacts_msg import ContactsMessage, encode
from nao_ros_common.conversions import seconds_to_stamp


def fresh_odometry(s: BaseState, stamp, gyro_cov) -> Odometry:
    """The documented odometry built the plain way: a new message, list covariances."""
    odom = Odometry()
    odom.header.stamp = stamp
    odom.header.frame_id, odom.child_frame_id = "odom", "torso"
    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    p.x, p.y, p.z = (float(x) for x in s.position)
    q.x, q.y, q.z, q.w = (float(x) for x in s.orientation)
    lin, ang = odom.twist.twist.linear, odom.twist.twist.angular
    lin.x, lin.y, lin.z = (float(x) for x in s.linear_velocity_torso)
    ang.x, ang.y, ang.z = (float(x) for x in s.angular_velocity_torso)
    pose_cov, twist_cov = np.zeros((6, 6)), np.zeros((6, 6))
    pose_cov[:3, :3] = s.position_covariance
    twist_cov[:3, :3] = s.velocity_covariance_torso
    if s.orientation_covariance is not None:
        pose_cov[3:, 3:] = s.orientation_covariance
    if gyro_cov is not None:
        twist_cov[3:, 3:] = gyro_cov
    odom.pose.covariance = pose_cov.ravel().tolist()
    odom.twist.covariance = twist_cov.ravel().tolist()
    return odom


def random_state(rng, t: float, with_orientation_cov: bool) -> BaseState:
    def spd():
        m = rng.normal(size=(3, 3))
        return m @ m.T

    q = rng.normal(size=4)
    return BaseState(
        t=t, valid=True, position=rng.normal(size=3), orientation=q / np.linalg.norm(q),
        linear_velocity_torso=rng.normal(size=3), angular_velocity_torso=rng.normal(size=3),
        position_covariance=spd(), velocity_covariance_torso=spd(),
        orientation_covariance=spd() if with_orientation_cov else None)


def test_a_refilled_odometry_is_the_one_built_afresh():
    """Successive estimates, with and without the optional covariance blocks (a block
    that goes unknown must not keep the previous values)."""
    rng = np.random.default_rng(3)
    reused = OdometryMessage()
    for k, (orientation_cov, gyro) in enumerate([(True, True), (False, False), (True, False),
                                                 (False, True), (True, True)]):
        s = random_state(rng, 0.01 * k, orientation_cov)
        gyro_cov = np.diag(rng.uniform(1e-6, 1e-4, size=3)) if gyro else None
        stamp = seconds_to_stamp(s.t)
        expected = fresh_odometry(s, stamp, gyro_cov)
        sent = reused.fill(s, stamp, gyro_cov)
        assert sent == expected
        assert deserialize_message(serialize_message(sent), Odometry) == expected


def test_a_refilled_contacts_message_is_the_one_encoded_afresh():
    reused = ContactsMessage()
    for k, (flags, forces) in enumerate([((True, False), (48.5, 3.25)),
                                         ((False, True), (0.0, 51.0)),
                                         ((True, True), (np.float64(20.5), 22.0))]):
        stamp = seconds_to_stamp(0.01 * k)
        sent = reused.fill(np.array(flags), forces, stamp)
        expected = JointState(name=["l_sole", "r_sole"], position=[float(f) for f in flags],
                              effort=[float(f) for f in forces])
        expected.header.stamp = stamp
        assert sent == expected
        assert encode(flags, forces, stamp) == expected
