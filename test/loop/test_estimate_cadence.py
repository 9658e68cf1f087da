"""EstimateCadence: the wall time the next estimate is due, against sightings written out
by hand (estimates every 20 ms arriving at wall time stamp + 5 ms, some seen late)."""

import pytest

from nao_locomotion.loop.estimate_cadence import EstimateCadence

PERIOD, OFFSET = 0.02, 0.005


def test_late_sightings_do_not_delay_the_due_time():
    cadence = EstimateCadence(window=4)
    assert cadence.due(0.0) is None, "nothing seen yet"
    waits = [0.0, 0.007, 0.003, 0.009]  # seen this long after arriving
    for k, wait in enumerate(waits):
        cadence.arrived(k * PERIOD, k * PERIOD + OFFSET + wait)
    assert cadence.due(4 * PERIOD) == pytest.approx(4 * PERIOD + OFFSET)


def test_the_due_time_follows_the_clock_rate_and_forgets_old_sightings():
    cadence = EstimateCadence(window=2)
    # A clock at 0.5 s per wall second: one period of stamps is 40 ms of wall time.
    for k in range(3):
        cadence.arrived(k * PERIOD, 2 * k * PERIOD + OFFSET + (0.0 if k == 0 else 0.004))
    # The prompt first sighting left the window: the due time is the late ones'.
    assert cadence.due(3 * PERIOD, rate=0.5) == pytest.approx(6 * PERIOD + OFFSET + 0.004)
    cadence.reset()
    assert cadence.due(0.0) is None


def test_a_window_below_one_is_refused():
    with pytest.raises(ValueError, match="window"):
        EstimateCadence(window=0)
