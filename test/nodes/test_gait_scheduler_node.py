"""The gait_scheduler node as a real process: schedule encoding, clamping, bad cmd_vel."""

import math
import time

import numpy as np
import pytest
from conftest import CONFIG_DIR, wait_for
from gait_estimation_probe import Probe
from geometry_msgs.msg import Twist, TwistStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from nao_locomotion.parameters import load_yaml
from nao_ros_common import contacts_msg, qos
from nao_ros_common.conversions import (
    duration_to_seconds,
    seconds_to_stamp,
    stamp_to_seconds,
)

pytestmark = pytest.mark.integration
PARAMS = ("--ros-args", "--params-file", str(CONFIG_DIR / "gait_scheduler.yaml"))
#: the parameters the node loads from its YAML (limits, gait timing)
CONFIG = load_yaml(CONFIG_DIR / "gait_scheduler.yaml", "gait_scheduler")
FORWARD_LIMIT = CONFIG["max_forward_speed"]


def on_limit_surface(*request):
    """Where the ray through ``request`` meets the filter's joint limit (its YAML's)."""
    c = np.asarray(request, dtype=float)
    limits = np.where(c >= 0.0, [CONFIG["max_forward_speed"], CONFIG["max_lateral_speed"],
                                 CONFIG["max_yaw_rate"]],
                      [CONFIG["max_backward_speed"], CONFIG["max_lateral_speed"],
                       CONFIG["max_yaw_rate"]])
    n = np.abs(c / limits)
    p, q = CONFIG["combined_limit_exponent"], CONFIG["side_limit_exponent"]
    linear = (n[0] ** q + n[1] ** q) ** (1.0 / q)
    return tuple(c / (linear ** p + n[2] ** p) ** (1.0 / p))


TELEOP = on_limit_surface(0.5, 0.0, 1.0)   # teleop_twist_keyboard's default speeds


@pytest.fixture
def probe():
    p = Probe("gait_probe")
    p.subscribe(JointTrajectory, "/gait/contact_schedule", qos.COMMAND)
    p.subscribe(TwistStamped, "/gait/cmd_vel_filtered", qos.COMMAND)
    yield p
    p.close()


def twist(vx=0.0, vy=0.0, wz=0.0):
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = float(vx), float(vy), float(wz)
    return msg


def latest(probe, topic):
    msgs = probe.messages(topic)
    return msgs[-1] if msgs else None


def filtered(probe):
    msg = latest(probe, "/gait/cmd_vel_filtered")
    return None if msg is None else (msg.twist.linear.x, msg.twist.linear.y,
                                     msg.twist.angular.z)


