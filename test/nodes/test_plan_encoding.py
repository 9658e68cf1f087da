"""The plan's wire format against rclpy's serializer of the same JointTrajectory."""

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_mpc_ros.plan_encoding import PlanMessage
from nao_ros_common.conversions import seconds_to_duration, seconds_to_stamp

NAMES = ("LHipYawPitch", "LHipRoll", "a", "bc", "RAnkleRoll")  # every padding case


def _reference(stamp, names, times, positions, velocities) -> JointTrajectory:
    msg = JointTrajectory(joint_names=list(names))
    msg.header.stamp = stamp
    msg.points = [JointTrajectoryPoint(positions=q.tolist(), velocities=v.tolist(),
                                       time_from_start=seconds_to_duration(float(t)))
                  for t, q, v in zip(times, positions, velocities, strict=True)]
    return msg


def test_plan_bytes_are_the_message_rclpy_serializes():
    rng = np.random.default_rng(11)
    plan = PlanMessage()
    # Node times with a latency, one just below a whole second (the nanosecond carry),
    # a single-point posture, and the layout changing back and forth.
    for names, times in ((NAMES, 0.006 + 0.02 * np.arange(26)),
                         (NAMES, np.array([0.0, 0.9999999999, 1.0, 2.5])),
                         (NAMES[:1], np.zeros(1)), (NAMES, 0.02 * np.arange(26))):
        positions = rng.normal(size=(len(times), len(names)))
        velocities = rng.normal(size=(len(times), len(names)))
        stamp = seconds_to_stamp(float(rng.uniform(0.0, 1e4)))
        data = plan.fill(stamp, names, times, positions, velocities)
        reference = _reference(stamp, names, times, positions, velocities)
        assert deserialize_message(data, JointTrajectory) == reference
        # The same bytes as rclpy's but for the alignment padding, which Fast CDR leaves
        # unset (and for the spare bytes it allocates at the end).
        wire = serialize_message(reference)
        assert len(wire) >= len(data)
        assert deserialize_message(wire[:len(data)], JointTrajectory) == reference
