"""ros2msg schemas and type hashes against independent references.

The schema text must let an independent CDR decoder (mcap_ros2) decode what rclpy
serialised; the stored hash must equal the RIHS01 hash rosbags computes from its own
type definitions.
"""

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mcap.records import Schema
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from nao_locomotion.bag import MessageDefinitionError, msgdef

STACK_TYPES = [
    "rosgraph_msgs/msg/Clock", "sensor_msgs/msg/JointState", "sensor_msgs/msg/Imu",
    "geometry_msgs/msg/WrenchStamped", "nav_msgs/msg/Odometry", "std_msgs/msg/Bool",
    "std_msgs/msg/String", "geometry_msgs/msg/Twist", "trajectory_msgs/msg/JointTrajectory",
    "nav_msgs/msg/Path", "visualization_msgs/msg/MarkerArray",
    "diagnostic_msgs/msg/DiagnosticArray",
]


def decode(type_name: str, message) -> object:
    schema = Schema(id=1, name=type_name, encoding="ros2msg",
                    data=msgdef.ros2msg_schema(type_name).encode())
    return DecoderFactory().decoder_for("cdr", schema)(serialize_message(message))


@pytest.mark.parametrize("type_name", STACK_TYPES)
def test_type_hash_matches_rosbags(type_name):
    store = get_typestore(Stores.ROS2_JAZZY)
    assert msgdef.type_hash(type_name) == store.hash_rihs01(type_name)


@pytest.mark.parametrize("type_name", STACK_TYPES)
def test_schema_lists_each_dependency_once(type_name):
    text = msgdef.ros2msg_schema(type_name)
    sections = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert len(sections) == len(set(sections))
    assert f"MSG: {type_name.replace('/msg/', '/')}" not in sections
    assert text.count("=" * 80) == len(sections)


def test_joint_state_decodes_with_independent_decoder():
    msg = JointState(name=["HeadYaw", "LAnklePitch"], position=[0.1, -0.2],
                     velocity=[1.5, 2.5], effort=[])
    msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id = 12, 345, "torso"
    out = decode("sensor_msgs/msg/JointState", msg)
    assert out.name == ["HeadYaw", "LAnklePitch"]
    assert list(out.position) == [0.1, -0.2] and list(out.velocity) == [1.5, 2.5]
    assert (out.header.stamp.sec, out.header.stamp.nanosec) == (12, 345)
    assert out.header.frame_id == "torso"


def test_nested_and_fixed_arrays_decode():
    odom = Odometry(child_frame_id="torso")
    odom.pose.pose.position.x = 1.25
    odom.pose.covariance[35] = 7.0
    odom.twist.twist.angular.z = -0.5
    out = decode("nav_msgs/msg/Odometry", odom)
    assert out.child_frame_id == "torso" and out.pose.pose.position.x == 1.25
    assert out.pose.covariance[35] == 7.0 and out.twist.twist.angular.z == -0.5
    markers = MarkerArray(markers=[Marker(ns="forces", id=3, type=Marker.ARROW)])
    markers.markers[0].color.a = 0.5
    out = decode("visualization_msgs/msg/MarkerArray", markers)
    assert out.markers[0].ns == "forces" and out.markers[0].type == Marker.ARROW
    assert math.isclose(out.markers[0].color.a, 0.5)
    diag = DiagnosticArray(status=[DiagnosticStatus(name="mpc", values=[
        KeyValue(key="solve_time_ms", value="4.2")])])
    out = decode("diagnostic_msgs/msg/DiagnosticArray", diag)
    assert out.status[0].values[0].key == "solve_time_ms"


def test_unknown_type_is_a_clear_error():
    with pytest.raises(MessageDefinitionError, match=r"no_such_msgs/msg/Thing\.msg not found"):
        msgdef.ros2msg_schema("no_such_msgs/msg/Thing")
