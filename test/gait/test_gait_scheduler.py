"""The gait scheduler: phases, start/stop transitions, touchdown events, the horizon."""

import numpy as np
import pytest

from nao_locomotion.gait import (
    LEFT,
    RIGHT,
    CommandFilterParams,
    FilteredCommand,
    GaitObservation,
    GaitParams,
    GaitScheduler,
    SwingProfile,
    VelocityCommand,
    VelocityCommandFilter,
)
from nao_locomotion.gait.gait_scheduler import TOUCHDOWN_HISTORY

DT = 0.02


def command(vx=0.0, vy=0.0, wz=0.0):
    target = VelocityCommand(vx, vy, wz)
    return FilteredCommand(target, target)


# The timing these tests' hand-computed phase times are written for (the defaults are
# tuned for walking speed, docs/walking.md; the mechanics do not depend on them).
TIMING = {"swing_duration": 0.3, "double_support_duration": 0.1}


def make(**overrides):
    return GaitScheduler(GaitParams(**{**TIMING, **overrides}))


def run(sched, t0, t1, cmd, measured=None, dt=DT):
    """Step from t0 to t1; return times and node-0 contact flags."""
    times, flags = [], []
    for t in np.arange(t0, t1 - 1e-9, dt):
        m = measured(t, sched) if callable(measured) else measured
        sch = sched.step(GaitObservation(cmd, m), float(t))
        times.append(float(t))
        flags.append(sch.contact[0].copy())
    return np.array(times), np.array(flags)


def switch_times(times, flags, foot):
    """Times where the foot's flag changes, with the new value."""
    f = flags[:, foot]
    idx = np.nonzero(np.diff(f))[0] + 1
    return [(round(times[i], 6), f[i]) for i in idx]


def test_zero_command_stands_with_both_soles_in_stance():
    sched = make()
    sch = sched.step(GaitObservation(command()), 0.0)
    assert sch.horizon == 25 and sch.dt == pytest.approx(0.02) and sch.t0 == 0.0
    np.testing.assert_array_equal(sch.contact, np.ones((26, 2)))
    assert not np.any(sch.swing_vz) and not np.any(sch.swing_progress)
    _times, flags = run(sched, 0.0, 3.0, command())
    assert np.all(flags == 1.0) and sched.mode == "standing"


def test_start_shifts_weight_then_alternates_swings():
    sched = make()
    run(sched, 0.0, 1.0, command())
    times, flags = run(sched, 1.0, 3.0, command(vx=0.1))
    # weight shift 0.3 s, left swing 0.3 s, double support 0.1 s, right swing 0.3 s ...
    assert switch_times(times, flags, LEFT)[:4] == [(1.3, 0.0), (1.6, 1.0), (2.1, 0.0),
                                                     (2.4, 1.0)]
    assert switch_times(times, flags, RIGHT)[:2] == [(1.7, 0.0), (2.0, 1.0)]
    assert not np.any((flags[:, 0] == 0) & (flags[:, 1] == 0))


@pytest.mark.parametrize(("cmd", "first"), [
    (command(vy=0.05), LEFT), (command(vy=-0.05), RIGHT), (command(wz=-0.3), RIGHT),
    (command(wz=0.3), LEFT), (command(vx=-0.1), LEFT)])
def test_first_swing_is_on_the_side_of_the_motion(cmd, first):
    sched = make()
    times, flags = run(sched, 0.0, 0.5, cmd)
    swinging = np.nonzero(flags[:, first] == 0)[0]
    assert swinging.size and times[swinging[0]] == pytest.approx(0.3)
    assert np.all(flags[:, 1 - first] == 1.0)


def test_stop_finishes_the_swing_then_one_closing_step_then_stands():
    sched = make()
    run(sched, 0.0, 1.44, command(vx=0.1))
    # From 0: DS 0..0.3, L 0.3..0.6, DS ..0.7, R 0.7..1.0, DS ..1.1, L 1.1..1.4, DS ..1.5
    assert sched.current.kind == "double_support" and sched.current.start == pytest.approx(1.4)
    times, flags = run(sched, 1.44, 3.0, command())
    assert sched.mode == "standing"
    # The closing step is the right foot's, 1.5..1.8; then both stay in stance.
    assert switch_times(times, flags, RIGHT) == [(1.5, 0.0), (1.8, 1.0)]
    assert switch_times(times, flags, LEFT) == []

    sched = make()
    run(sched, 0.0, 0.5, command(vx=0.1))  # inside the first (left) swing
    times, flags = run(sched, 0.5, 2.0, command())
    assert switch_times(times, flags, LEFT) == [(0.6, 1.0)]
    assert switch_times(times, flags, RIGHT) == [(0.7, 0.0), (1.0, 1.0)]


