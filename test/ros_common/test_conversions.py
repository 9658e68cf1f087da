"""Message conversions round-trip exactly."""

import numpy as np
import pytest
from geometry_msgs.msg import Wrench
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from nao_ros_common.conversions import (
    duration_to_seconds,
    fill_wrench,
    joint_state_maps,
    odometry_arrays,
    seconds_to_duration,
    seconds_to_stamp,
    stamp_to_seconds,
    wrench_arrays,
)


@pytest.mark.parametrize("t", [0.0, 0.02, 1.999999999, 12345.678901234, 0.9999999996])
def test_time_round_trip(t):
    stamp = seconds_to_stamp(t)
    assert 0 <= stamp.nanosec < 1_000_000_000
    assert stamp_to_seconds(stamp) == pytest.approx(t, abs=1e-9)
    assert duration_to_seconds(seconds_to_duration(t)) == pytest.approx(t, abs=1e-9)


def test_joint_state_maps_without_velocities():
    msg = JointState(name=["a", "b"], position=[0.1, 0.2])
    positions, velocities = joint_state_maps(msg)
    assert positions == {"a": 0.1, "b": 0.2}
    assert velocities == {"a": 0.0, "b": 0.0}


def test_odometry_and_wrench_arrays():
    msg = Odometry()
    msg.pose.pose.position.x, msg.pose.pose.position.z = 1.0, 0.3
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.y = 0.2
    msg.twist.twist.angular.z = -0.5
    p, quat, lin, ang = odometry_arrays(msg)
    np.testing.assert_array_equal(p, [1.0, 0.0, 0.3])
    np.testing.assert_array_equal(quat, [0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(lin, [0.0, 0.2, 0.0])
    np.testing.assert_array_equal(ang, [0.0, 0.0, -0.5])
    force, torque = np.array([1.0, 2.0, 3.0]), np.array([-1.0, 0.5, 0.0])
    f, t = wrench_arrays(fill_wrench(Wrench(), force, torque))
    np.testing.assert_array_equal(f, force)
    np.testing.assert_array_equal(t, torque)
