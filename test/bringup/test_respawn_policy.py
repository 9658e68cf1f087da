"""The respawn back-off: 0.5 s doubling to a cap, reset after a stable life."""

import pytest

from nao_bringup.respawn_policy import RespawnBackoff, RespawnParams


def test_quick_deaths_double_the_delay_up_to_the_cap():
    backoff = RespawnBackoff(RespawnParams(initial_delay=0.5, max_delay=4.0, stable_period=10.0))
    t, delays = 0.0, []
    for _ in range(6):
        backoff.started(t)
        t += 1.0  # each life is 1 s, shorter than the stable period
        restart = backoff.died(t)
        delays.append(restart - t)
        assert not backoff.due(restart - 1e-6) and backoff.due(restart)
        t = restart
    assert delays == [0.5, 1.0, 2.0, 4.0, 4.0, 4.0]


def test_a_stable_life_resets_the_delay():
    backoff = RespawnBackoff(RespawnParams(initial_delay=0.5, max_delay=8.0, stable_period=10.0))
    backoff.started(0.0)
    assert backoff.died(1.0) == 1.5
    backoff.started(1.5)
    assert backoff.died(2.0) == 3.0  # second quick death: 1 s
    backoff.started(3.0)
    assert backoff.died(13.0) == 13.5  # up 10 s: healthy, back to 0.5 s
    backoff.started(13.5)
    assert backoff.died(14.0) == 15.0


def test_nothing_is_due_while_the_node_runs():
    backoff = RespawnBackoff()
    assert not backoff.due(100.0)
    backoff.started(0.0)
    assert not backoff.due(100.0)
    backoff.died(100.0)
    backoff.started(100.5)
    assert not backoff.due(1000.0)


@pytest.mark.parametrize("kwargs", [{"initial_delay": 0.0},
                                    {"initial_delay": 2.0, "max_delay": 1.0},
                                    {"stable_period": 0.0}])
def test_bad_parameters_are_refused(kwargs):
    with pytest.raises(ValueError):
        RespawnParams(**kwargs)
