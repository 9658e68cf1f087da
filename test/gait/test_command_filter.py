"""The velocity command filter: refusal of non-finite requests, the limits (per axis and
combined), ramps."""

import math
from dataclasses import replace

import numpy as np
import pytest

from nao_locomotion.gait import CommandFilterParams, VelocityCommandFilter


@pytest.fixture
def params():
    # Timeout off: one request holds for the whole ramp these tests look at.
    return CommandFilterParams(command_timeout=0.0)


def run(filt, t0, t1, dt=0.02):
    out = None
    for t in np.arange(t0, t1 + 1e-9, dt):
        out = filt.step(float(t))
    return out


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_request_is_refused_and_previous_target_kept(params, bad):
    filt = VelocityCommandFilter(params)
    assert filt.request(0.1, 0.0, 0.0, 0.0).accepted
    verdict = filt.request(bad, 0.0, 0.2, 0.1)
    assert not verdict.accepted and "non-finite" in verdict.reason
    out = run(filt, 0.0, 2.0)
    assert out.target.vx == pytest.approx(0.1) and out.target.wz == 0.0
    assert out.command.vx == pytest.approx(0.1)


def surface_point(request, params):
    """The point where the ray through ``request`` meets s^p + |c_z / l_z|^p = 1, s =
    (|c_x / l_x|^q + |c_y / l_y|^q)^(1/q)."""
    c = np.asarray(request, dtype=float)
    limits = np.where(c >= 0.0, [params.max_forward_speed, params.max_lateral_speed,
                                 params.max_yaw_rate],
                      [params.max_backward_speed, params.max_lateral_speed,
                       params.max_yaw_rate])
    n = np.abs(c / limits)
    p, q = params.combined_limit_exponent, params.side_limit_exponent
    linear = (n[0] ** q + n[1] ** q) ** (1.0 / q)
    return c / (linear ** p + n[2] ** p) ** (1.0 / p)


def test_teleop_twist_keyboard_defaults_and_huge_values_are_scaled_along_their_direction(
        params):
    filt = VelocityCommandFilter(params)
    verdict = filt.request(0.5, 0.0, 1.0, 0.0)   # teleop_twist_keyboard's forward-left key
    assert verdict.accepted and verdict.clamped and "p = 2" in verdict.reason
    out = run(filt, 0.0, 5.0)
    target = (out.target.vx, out.target.vy, out.target.wz)
    # On the ellipsoid, and the path's curvature (2 rad/m) kept.
    assert (target[0] / params.max_forward_speed) ** 2 + (
        target[2] / params.max_yaw_rate) ** 2 == pytest.approx(1.0)
    assert target[1] == 0.0 and target[2] / target[0] == pytest.approx(2.0)
    assert (out.command.vx, out.command.wz) == pytest.approx((target[0], target[2]))
    verdict = filt.request(-1e9, 1e9, -1e9, 5.0)
    assert verdict.clamped
    out = run(filt, 5.0, 10.0)
    assert (out.command.vx, out.command.vy, out.command.wz) == pytest.approx(
        tuple(surface_point((-1.0, 1.0, -1.0), params)))


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_each_axis_alone_reaches_its_limit(params, axis):
    limits = [(params.max_forward_speed, -params.max_backward_speed),
              (params.max_lateral_speed, -params.max_lateral_speed),
              (params.max_yaw_rate, -params.max_yaw_rate)][axis]
    for limit in limits:
        filt = VelocityCommandFilter(params)
        at = np.zeros(3)
        at[axis] = limit
        assert not filt.request(*at, 0.0).clamped
        beyond = at * 3.0
        assert filt.request(*beyond, 0.0).clamped
        assert filt.step(0.0).target.as_array() == pytest.approx(at)


