"""PreparationChoice: the next plan's send time with and without a preparation.

Reference: the send time after the next estimate written out by hand for each case,
max(0, T_prep − time_left) + T_fb with the preparation, T_whole without.
"""

import pytest

from nao_locomotion.loop.preparation_choice import PROBE_AFTER, SMOOTHING, PreparationChoice


def _choice(prep, fb, whole):
    choice = PreparationChoice()
    choice.record_preparation(prep)
    choice.record_tick(fb, prepared=True)
    if whole is not None:
        choice.record_tick(whole, prepared=False)
    return choice


def test_a_preparation_that_fits_before_the_next_estimate_is_always_made():
    choice = _choice(0.007, 0.007, 0.014)
    assert choice.choose(0.008)
    assert choice.choose(None), "unbounded (lockstep)"


@pytest.mark.parametrize("time_left, prepare", [
    # 7 ms preparation, 7.5 ms prepared feedback, 14.5 ms whole tick: 7 ms saved.
    (0.005, True),   # 2 ms late + 7.5 = 9.5 ms against 14.5 ms
    (0.001, True),   # 6 ms late + 7.5 = 13.5 ms against 14.5 ms
    (-0.0005, False),  # 7.5 ms late + 7.5 = 15 ms against 14.5 ms
])
def test_an_overrunning_preparation_is_made_when_it_still_answers_sooner(time_left, prepare):
    choice = _choice(0.007, 0.0075, 0.0145)
    assert choice.choose(time_left) is prepare


def test_without_a_measured_whole_tick_an_overrunning_preparation_is_skipped():
    choice = _choice(0.007, 0.0075, None)
    assert not choice.choose(0.0069)
    assert choice.choose(0.0071)


def test_after_many_skips_in_a_row_one_preparation_re_measures_the_feedback():
    # The first prepared ticks were slow (25 ms against a 17 ms whole tick).
    choice = _choice(0.007, 0.025, 0.017)
    made = [choice.choose(0.005) for _ in range(2 * PROBE_AFTER + 2)]
    probes = [k for k, m in enumerate(made) if m]
    assert probes == [PROBE_AFTER, 2 * PROBE_AFTER + 1]
    # The probe measures a 7.5 ms feedback: the 2 ms overrun is worth it from then on.
    for _ in range(30):
        choice.record_tick(0.0075, prepared=True)
    assert choice.prepared_feedback < 0.0095
    assert all(choice.choose(0.005) for _ in range(3)) and choice.skipped_in_a_row == 0


def test_the_estimates_are_running_means_and_reset_forgets_them():
    choice = _choice(0.010, 0.006, 0.012)
    choice.record_tick(0.022, prepared=False)
    assert choice.whole_tick == pytest.approx(0.012 + SMOOTHING * 0.010)
    assert choice.prepared_feedback == 0.006, "a whole tick leaves the feedback's mean"
    choice.record_tick(0.0, prepared=True)
    assert choice.prepared_feedback == 0.006, "no time: nothing recorded"
    assert not choice.choose(0.0)
    choice.reset()
    assert (choice.preparation, choice.prepared_feedback, choice.whole_tick) == (0, 0, 0)
    assert choice.skipped_in_a_row == 0