def test_stop_during_the_weight_shift_returns_to_standing_at_once():
    sched = make()
    run(sched, 0.0, 0.2, command(vx=0.1))
    _times, flags = run(sched, 0.2, 1.5, command())
    assert np.all(flags == 1.0) and sched.mode == "standing"


def test_a_stop_can_be_cancelled_by_a_new_request():
    sched = make(closing_steps=1)
    run(sched, 0.0, 0.5, command(vx=0.1))
    run(sched, 0.5, 0.56, command())
    assert sched.mode == "stopping"
    times, flags = run(sched, 0.56, 2.0, command(vx=0.1))
    assert sched.mode == "walking"
    assert switch_times(times, flags, LEFT)[:2] == [(0.6, 1.0), (1.1, 0.0)]


def test_early_touchdown_ends_the_swing_and_replans():
    sched = make()

    def measured(t, s):
        # The left sole lands 0.06 s early (progress 0.8) during its first swing.
        return (not (0.3 <= t < 0.54), not (0.64 <= t < 0.94))

    times, flags = run(sched, 0.0, 1.5, command(vx=0.1), measured)
    assert switch_times(times, flags, LEFT)[:2] == [(0.3, 0.0), (0.54, 1.0)]
    assert switch_times(times, flags, RIGHT)[:2] == [(0.64, 0.0), (0.94, 1.0)]
    assert sched.touchdowns[0] == (LEFT, pytest.approx(0.54), "early")


def test_contact_early_in_a_swing_is_ignored():
    sched = make()
    times, flags = run(sched, 0.0, 1.0, command(vx=0.1), (True, True))
    # With both soles always loaded, swings end at touchdown_min_progress (0.6 * 0.3 s).
    assert switch_times(times, flags, LEFT)[:2] == [(0.3, 0.0), (0.48, 1.0)]


def test_late_touchdown_extends_the_swing_within_its_bound():
    sched = make(max_swing_extension=0.06)

    def late(t, s):
        return (not (0.3 <= t < 0.64), True)   # lands 0.04 s late

    times, flags = run(sched, 0.0, 1.2, command(vx=0.1), late)
    assert switch_times(times, flags, LEFT)[:2] == [(0.3, 0.0), (0.64, 1.0)]
    assert switch_times(times, flags, RIGHT)[:1] == [(0.74, 0.0)]
    assert sched.touchdowns[0] == (LEFT, pytest.approx(0.64), "late")

    sched = make(max_swing_extension=0.06)
    times, flags = run(sched, 0.0, 1.2, command(vx=0.1), lambda t, s: (t < 0.3, True))
    assert switch_times(times, flags, LEFT)[:2] == [(0.3, 0.0), (0.66, 1.0)]
    assert sched.touchdowns[0] == (LEFT, pytest.approx(0.66), "forced")


def test_double_support_waits_for_the_landed_sole_within_its_bound():
    def bounced(t, s):
        # The left sole lands at 0.6 (nominal), bounces off from 0.62 to 0.74, then stays.
        return (not (0.3 <= t < 0.6 or 0.62 <= t < 0.74), not (0.74 <= t < 1.04))

    sched = make(max_double_support_extension=0.0)
    times, flags = run(sched, 0.0, 1.2, command(vx=0.1), bounced)
    assert switch_times(times, flags, RIGHT)[:1] == [(0.7, 0.0)]  # lifts off regardless
    sched = make(max_double_support_extension=0.06)
    times, flags = run(sched, 0.0, 1.2, command(vx=0.1), bounced)
    assert switch_times(times, flags, RIGHT)[:1] == [(0.74, 0.0)]  # once the left is loaded
    # Never loaded: the right lifts off at the bound, 0.7 + 0.06.
    sched = make(max_double_support_extension=0.06)
    times, flags = run(sched, 0.0, 1.2, command(vx=0.1),
                       lambda t, s: (not (0.3 <= t < 0.6 or t >= 0.62), True))
    assert switch_times(times, flags, RIGHT)[:1] == [(0.76, 0.0)]


