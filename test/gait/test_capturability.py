"""The N-step push bound against the pendulum integrated numerically (RK4 on the CoM)."""

from __future__ import annotations

import numpy as np
import pytest

from nao_locomotion.gait.capturability import (
    GRAVITY,
    StepLimits,
    capture_offset,
    largest_push,
    push_capture_point,
)

MASS, PUSH = 5.3, 0.1
LIMITS = [StepLimits(0.27, 0.08, 0.16, 0.35, 0.40), StepLimits(0.25, 0.05, 0.25, 0.25, 0.30)]


def _simulate(limits: StepLimits, force: float, steps: int, dt: float = 1e-4) -> float:
    """ξ − the stance ankle's edge (m) at the last touchdown: c̈ = ω² (c − p) + F/m
    integrated by RK4 from rest at the ankle, the centre of pressure on the edge and each
    step as far as it reaches (≤ 0: caught)."""
    w2 = GRAVITY / limits.com_height
    x = np.zeros(2)  # CoM position and velocity along the push, from the first ankle
    ankle, t = 0.0, 0.0
    touchdowns = [PUSH + limits.first_step_time + k * limits.step_time for k in range(steps)]
    end = touchdowns[-1] if steps else PUSH

    def rate(state, push):
        return np.array([state[1], w2 * (state[0] - ankle - limits.cop_reach) + push])

    while t < end - 1e-12:
        h = min(dt, end - t)
        if touchdowns and t >= touchdowns[0] - 1e-12:
            touchdowns.pop(0)
            ankle += limits.step_reach
        if t < PUSH < t + h:  # land the push's end on a step boundary
            h = PUSH - t
        push = force / MASS if t < PUSH - 1e-12 else 0.0  # the steps end at the push's end
        k1 = rate(x, push)
        k2 = rate(x + h / 2 * k1, push)
        k3 = rate(x + h / 2 * k2, push)
        k4 = rate(x + h * k3, push)
        x, t = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + h
    if steps:
        ankle += limits.step_reach
    return float(x[0] + x[1] / np.sqrt(w2) - ankle - limits.cop_reach)


@pytest.mark.parametrize("limits", LIMITS)
@pytest.mark.parametrize("steps", [0, 1, 2, 3])
def test_the_largest_push_is_caught_and_a_larger_one_is_not(limits, steps):
    force = largest_push(limits, MASS, PUSH, 0.0, steps)
    assert _simulate(limits, 0.99 * force, steps) < 0.0
    assert _simulate(limits, 1.01 * force, steps) > 0.0


@pytest.mark.parametrize("limits", LIMITS)
def test_push_capture_point_matches_the_integrated_pendulum(limits):
    force = 30.0
    xi = push_capture_point(limits, MASS, force, PUSH, 0.0)
    assert xi - limits.cop_reach == pytest.approx(_simulate(limits, force, 0), abs=1e-6)


def test_more_steps_catch_more_but_less_each_time():
    d = [capture_offset(LIMITS[0], n) for n in range(5)]
    gains = np.diff(d)
    assert np.all(gains > 0.0)
    assert np.all(gains[1:] < 0.2 * gains[:-1])  # e^{-ω Δt} ≈ 0.09 for a 0.4 s step
