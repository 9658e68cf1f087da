"""Joint plans on their own timeline, and command validation."""

import numpy as np
import pytest

from nao_locomotion.model import MOTOR_JOINTS, joint_limits, load_robot_model
from nao_locomotion.sim.commands import CommandError, joint_plan, sole_wrench_command

N = len(MOTOR_JOINTS)


@pytest.fixture(scope="module")
def limits():
    robot = load_robot_model()
    lim = joint_limits(robot)
    idx = [robot.joint_names.index(n) for n in MOTOR_JOINTS]
    return np.zeros(N), lim.lower[idx], lim.upper[idx], lim.velocity[idx]


def plan(limits, names, times, pos, vel=None, acc=None, t0=1.0):
    vel = vel if vel is not None else [[]] * len(times)
    acc = acc if acc is not None else [[]] * len(times)
    return joint_plan(t0, names, times, pos, vel, acc, *limits)


def test_plan_is_interpolated_on_its_own_timeline(limits):
    p = plan(limits, ["LKneePitch"], [0.0, 0.1, 0.2], [[0.2], [0.6], [0.4]],
             vel=[[4.0], [0.0], [-2.0]])
    k = MOTOR_JOINTS.index("LKneePitch")
    # t0 = 1.0: 1.05 s is halfway between the first two points.
    s = p.evaluate(1.05)
    assert s.q[k] == pytest.approx(0.4)
    assert s.v[k] == pytest.approx(2.0)
    assert s.a[k] == pytest.approx(-40.0)  # velocity slope of the interval
    assert p.evaluate(1.175).q[k] == pytest.approx(0.45)
    assert p.evaluate(0.5).q[k] == pytest.approx(0.2)  # before the plan: first point
    late = p.evaluate(3.0)
    assert late.q[k] == pytest.approx(0.4)
    assert late.v[k] == 0.0
    other = MOTOR_JOINTS.index("RKneePitch")
    assert s.q[other] == 0.0 and s.v[other] == 0.0  # absent joints hold the default


def test_given_accelerations_are_interpolated(limits):
    p = plan(limits, ["HeadYaw"], [0.0, 0.1], [[0.0], [0.1]], vel=[[0.0], [2.0]],
             acc=[[10.0], [30.0]])
    assert p.evaluate(1.05).a[0] == pytest.approx(20.0)


def test_out_of_limit_values_are_clamped_with_a_reason(limits):
    p = plan(limits, ["LKneePitch"], [0.0], [[5.0]], vel=[[100.0]])
    k = MOTOR_JOINTS.index("LKneePitch")
    assert p.q[0, k] == pytest.approx(limits[2][k])
    assert p.v[0, k] == pytest.approx(limits[3][k])
    assert any("LKneePitch" in w for w in p.warnings)


@pytest.mark.parametrize("names,times,pos,reason", [
    (["LKneePitch"], [0.0], [[float("nan")]], "NaN"),
    (["LKneePitch"], [0.0], [[float("inf")]], "NaN"),
    (["LFinger"], [0.0], [[0.0]], "unknown"),
    (["HeadYaw"], [0.1, 0.1], [[0.0], [0.0]], "increasing"),
    (["HeadYaw"], [], [], "points"),
    (["HeadYaw", "HeadPitch"], [0.0], [[0.0]], "every point"),
    (["HeadYaw", "HeadYaw"], [0.0], [[0.0, 0.0]], "repeated"),
])
def test_bad_plans_are_refused(limits, names, times, pos, reason):
    with pytest.raises(CommandError, match=reason):
        plan(limits, names, times, pos)


def test_hip_yaw_pitch_motor_takes_the_left_name(limits):
    k = MOTOR_JOINTS.index("LHipYawPitch")
    both = plan(limits, ["RHipYawPitch", "LHipYawPitch"], [0.0], [[-0.3, -0.2]])
    assert both.q[0, k] == pytest.approx(-0.2)
    right = plan(limits, ["RHipYawPitch"], [0.0], [[-0.3]])
    assert right.q[0, k] == pytest.approx(-0.3)


def test_sole_wrench_validation():
    cmd, warn = sole_wrench_command("l_sole", "l_sole", 1.0, [0, 0, 20, 0, 0, 0], 100.0)
    assert cmd.wrench[2] == 20 and not warn
    cmd, warn = sole_wrench_command("r_sole", "r_sole", 1.0, [0, 0, 400, 0, 0, 0], 100.0)
    assert cmd.wrench[2] == pytest.approx(100.0) and warn
    with pytest.raises(CommandError, match="frame"):
        sole_wrench_command("l_sole", "world", 1.0, [0] * 6, 100.0)
    with pytest.raises(CommandError, match="NaN"):
        sole_wrench_command("l_sole", "l_sole", 1.0, [0, 0, float("nan"), 0, 0, 0], 100.0)


def test_sampling_in_place_gives_the_samples_of_evaluate(limits):
    rng = np.random.default_rng(4)
    times = np.cumsum(rng.uniform(0.01, 0.03, 12)) - 0.01
    p = plan(limits, list(MOTOR_JOINTS), times, rng.uniform(-0.3, 0.3, (12, N)),
             vel=rng.uniform(-1.0, 1.0, (12, N)), t0=2.0)
    out = np.full((2, N), np.nan)
    for t in np.concatenate([2.0 + rng.uniform(-0.05, times[-1] + 0.05, 500), 2.0 + times]):
        sample = p.evaluate(t)
        assert p.evaluate_into(t, out) is out
        assert np.array_equal(out[0], sample.q) and np.array_equal(out[1], sample.v)