def test_extended_swing_descends_at_the_late_speed():
    sched = make(max_swing_extension=0.06, late_descent_speed=0.05)
    run(sched, 0.0, 0.62, command(vx=0.1), lambda t, s: (t < 0.3, True))
    sch = sched.step(GaitObservation(command(vx=0.1), (False, True)), 0.62)
    assert sch.contact[0, LEFT] == 0.0 and sch.swing_progress[0, LEFT] == 1.0
    assert sch.swing_vz[0, LEFT] == pytest.approx(-0.05)
    # The horizon shows the swing until the bound, then stance.
    assert sch.contact[2, LEFT] == 1.0 and sch.contact[1, LEFT] == 0.0


def test_horizon_predicts_what_happens_without_events():
    sched = make(horizon_nodes=25, horizon_dt=0.02, swing_height=0.02)
    run(sched, 0.0, 0.5, command(vx=0.1))
    ahead = sched.step(GaitObservation(command(vx=0.1)), 0.5)
    _times, flags = run(sched, 0.52, 1.02, command(vx=0.1))
    np.testing.assert_array_equal(ahead.contact[1:], flags)
    prof = SwingProfile(0.02, 0.3)
    s = ahead.swing_progress[:, LEFT]
    swinging = ahead.contact[:, LEFT] == 0
    np.testing.assert_allclose(ahead.swing_vz[swinging, LEFT],
                               prof.velocity_at(s[swinging]), atol=1e-12)
    assert np.all(ahead.swing_vz[ahead.contact == 1.0] == 0.0)


def test_horizon_discretisation_is_a_parameter():
    sched = make(horizon_nodes=12, horizon_dt=0.04)
    sched.step(GaitObservation(command(vx=0.1)), 0.0)
    sch = sched.step(GaitObservation(command(vx=0.1)), 0.2)
    assert sch.contact.shape == (13, 2) and sch.dt == pytest.approx(0.04)
    # 0.2 + 0.04 k: the left swing (0.3..0.6) covers nodes k = 3..9 (t = 0.32..0.56).
    assert list(np.nonzero(sch.contact[:, LEFT] == 0)[0]) == [3, 4, 5, 6, 7, 8, 9]


def test_step_in_place_walks_at_zero_command():
    sched = make(step_in_place=True)
    times, flags = run(sched, 0.0, 2.0, command())
    assert switch_times(times, flags, LEFT)[0] == (0.3, 0.0)
    assert np.sum(flags == 0.0) > 0.5 * flags.size * 0.5


def test_filter_and_scheduler_together_clamp_and_ramp():
    filt = VelocityCommandFilter()
    sched = make()
    for t in np.arange(0.0, 2.5, DT):
        filt.request(0.5, 0.0, 1.5, float(t))   # beyond the limits, held
        out = filt.step(float(t))
        sched.step(GaitObservation(out), float(t))
    limits = CommandFilterParams()
    # Ramped onto the ellipsoid of the default limits, along the request's direction.
    assert (out.command.vx / limits.max_forward_speed) ** 2 + (
        out.command.wz / limits.max_yaw_rate) ** 2 == pytest.approx(1.0)
    assert out.command.wz / out.command.vx == pytest.approx(3.0)
    assert sched.mode == "walking"


def test_clock_reset_restarts_standing():
    sched = make()
    run(sched, 0.0, 1.0, command(vx=0.1))
    sch = sched.step(GaitObservation(command()), 0.1)
    assert np.all(sch.contact == 1.0) and sched.mode == "standing"