def test_schedule_encoding_clamping_and_bad_commands(start_node, probe):
    # One message per command here: the command timeout off (it has its own test below).
    node = start_node("nao_mpc_ros", "gait_scheduler", *PARAMS, "-p", "command_timeout:=0.0")
    cmd = probe.publisher(Twist, "/cmd_vel", qos.COMMAND)
    assert wait_for(lambda: len(probe.messages("/gait/contact_schedule")) > 5, 20.0), \
        node.output()
    sch = latest(probe, "/gait/contact_schedule")
    assert sch.joint_names == ["l_sole", "r_sole"] and len(sch.points) == 26
    np.testing.assert_allclose([duration_to_seconds(p.time_from_start) for p in sch.points],
                               0.02 * np.arange(26), atol=1e-9)
    assert all(list(p.positions) == [1.0, 1.0] and list(p.velocities) == [0.0, 0.0]
               and list(p.effort) == [0.0, 0.0] for p in sch.points)
    stamps = [stamp_to_seconds(m.header.stamp) for m in
              probe.messages("/gait/contact_schedule")[-11:]]
    assert np.median(np.diff(stamps)) == pytest.approx(0.02, abs=0.005)

    assert wait_for(lambda: cmd.get_subscription_count() > 0, 10.0)
    cmd.publish(twist(0.5, 0.0, 1.0))   # teleop_twist_keyboard's default speeds
    assert wait_for(lambda: filtered(probe) == pytest.approx(TELEOP), 10.0), filtered(probe)
    assert "clamped velocity request [0.5, 0.0, 1.0]" in node.output()
    # Walking: the horizon holds swings with the Bezier vz and progress in [0, 1] (0 at a
    # node on the lift-off instant; phases start on the 20 ms grid).
    swings = [p for m in probe.messages("/gait/contact_schedule")[-20:] for p in m.points
              if 0.0 in p.positions]
    assert swings and all(0.0 <= max(p.effort) <= 1.0 and min(p.effort) >= 0.0
                          for p in swings)
    assert any(max(p.effort) > 0.5 for p in swings)
    assert any(max(p.velocities) > 0.0 for p in swings)
    assert any(min(p.velocities) < 0.0 for p in swings)

    for bad in (twist(math.nan), twist(0.1, math.inf), twist(wz=-math.inf)):
        cmd.publish(bad)
    time.sleep(0.5)
    assert filtered(probe) == pytest.approx(TELEOP)
    assert wait_for(lambda: "refused non-finite velocity request" in node.output(), 5.0)
    cmd.publish(twist(-1e9, 1e9, -1e9))
    assert wait_for(lambda: filtered(probe) == pytest.approx(on_limit_surface(-1, 1, -1)),
                    10.0), filtered(probe)
    cmd.publish(twist())
    assert wait_for(lambda: filtered(probe) == (0.0, 0.0, 0.0), 10.0)
    # Stopped: after the last step both soles stay in stance over the whole horizon.
    assert wait_for(lambda: all(list(p.positions) == [1.0, 1.0] for p in
                                latest(probe, "/gait/contact_schedule").points), 5.0)
    assert node.alive()


def test_schedule_ticks_on_the_grid_of_a_lockstep_clock(start_node, probe):
    """Like the simulator in lockstep: the clock advances 1 ms at a time and stops at each
    20 ms tick until that tick's schedule arrives. The node starts with the clock already
    running (off the grid), and still answers every tick with a schedule stamped on it."""
    node = start_node("nao_mpc_ros", "gait_scheduler", *PARAMS, "-p", "use_sim_time:=true",
                      "-p", "command_timeout:=0.0")  # one command message for the run
    clock = probe.publisher(Clock, "/clock", qos.CLOCK)
    assert wait_for(lambda: clock.get_subscription_count() > 0, 20.0), node.output()
    ns = 5_007_000_000   # integer nanoseconds: exact grid arithmetic

    def stamped(t_ns):
        return any(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec >= t_ns
                   for m in probe.messages("/gait/contact_schedule")[-3:])

    ticks = []
    while len(ticks) < 30:
        ns += 1_000_000
        clock.publish(Clock(clock=seconds_to_stamp(ns * 1e-9)))
        if ns % 20_000_000 == 0:
            # The node may miss the first ticks while it starts: republish the clock.
            if not wait_for(lambda t=ns: stamped(t), 0.5, period=0.002):
                assert ns < 5_007_000_000 + 10**9, node.output()
                continue
            ticks.append(ns)
    stamps = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
              for m in probe.messages("/gait/contact_schedule")}
    answered = [t for t in ticks if t in stamps]
    assert answered == ticks[-len(answered):] and len(answered) >= 25, (ticks, sorted(stamps))
    assert node.alive()


def node0(probe, foot):
    """(stamps, contact flag, swing progress) of ``foot`` at node 0 of each schedule."""
    msgs = probe.messages("/gait/contact_schedule")
    return (np.array([stamp_to_seconds(m.header.stamp) for m in msgs]),
            np.array([m.points[0].positions[foot] for m in msgs]),
            np.array([m.points[0].effort[foot] for m in msgs]))


def swing_lengths(probe, foot):
    """Durations (s) of the completed swings of ``foot``, from first swing tick to first
    stance tick (each end within one tick of the true instant)."""
    times, flags, _ = node0(probe, foot)
    lengths, start = [], None
    for k in range(1, len(flags)):
        if flags[k - 1] == 1.0 and flags[k] == 0.0:
            start = times[k]
        elif flags[k - 1] == 0.0 and flags[k] == 1.0 and start is not None:
            lengths.append(times[k] - start)
    return lengths


