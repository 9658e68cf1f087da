"""/gait/contact_schedule encoding: exact round trips, the documented wire format, and
malformed or mismatched messages refused with the reason."""

import copy
import re

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from nao_locomotion.gait import ContactSchedule, GaitScheduler
from nao_locomotion.gait.command_filter import FilteredCommand, VelocityCommand
from nao_locomotion.gait.gait_scheduler import GaitObservation
from nao_ros_common.contact_schedule_msg import (
    ContactScheduleMessage,
    ContactScheduleMessageError,
    decode,
    encode,
)
from nao_ros_common.conversions import (
    duration_to_seconds,
    seconds_to_duration,
    seconds_to_stamp,
)


def walking_schedule(t: float = 12.34) -> ContactSchedule:
    scheduler = GaitScheduler()
    walk = VelocityCommand(vx=0.1)
    command = FilteredCommand(walk, walk)
    for k in range(round(t / 0.02)):
        schedule = scheduler.step(GaitObservation(command), k * 0.02)
    return schedule


def test_a_walking_schedule_round_trips_exactly():
    schedule = walking_schedule()
    assert np.any(schedule.contact == 0.0) and np.any(schedule.swing_vz != 0.0)
    back = decode(encode(schedule, seconds_to_stamp(schedule.t0)), 25, 0.02)
    assert back.t0 == pytest.approx(schedule.t0, abs=1e-9)
    assert back.dt == pytest.approx(schedule.dt, abs=1e-9)
    for name in ("contact", "swing_vz", "swing_progress"):
        np.testing.assert_array_equal(getattr(back, name), getattr(schedule, name))


def test_wire_format_is_the_documented_one():
    schedule = walking_schedule()
    msg = encode(schedule)
    assert msg.joint_names == ["l_sole", "r_sole"] and len(msg.points) == 26
    k = int(np.argmax(schedule.contact[:, 0] == 0.0))
    point = msg.points[k]
    assert duration_to_seconds(point.time_from_start) == pytest.approx(k * 0.02)
    assert list(point.positions) == schedule.contact[k].tolist()
    assert list(point.velocities) == schedule.swing_vz[k].tolist()
    assert list(point.effort) == schedule.swing_progress[k].tolist()


def point_by_point(schedule: ContactSchedule, stamp) -> JointTrajectory:
    """The documented format built the plain way: a new point per node from lists."""
    msg = JointTrajectory()
    msg.header.stamp = stamp
    msg.joint_names = ["l_sole", "r_sole"]
    msg.points = [JointTrajectoryPoint(
        positions=schedule.contact[k].tolist(), velocities=schedule.swing_vz[k].tolist(),
        effort=schedule.swing_progress[k].tolist(),
        time_from_start=seconds_to_duration(k * schedule.dt))
        for k in range(schedule.horizon + 1)]
    return msg


def test_a_refilled_message_is_the_one_built_point_by_point():
    """One message refilled with successive schedules, a change of horizon among them,
    is, as sent and as received, the message built afresh for each (field by field:
    the serialised bytes end in padding that is not deterministic)."""
    reused = ContactScheduleMessage()
    schedules = [walking_schedule(t) for t in (3.0, 3.16, 3.3)]
    schedules += [ContactSchedule.standing(4.0, 0.04, 12), walking_schedule(5.02)]
    assert len({s.contact.tobytes() for s in schedules}) == len(schedules)
    for schedule in schedules:
        stamp = seconds_to_stamp(schedule.t0 + 0.001)
        expected = point_by_point(schedule, stamp)
        sent = reused.fill(schedule, stamp)
        assert sent == expected
        assert deserialize_message(serialize_message(sent), JointTrajectory) == expected
        assert encode(schedule) == point_by_point(schedule, seconds_to_stamp(schedule.t0))


def test_sole_order_is_read_by_name():
    schedule = walking_schedule()
    msg = encode(schedule)
    msg.joint_names = ["r_sole", "l_sole"]
    for pt in msg.points:
        pt.positions, pt.velocities, pt.effort = (list(reversed(v)) for v in (
            pt.positions, pt.velocities, pt.effort))
    np.testing.assert_array_equal(decode(msg).contact, schedule.contact)


def _broken(change):
    msg = encode(walking_schedule())
    change(msg)
    return msg


@pytest.mark.parametrize(("change", "reason"), [
    (lambda m: setattr(m, "joint_names", ["l_sole", "r_foot"]), "joint_names"),
    (lambda m: setattr(m, "points", m.points[:1]), "needs >= 2"),
    (lambda m: setattr(m.points[3], "positions", [1.0]), "point 3 has 1 positions"),
    (lambda m: setattr(m.points[2], "effort", []), "point 2 has 0 effort"),
    (lambda m: setattr(m.points[1], "positions", [0.5, 1.0]), "0.0 or 1.0"),
    (lambda m: setattr(m.points[4], "velocities", [float("nan"), 0.0]), "non-finite"),
    (lambda m: setattr(m.points[5].time_from_start, "nanosec", 1), "evenly spaced"),
])
def test_malformed_messages_are_refused_with_the_reason(change, reason):
    with pytest.raises(ContactScheduleMessageError, match=reason):
        decode(_broken(change))


def test_a_schedule_of_another_horizon_is_refused_when_one_is_expected():
    msg = encode(ContactSchedule.standing(1.0, 0.04, 12))
    assert decode(copy.deepcopy(msg)).horizon == 12
    with pytest.raises(ContactScheduleMessageError,
                       match=re.escape("12 x 0.04 s is not the expected 25 x 0.02 s")):
        decode(msg, 25, 0.02)