@pytest.mark.parametrize(("t_stop", "closing"), [(0.5, 1), (0.64, 1), (0.64, 0), (1.2, 2)])
def test_horizon_predicts_the_stop_sequence(t_stop, closing):
    sched = make(closing_steps=closing)
    run(sched, 0.0, t_stop, command(vx=0.1))
    ahead = sched.step(GaitObservation(command()), t_stop)
    _, flags = run(sched, t_stop + DT, t_stop + 25.5 * DT, command())
    np.testing.assert_array_equal(ahead.contact[1:], flags)
    _, flags = run(sched, t_stop + 26 * DT, t_stop + 1.2, command())
    assert sched.mode == "standing" and np.all(flags[-1] == 1.0)


def test_explicit_touchdown_report():
    sched = make()
    run(sched, 0.0, 0.52, command(vx=0.1))   # left swing 0.3..0.6, progress 0.73 at 0.52
    assert not sched.touchdown(RIGHT, 0.52)  # not the swinging foot
    assert sched.touchdown(LEFT, 0.52)
    sch = sched.step(GaitObservation(command(vx=0.1)), 0.52)
    assert sch.contact[0, LEFT] == 1.0 and sched.current.kind == "double_support"
    # The right swing now starts a double support later: 0.62 instead of 0.7.
    assert sch.contact[5, RIGHT] == 0.0 and sch.contact[4, RIGHT] == 1.0
    assert list(sched.touchdowns) == [(LEFT, 0.52, "early")]
    sched = make()
    run(sched, 0.0, 0.34, command(vx=0.1))
    assert not sched.touchdown(LEFT, 0.34)   # progress 0.13 < touchdown_min_progress


def test_touchdown_history_is_bounded():
    sched = make()
    run(sched, 0.0, 20.0, command(vx=0.1), (True, True))
    assert len(sched.touchdowns) == TOUCHDOWN_HISTORY
    # Both soles always loaded: every swing ends early, the newest last.
    times = [t for _, t, _ in sched.touchdowns]
    assert times == sorted(times) and times[-1] > 19.0


def test_each_horizon_node_is_the_scalar_profile_of_its_phase():
    """The horizon's swing nodes, evaluated per swing at once, equal a node-by-node
    evaluation of the phase each node falls in (late swings included)."""
    params = GaitParams(touchdown_speed=0.1, max_swing_extension=0.06, **TIMING)
    sched = GaitScheduler(params)
    profile = SwingProfile(params.swing_height, params.swing_duration,
                           params.touchdown_speed)
    late_nodes = 0
    for k in range(120):
        t = DT * k
        measured = (not (0.3 <= t < 0.66), True) if t < 1.0 else None
        schedule = sched.step(GaitObservation(command(vx=0.1), measured), t)
        times = t + params.horizon_dt * np.arange(params.horizon_nodes + 1)
        phases = sched.phases(times[-1])
        for node, tk in enumerate(times):
            phase = [ph for ph in phases if ph.start <= tk + 1e-9][-1]
            for foot in (LEFT, RIGHT):
                if phase.kind != "swing" or phase.swing_foot != foot:
                    assert schedule.contact[node, foot] == 1.0
                    assert schedule.swing_vz[node, foot] == 0.0
                    assert schedule.swing_progress[node, foot] == 0.0
                    continue
                s = (float(tk) - phase.start) / params.swing_duration
                vz = float(profile.velocity_at(s)) if s <= 1.0 else -params.late_descent_speed
                late_nodes += s > 1.0
                assert schedule.contact[node, foot] == 0.0
                assert schedule.swing_progress[node, foot] == min(max(s, 0.0), 1.0)
                assert schedule.swing_vz[node, foot] == vz
    assert late_nodes > 0


@pytest.mark.parametrize("t0", [0.0, 5.007, 1797618505.04])
def test_a_node_on_the_lift_off_instant_has_progress_zero_not_below(t0):
    """Phases start on the tick grid, so horizon nodes fall on lift-off instants up to
    float rounding (CI saw a node a few ulp before one, taken as swing at progress < 0)."""
    sched = make()
    lift_off_nodes = 0
    for k in range(400):
        schedule = sched.step(GaitObservation(command(vx=0.2), None), t0 + DT * k)
        swing = schedule.contact == 0.0
        assert np.all(schedule.swing_progress[swing] >= 0.0)
        assert np.all(schedule.swing_progress[swing] <= 1.0)
        lift_off_nodes += int(np.sum(schedule.swing_progress[swing] == 0.0))
    assert lift_off_nodes > 0
