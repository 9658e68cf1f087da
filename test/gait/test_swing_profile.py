"""The Bezier swing height profile: continuity, apex, and velocity integrals."""

import numpy as np
import pytest

from nao_locomotion.gait import SwingProfile


@pytest.mark.parametrize("touchdown_speed", [0.0, 0.1])
def test_velocity_integrates_to_height_and_back(touchdown_speed):
    prof = SwingProfile(0.02, 0.3, touchdown_speed)
    n = 20001
    s = np.linspace(0.0, 1.0, n)
    vz = prof.velocity_at(s)
    dt = prof.duration / (n - 1)
    rise = np.trapezoid(vz[: n // 2 + 1], dx=dt)
    total = np.trapezoid(vz, dx=dt)
    assert rise == pytest.approx(0.02, rel=1e-6)
    assert total == pytest.approx(0.0, abs=1e-9)
    # The integrated velocity reproduces the height curve (they are one profile).
    z_int = np.concatenate([[0.0], np.cumsum(0.5 * (vz[1:] + vz[:-1]) * dt)])
    assert np.max(np.abs(z_int - prof.height_at(s))) < 1e-8
    assert prof.height_at(0.5) == pytest.approx(0.02)
    assert np.max(prof.height_at(s)) == pytest.approx(0.02)
    assert prof.velocity_at(1.0) == pytest.approx(-touchdown_speed)


def test_profile_is_continuous_and_zero_velocity_at_lift_off_and_apex():
    prof = SwingProfile(0.02, 0.3)
    s = np.linspace(0.0, 1.0, 3001)
    z = prof.height_at(s)
    vz = prof.velocity_at(s)
    assert np.max(np.abs(np.diff(z))) < 1e-4
    assert np.max(np.abs(np.diff(vz))) < 1e-3
    assert prof.velocity_at(0.0) == 0.0 and abs(prof.velocity_at(0.5)) < 1e-12
    assert prof.velocity_at(-0.1) == 0.0 and prof.velocity_at(1.1) == 0.0
    # Numerical derivative of the height matches the velocity (finite differences).
    fd = np.gradient(z, s * prof.duration)
    assert np.max(np.abs(fd[5:-5] - vz[5:-5])) < 1e-3


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError):
        SwingProfile(0.02, 0.0)
    with pytest.raises(ValueError):
        SwingProfile(-0.01, 0.3)


@pytest.mark.parametrize("touchdown_speed", [0.0, 0.1])
def test_an_array_of_progress_gives_the_values_of_each_scalar(touchdown_speed):
    prof = SwingProfile(0.03, 0.3, touchdown_speed)
    s = np.linspace(-0.2, 1.2, 141)
    # To a few ulp: numpy's array arithmetic may take SIMD paths the scalar one does not
    # (two heights differed by 1 ulp on one machine).
    np.testing.assert_array_max_ulp(prof.velocity_at(s),
                                    [float(prof.velocity_at(float(x))) for x in s], maxulp=4)
    np.testing.assert_array_max_ulp(prof.height_at(s),
                                    [float(prof.height_at(float(x))) for x in s], maxulp=4)
