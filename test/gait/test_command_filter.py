"""The velocity command filter: refusal of non-finite requests, clamping, ramps."""

import math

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


def test_teleop_twist_keyboard_defaults_and_huge_values_are_clamped(params):
    filt = VelocityCommandFilter(params)
    verdict = filt.request(0.5, 0.0, 1.0, 0.0)
    assert verdict.accepted and verdict.clamped
    out = run(filt, 0.0, 5.0)
    assert out.target.vx == params.max_forward_speed
    assert out.target.wz == params.max_yaw_rate
    verdict = filt.request(-1e9, 1e9, -1e9, 5.0)
    assert verdict.clamped
    out = run(filt, 5.0, 10.0)
    assert (out.command.vx, out.command.vy, out.command.wz) == pytest.approx(
        (-params.max_backward_speed, params.max_lateral_speed, -params.max_yaw_rate))


def test_acceleration_and_deceleration_limits(params):
    filt = VelocityCommandFilter(params)
    filt.step(0.0)
    filt.request(0.2, -0.1, 0.5, 0.0)
    samples = [filt.step(t).command for t in np.arange(0.02, 3.0, 0.02)]
    vx = np.array([c.vx for c in samples])
    vy = np.array([c.vy for c in samples])
    wz = np.array([c.wz for c in samples])
    assert np.max(np.diff(vx)) <= params.max_linear_acceleration * 0.02 + 1e-12
    # A 1 s ramp to 0.2 m/s at 0.2 m/s^2: reached after 1 s, not before 0.98 s.
    reach = 0.02 * (1 + np.argmax(vx >= 0.2 - 1e-9))
    assert reach == pytest.approx(1.0, abs=0.021)
    assert vy[-1] == pytest.approx(-0.1) and wz[-1] == pytest.approx(0.5)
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