SWING = CONFIG["swing_duration"]


@pytest.mark.parametrize(("measured", "expected"), [
    # always loaded: touchdown at touchdown_min_progress
    ([1.0, 1.0], CONFIG["touchdown_min_progress"] * SWING),
    # never loaded: nominal swing + max_swing_extension
    ([0.0, 0.0], SWING + CONFIG["max_swing_extension"]),
])
def test_measured_contact_ends_swings_early_or_late(start_node, probe, measured, expected):
    node = start_node("nao_mpc_ros", "gait_scheduler", *PARAMS, "-p", "use_sim_time:=true",
                      "-p", "command_timeout:=0.0")  # one command message for the run
    clock = probe.publisher(Clock, "/clock", qos.CLOCK)
    contacts = probe.publisher(JointState, "/state_estimate/contacts", qos.SENSOR)
    cmd = probe.publisher(Twist, "/cmd_vel", qos.COMMAND)
    assert wait_for(lambda: min(clock.get_subscription_count(), cmd.get_subscription_count(),
                                contacts.get_subscription_count()) > 0, 20.0), node.output()
    time.sleep(0.5)
    cmd.publish(twist(0.1))
    t = 10.0
    while t < 12.5:
        stamp = seconds_to_stamp(t)
        clock.publish(Clock(clock=stamp))
        contacts.publish(contacts_msg.encode([m > 0.5 for m in measured], [30.0, 30.0],
                                             stamp))
        t += 0.002
        time.sleep(0.002)
    lengths = swing_lengths(probe, 0) + swing_lengths(probe, 1)
    assert len(lengths) >= 2, lengths
    np.testing.assert_allclose(lengths, expected, atol=0.045)
    progress = np.concatenate([node0(probe, f)[2] for f in (0, 1)])
    swinging = np.concatenate([node0(probe, f)[1] for f in (0, 1)]) == 0.0
    if expected < SWING:   # ended early: never past touchdown_min_progress plus one tick
        assert progress.max() < CONFIG["touchdown_min_progress"] + 0.02 / SWING + 1e-9
    else:                # waited at progress 1 past the nominal touchdown
        assert np.sum(swinging & (progress == 1.0)) >= len(lengths)
    assert node.alive()


def test_a_quiet_cmd_vel_times_out_and_stop_ignores_it_until_resume(start_node, probe):
    node = start_node("nao_mpc_ros", "gait_scheduler", *PARAMS)
    cmd = probe.publisher(Twist, "/cmd_vel", qos.COMMAND)
    assert wait_for(lambda: cmd.get_subscription_count() > 0, 20.0), node.output()
    published = time.monotonic()
    cmd.publish(twist(0.1))  # one message, then the publisher goes quiet
    assert wait_for(lambda: (filtered(probe) or (0.0,))[0] > 0.05, 10.0), filtered(probe)
    assert wait_for(lambda: filtered(probe)[0] == 0.0, 10.0), filtered(probe)
    # The 1 s timeout (wall clock here, no /clock) plus the 0.2 s ramp down at 0.5 m/s^2.
    assert 1.0 <= time.monotonic() - published <= 3.0

    def call(name):
        client = probe.node.create_client(Trigger, f"/{name}")
        assert client.wait_for_service(timeout_sec=10.0)
        future = client.call_async(Trigger.Request())
        assert wait_for(future.done, 10.0)
        return future.result()

    assert call("stop").success
    for _ in range(10):
        cmd.publish(twist(0.1))
        time.sleep(0.1)
    assert filtered(probe)[0] == 0.0
    assert "ignored velocity request" in node.output()
    assert call("resume").success
    assert not call("resume").success  # nothing to resume any more
    cmd.publish(twist(0.1))
    assert wait_for(lambda: filtered(probe)[0] > 0.05, 10.0), filtered(probe)