def test_combined_requests_within_the_joint_limit_pass_and_beyond_it_are_scaled(params):
    filt = VelocityCommandFilter(params)
    full = np.array([params.max_forward_speed, params.max_lateral_speed, params.max_yaw_rate])
    inside = full * (0.6, 0.3, 0.4)   # 0.36 + 0.09 + 0.16 = 0.61
    assert not filt.request(*inside, 0.0).clamped
    assert filt.step(0.0).target.as_array() == pytest.approx(inside)
    # Each component within its axis limit, together beyond (0.83^2 + 0.9^2 = 1.5).
    beyond = full * (0.83, 0.0, 0.9)
    assert filt.request(*beyond, 0.0).clamped
    assert filt.step(0.0).target.as_array() == pytest.approx(surface_point(beyond, params))
    # A large exponent approaches the per-axis limits: the largest component at its own.
    box = VelocityCommandFilter(replace(params, combined_limit_exponent=100.0))
    assert not box.request(*beyond, 0.0).clamped
    box.request(*(full * (1.5, -0.5, 3.0)), 0.0)
    assert box.step(0.0).target.as_array() == pytest.approx(full * (0.5, -1 / 6, 1.0),
                                                            rel=0.01)


def test_forward_with_sideways_meets_its_own_smaller_limit(params):
    filt = VelocityCommandFilter(params)
    # q = 1.2: (0.25/0.35)^1.2 + (0.1/0.15)^1.2 = 0.6678 + 0.6148 = 1.2825, to 1/1.2: 1.2304.
    assert filt.request(0.25, 0.1, 0.0, 0.0).clamped
    assert filt.step(0.0).target.as_array() == pytest.approx((0.2032, 0.0813, 0.0),
                                                            abs=1e-4)
    # The ellipse (q = 2) passes it: 0.51 + 0.44 < 1.
    ellipse = VelocityCommandFilter(replace(params, side_limit_exponent=2.0))
    assert not ellipse.request(0.25, 0.1, 0.0, 0.0).clamped
    # Forward with turn does not see q.
    for q in (1.2, 2.0):
        turn = VelocityCommandFilter(replace(params, side_limit_exponent=q))
        turn.request(0.5, 0.0, 1.0, 0.0)
        vx = 1.0 / math.hypot(1.0 / 0.35, 2.0)   # on the ellipse, wz / vx = 2 kept
        assert turn.step(0.0).target.as_array() == pytest.approx((vx, 0.0, 2.0 * vx))


def test_an_axis_with_a_zero_limit_is_dropped_not_the_whole_request():
    filt = VelocityCommandFilter(CommandFilterParams(command_timeout=0.0,
                                                     max_lateral_speed=0.0))
    assert filt.request(0.1, 0.05, 0.0, 0.0).clamped
    assert filt.step(0.0).target.as_array() == pytest.approx((0.1, 0.0, 0.0))


def test_the_ramp_between_two_targets_stays_within_the_joint_limit():
    # Yaw speeds up faster than vx slows down: ramped per axis, the command would pass
    # (0.3, 0, 0.5), beyond the ellipsoid, on its way from full forward to full turn.
    params = CommandFilterParams(command_timeout=0.0, max_yaw_acceleration=5.0)
    filt = VelocityCommandFilter(params)
    filt.request(params.max_forward_speed, 0.0, 0.0, 0.0)
    run(filt, 0.0, 3.0)
    filt.request(0.0, 0.0, params.max_yaw_rate, 3.0)
    commands = np.array([filt.step(t).command.as_array() for t in np.arange(3.02, 5.0, 0.02)])
    size = (commands[:, 0] / params.max_forward_speed) ** 2 + (
        commands[:, 2] / params.max_yaw_rate) ** 2
    assert size.max() <= 1.0 + 1e-9
    assert commands[-1] == pytest.approx((0.0, 0.0, params.max_yaw_rate))
    assert np.all(np.diff(commands[:, 0]) <= 1e-12)   # vx only slows down on the way


