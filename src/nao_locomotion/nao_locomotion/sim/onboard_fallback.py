"""What the robot does on its own when plans stop coming: its onboard fallback.

A robot's firmware does not freeze when its planner goes silent (mid-swing a frozen
posture is a fall: the swing sole stays in the air and the robot tips over the stance
foot). When the low level's watchdog trips, this fallback takes the servo targets from
the posture measured at that moment to a safe posture over ``settle_time``, on a
smoothstep (zero joint speed at both ends), so the swing sole comes down to the floor
beside the stance sole as both legs reach the standing joint angles; the robot then
stands on both feet. Modes:

* ``step_down``: the swing sole comes straight down where it is and the torso goes level
  over the midpoint of the soles at standing height (:mod:`step_down_posture`): the step
  ends where it was, and the robot stands with its feet apart;
* ``stand``: the safe posture is the nominal standing pose (feet together: the swing leg
  also moves sideways and forward or back in the joint-space blend);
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
from nao_locomotion.sim.step_down_posture import StepDownPosture

FALLBACK_MODES = ("step_down", "stand", "crouch", "hold")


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
        step_down: the step-down posture (needed by ``step_down``).
        settle_time: time to move from the trip posture to the safe one (s).
        crouch_knee: extra knee bend of ``crouch`` (rad).

    ``trip(q, quat, t)`` starts it from the measured posture ``q`` and torso orientation
    ``quat`` (x y z w) at ``t``; ``step(q, t)`` returns the target at ``t`` (``q`` starts
    it, level, if it was not tripped); ``settled(t)`` says whether the safe posture is
    reached.
    """

    def __init__(self, standing: np.ndarray, mode: str = "step_down",
                 settle_time: float = 0.4, crouch_knee: float = 0.2,
                 step_down: StepDownPosture | None = None):
        if mode not in FALLBACK_MODES:
            raise ValueError(f"fallback mode must be one of {FALLBACK_MODES}")
        if mode == "step_down" and step_down is None:
            raise ValueError("the step_down fallback needs a StepDownPosture")
        self._step_down = step_down
        if settle_time <= 0.0:
            raise ValueError("settle_time must be positive")
        self.mode = mode
        self.settle_time = settle_time
        #: the posture it settles to (step_down: computed at each trip)
        self.safe = crouched(standing, crouch_knee) if mode == "crouch" else standing.copy()
        self.reset()

    def reset(self) -> None:
        self.start_q: np.ndarray | None = None
        self.tripped_at: float | None = None

    def trip(self, q: np.ndarray, quat_xyzw, t: float) -> None:
        self.start_q = np.array(q, dtype=float)
        self.tripped_at = t
        if self._step_down is not None and self.mode == "step_down":
            self.safe = self._step_down(self.start_q, quat_xyzw)

    def settled(self, t: float) -> bool:
        return self.tripped_at is not None and t - self.tripped_at >= self.settle_time

    def step(self, q: np.ndarray, t: float) -> np.ndarray:
        """Servo target (25,) rad at sim time ``t`` (s)."""
        if self.start_q is None:
            self.trip(q, np.array([0.0, 0.0, 0.0, 1.0]), t)
        assert self.start_q is not None and self.tripped_at is not None
        if self.mode == "hold":
            return self.start_q.copy()
        tau = float(np.clip((t - self.tripped_at) / self.settle_time, 0.0, 1.0))
        s = tau * tau * (3.0 - 2.0 * tau)
        return (1.0 - s) * self.start_q + s * self.safe
