"""What the robot does on its own when plans stop coming: its onboard fallback.

A robot's firmware does not freeze when its planner goes silent (mid-swing a frozen
posture is a fall: the swing sole stays in the air and the robot tips over the stance
foot). When the low level's watchdog trips, this fallback takes the servo targets from
the posture measured at that moment to a safe posture over ``settle_time``, on a
smoothstep (zero joint speed at both ends), so the swing sole comes down to the floor
beside the stance sole as both legs reach the standing joint angles; the robot then
stands on both feet. Modes:

* ``stand``: the safe posture is the nominal standing pose;
* ``crouch``: the standing pose with the knees bent ``crouch_knee`` more and hip and
  ankle pitch taking half each, so the soles stay level and the torso is lower;
* ``hold``: the posture measured at the trip is held (the former freeze; comparison only).

When a valid plan arrives, the low level leaves the fallback and follows the plan; the
controller plans from the measured state, i.e. from wherever the fallback brought it.
Times are sim time (s); postures (25,) in MOTOR_JOINTS order (rad).
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.model.nao_description import MOTOR_JOINTS

FALLBACK_MODES = ("stand", "crouch", "hold")


def crouched(standing: np.ndarray, knee: float) -> np.ndarray:
    """``standing`` with both knees bent ``knee`` rad more, hip and ankle pitch each
    taking half so the shank-thigh triangle keeps the sole parallel to the torso."""
    q = standing.copy()
    for side in "LR":
        q[MOTOR_JOINTS.index(f"{side}KneePitch")] += knee
        q[MOTOR_JOINTS.index(f"{side}HipPitch")] -= 0.5 * knee
        q[MOTOR_JOINTS.index(f"{side}AnklePitch")] -= 0.5 * knee
    return q


class OnboardFallback:
    """Servo targets of the fallback (see the module docstring).

    Args:
        standing: (25,) nominal standing pose (rad).
        mode: one of :data:`FALLBACK_MODES`.
        settle_time: time to move from the trip posture to the safe one (s).
        crouch_knee: extra knee bend of ``crouch`` (rad).

    ``trip(q, t)`` starts it from the measured posture ``q`` at ``t``; ``step(q, t)``
    returns the target at ``t`` (``q``, the measured posture, starts it if it was not
    tripped); ``settled(t)`` says whether the safe posture is reached.
    """

    def __init__(self, standing: np.ndarray, mode: str = "stand", settle_time: float = 0.4,
                 crouch_knee: float = 0.2):
        if mode not in FALLBACK_MODES:
            raise ValueError(f"fallback mode must be one of {FALLBACK_MODES}")
        if settle_time <= 0.0:
            raise ValueError("settle_time must be positive")
        self.mode = mode
        self.settle_time = settle_time
        self.safe = crouched(standing, crouch_knee) if mode == "crouch" else standing.copy()
        self.reset()

    def reset(self) -> None:
        self.start_q: np.ndarray | None = None
        self.tripped_at: float | None = None

    def trip(self, q: np.ndarray, t: float) -> None:
        self.start_q = np.array(q, dtype=float)
        self.tripped_at = t

    def settled(self, t: float) -> bool:
        return self.tripped_at is not None and t - self.tripped_at >= self.settle_time

    def step(self, q: np.ndarray, t: float) -> np.ndarray:
        """Servo target (25,) rad at sim time ``t`` (s)."""
        if self.start_q is None:
            self.trip(q, t)
        assert self.start_q is not None and self.tripped_at is not None
        if self.mode == "hold":
            return self.start_q.copy()
        tau = float(np.clip((t - self.tripped_at) / self.settle_time, 0.0, 1.0))
        s = tau * tau * (3.0 - 2.0 * tau)
        return (1.0 - s) * self.start_q + s * self.safe