def test_acceleration_and_deceleration_limits(params):
    filt = VelocityCommandFilter(params)
    filt.step(0.0)
    filt.request(0.2, -0.05, 0.2, 0.0)   # within the joint limit
    samples = [filt.step(t).command for t in np.arange(0.02, 3.0, 0.02)]
    vx = np.array([c.vx for c in samples])
    vy = np.array([c.vy for c in samples])
    wz = np.array([c.wz for c in samples])
    assert np.max(np.diff(vx)) <= params.max_linear_acceleration * 0.02 + 1e-12
    # A 1 s ramp to 0.2 m/s at 0.2 m/s^2: reached after 1 s, not before 0.98 s.
    reach = 0.02 * (1 + np.argmax(vx >= 0.2 - 1e-9))
    assert reach == pytest.approx(1.0, abs=0.021)
    assert vy[-1] == pytest.approx(-0.05) and wz[-1] == pytest.approx(0.2)
    filt.request(0.0, 0.0, 0.0, 3.0)
    stops = [filt.step(t).command.vx for t in np.arange(3.0, 4.0, 0.02)]
    drops = -np.diff(stops)
    assert np.max(drops) == pytest.approx(params.max_linear_deceleration * 0.02)
    assert stops[-1] == 0.0


def test_command_timeout_zeroes_an_old_request():
    params = CommandFilterParams(command_timeout=0.5)
    filt = VelocityCommandFilter(params)
    filt.step(0.0)
    filt.request(0.1, 0.0, 0.0, 0.0)
    assert filt.step(0.4).target.vx == pytest.approx(0.1)
    assert filt.step(0.6).target.vx == 0.0


def test_clock_reset_restarts_from_rest(params):
    filt = VelocityCommandFilter(params)
    filt.request(0.2, 0.0, 0.0, 0.0)
    run(filt, 0.0, 2.0)
    out = filt.step(0.1)
    assert out.command.vx == 0.0 and out.target.vx == 0.0


def test_stop_ramps_to_zero_ignores_requests_and_resume_waits_for_a_new_one():
    params = CommandFilterParams()
    filt = VelocityCommandFilter(params)
    t = 0.0
    while t < 2.0:  # a teleop repeating 0.2 m/s at 10 Hz
        if round(t / 0.02) % 5 == 0:
            filt.request(0.2, 0.0, 0.3, t)
        filt.step(t)
        t = round(t + 0.02, 6)
    assert filt.step(t).command.vx == pytest.approx(0.2)
    filt.stop()
    stops = []
    while t < 3.0:
        verdict = filt.request(0.2, 0.0, 0.3, t)
        assert not verdict.accepted and "stopped" in verdict.reason
        stops.append(filt.step(t).command)
        t = round(t + 0.02, 6)
    vx = np.array([c.vx for c in stops])
    # Down at the deceleration limit: 0.2 m/s at 0.5 m/s^2 is 0.4 s (20 ticks).
    assert np.max(-np.diff(vx)) == pytest.approx(params.max_linear_deceleration * 0.02)
    assert vx[19] > 1e-3 and vx[20] == pytest.approx(0.0, abs=1e-12)
    assert stops[-1].vx == 0.0 and stops[-1].wz == 0.0
    filt.reset()  # a clock reset is no resume
    assert not filt.request(0.2, 0.0, 0.0, t).accepted
    filt.resume()
    assert filt.step(t + 0.5).target.vx == 0.0  # the ignored requests stay ignored
    assert filt.request(0.1, 0.0, 0.0, t + 0.5).accepted
    assert filt.step(t + 0.6).target.vx == pytest.approx(0.1)


def test_default_timeout_outlasts_a_keyboard_repeat_delay_and_stops_a_dead_publisher():
    # teleop_twist_keyboard: a key press, the X.Org auto-repeat delay (660 ms), then 25 Hz
    # while held; released at 3 s, its publisher then quiet (or dead).
    filt = VelocityCommandFilter(CommandFilterParams())
    presses = [0.0, *np.arange(0.66, 3.0, 0.04)]
    targets = {}
    for t in np.arange(0.0, 5.0, 0.02):
        while presses and presses[0] <= t + 1e-9:
            filt.request(0.1, 0.0, 0.0, presses.pop(0))
        targets[round(t, 2)] = filt.step(t).target.vx
    assert all(v == pytest.approx(0.1) for t, v in targets.items() if t < 3.9)
    assert all(v == 0.0 for t, v in targets.items() if t > 4.0)
