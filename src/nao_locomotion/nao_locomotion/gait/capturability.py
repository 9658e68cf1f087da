"""The largest push the linear inverted pendulum can catch in N steps.

A bound for a gait's push recovery that no controller of that gait can beat: the robot
as its centre of mass on a massless leg at constant height (ω = √(g/z)), the centre of
pressure p anywhere on the stance sole, instantaneous steps within a reach. The
divergent component ξ = c + ċ/ω obeys ξ̇ = ω (ξ − p) + F/(m ω) under a horizontal push
F, so along the push's direction, the stance ankle at 0:

* **N-step capture offsets** (Koolen et al., "Capturability-based analysis and control
  of legged locomotion", IJRR 2012): with p at the sole edge ``cop_reach`` ahead, ξ is
  caught without a step if ξ ≤ d_0 = ``cop_reach``; a step of ``step_reach`` after a
  time Δt catches it in N steps if ξ e^{ωΔt} − p (e^{ωΔt} − 1) ≤ ``step_reach`` + d_{N−1},
  so d_N = d_0 + (``step_reach`` + d_{N−1} − d_0) e^{−ωΔt}.
* **A push** of F for τ seconds on the robot at rest with its CoM at c_0 (p held at the
  edge throughout) leaves ξ(τ) = p + (c_0 − p) e^{ωτ} + F/(m ω²) (e^{ωτ} − 1); the largest
  F caught in N steps makes that d_N.

The bound is optimistic for the real robot: the sole rolls before its edge carries the
whole centre of pressure, a step takes reaction time before it starts, and the swing
sole cannot land before its swing ends. Frames: the push's direction, from the stance
ankle (m); forces in N; times in s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.gait.capture_step import GRAVITY


@dataclass(frozen=True)
class StepLimits:
    """A gait's stepping along one push direction.

    Args:
        com_height (m): constant CoM height of the pendulum.
        cop_reach (m): stance ankle to the sole's edge along the push.
        step_reach (m): farthest a step moves the stance ankle along the push.
        first_step_time (s): push end to the first touchdown.
        step_time (s): touchdown to touchdown of the later steps.
    """

    com_height: float
    cop_reach: float
    step_reach: float
    first_step_time: float
    step_time: float

    @property
    def omega(self) -> float:
        """Pendulum rate ω (1/s)."""
        return float(np.sqrt(GRAVITY / self.com_height))


def capture_offset(limits: StepLimits, steps: int) -> float:
    """d_N: the largest ξ (m, from the stance ankle along the push) caught in ``steps``
    steps (0: by the sole's centre of pressure alone)."""
    d = limits.cop_reach
    for k in range(steps):  # from the last step back to the first, which is sooner
        dt = limits.step_time if k < steps - 1 else limits.first_step_time
        d = limits.cop_reach + (limits.step_reach + d - limits.cop_reach) * np.exp(
            -limits.omega * dt)
    return float(d)


def push_capture_point(limits: StepLimits, mass: float, force: float, duration: float,
                       com_start: float) -> float:
    """ξ (m, from the stance ankle) at the end of a push of ``force`` (N) for ``duration``
    (s) on the robot of ``mass`` (kg) at rest with its CoM at ``com_start`` (m), the
    centre of pressure at the sole's edge."""
    omega, p = limits.omega, limits.cop_reach
    grow = np.exp(omega * duration)
    return float(p + (com_start - p) * grow + force / (mass * omega**2) * (grow - 1.0))


def largest_push(limits: StepLimits, mass: float, duration: float, com_start: float,
                 steps: int) -> float:
    """The largest push (N) of ``duration`` (s) that ``steps`` steps can catch, the robot
    of ``mass`` (kg) at rest with its CoM at ``com_start`` (m from the stance ankle)."""
    at_rest = push_capture_point(limits, mass, 0.0, duration, com_start)
    per_newton = (np.exp(limits.omega * duration) - 1.0) / (mass * limits.omega**2)
    return float((capture_offset(limits, steps) - at_rest) / per_newton)
