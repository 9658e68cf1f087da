"""LogThrottle: one line per key and period, with the count of what it swallowed."""

from nao_ros_common.log_throttle import LogThrottle


def test_one_line_per_key_and_period_with_the_swallowed_count():
    lines, now = [], [0.0]
    warn = LogThrottle(lines.append, 2.0, clock=lambda: now[0])
    assert warn("plan", "plan: velocities clamped")
    now[0] = 1.0
    assert not warn("plan", "plan: velocities clamped")
    assert not warn("plan", "plan: positions clamped")
    assert warn("wrench", "l_sole force scaled")  # another key speaks at once
    now[0] = 2.5
    assert warn("plan", "plan: positions clamped")
    now[0] = 5.0
    assert warn("plan", "plan: velocities clamped")
    assert lines == ["plan: velocities clamped", "l_sole force scaled",
                     "plan: positions clamped (2 more like it since the last)",
                     "plan: velocities clamped"]
