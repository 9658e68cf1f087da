"""Contact detection: hysteresis on the sole normal force."""

import numpy as np
import pytest

from nao_locomotion.estimation import ContactDetector


def test_hysteresis_holds_between_thresholds():
    det = ContactDetector(on_force=12.0, off_force=6.0)
    forces = [0.0, 8.0, 11.9, 12.0, 8.0, 6.1, 6.0, 3.0, 9.0, 13.0]
    expected = [False, False, False, True, True, True, False, False, False, True]
    out = [det.step(np.array([f, 30.0]), 0.002 * i)[0] for i, f in enumerate(forces)]
    assert out == expected
    assert det.state.tolist() == [True, True]


def test_first_sample_between_thresholds_uses_the_initial_guess():
    assert ContactDetector(12.0, 6.0, initial=True).step(np.array([9.0, 1.0]), 0.0).tolist() \
        == [True, False]
    assert ContactDetector(12.0, 6.0, initial=False).step(np.array([9.0, 20.0]), 0.0
                                                          ).tolist() == [False, True]


def test_reset_forgets_and_bad_thresholds_are_refused():
    det = ContactDetector(12.0, 6.0)
    det.step(np.array([30.0, 30.0]), 0.0)
    det.reset()
    assert det.step(np.array([0.0, 30.0]), 0.0).tolist() == [False, True]
    with pytest.raises(ValueError):
        ContactDetector(5.0, 6.0)
