"""Play (backlash) in NAO's gearboxes: the motor turns freely across a gap before it
drives the joint.

State per joint (vectorised): the motor side's angle relative to the joint,
``theta in [-b/2, b/2]`` (rad at the joint, ``b`` the play), and its rate ``omega``.

* **Engaged** (``theta`` at an end of the gap and the motor torque pushing into it): the
  torque passes to the joint unchanged.
* **Free** (inside the gap, or the torque pulling away from the end it rests on): no
  torque reaches the joint; the rotor, inertia ``J`` (the drive's reflected rotor
  inertia, the MuJoCo armature), accelerates relative to the joint by
  ``tau / J - a_joint``.
* **Impact**: reaching an end, the rotor's relative momentum ``J omega`` passes to the
  joint within that step (an inelastic gear contact); MuJoCo's joint inertia already
  includes ``J``, so the joint's speed change is the one of the momentum balance.

Simplification: while free the rotor inertia stays on the joint in MuJoCo (the joint
is a little heavier than it is while the motor crosses the gap).
"""

from __future__ import annotations

import numpy as np


class JointPlay:
    """Backlash of each drive; ``reset()``, ``step(tau_motor, a_joint, dt)``.

    Args:
        play: (n,) gap width ``b`` per joint (rad); 0 = no play.
        rotor_inertia: (n,) reflected rotor inertia ``J`` (kg·m²), > 0 where play > 0.
    """

    def __init__(self, play: np.ndarray, rotor_inertia: np.ndarray):
        self.half = 0.5 * np.asarray(play, dtype=float)
        self.has_play = self.half > 0.0
        self.inertia = np.where(self.has_play, rotor_inertia, 1.0)
        if np.any(self.inertia <= 0.0):
            raise ValueError("a joint with play needs a positive rotor inertia")
        # Only the joints with play have a state: the others always pass the torque.
        self._joints = np.nonzero(self.has_play)[0]
        self._half = self.half[self._joints]
        self._inertia = self.inertia[self._joints]
        self.reset()

    def reset(self) -> None:
        """Motor sides in the middle of their gaps, at rest."""
        self._theta = np.zeros(len(self._joints))
        self._omega = np.zeros(len(self._joints))

    @property
    def theta(self) -> np.ndarray:
        """(n,) motor-side angle in the gap relative to the joint (rad)."""
        return self._full(self._theta)

    @property
    def omega(self) -> np.ndarray:
        """(n,) its rate (rad/s)."""
        return self._full(self._omega)

    def _full(self, values: np.ndarray) -> np.ndarray:
        out = np.zeros_like(self.half)
        out[self._joints] = values
        return out

    def engaged(self, tau: np.ndarray) -> np.ndarray:
        """(n,) bool: the motor torque ``tau`` passes to the joint (no play, or pushing)."""
        # At an end (|theta| = b/2) pushing into it: theta tau = b/2 |tau|; inside, less.
        return self.theta * tau >= self.half * np.abs(tau)

    def step(self, tau: np.ndarray, a_joint: np.ndarray, dt: float) -> np.ndarray:
        """Torque (n,) reaching the joints over the next ``dt`` from motor torques ``tau``
        (N·m), with the joints' current accelerations ``a_joint`` (rad/s²)."""
        joints = self._joints
        t = tau[joints]
        engaged = self._theta * t >= self._half * np.abs(t)
        if engaged.all():
            return tau
        free = ~engaged
        omega = np.where(free, self._omega + dt * (t / self._inertia - a_joint[joints]), 0.0)
        theta = self._theta + dt * omega
        hit = free & (np.abs(theta) >= self._half)
        self._theta = np.minimum(np.maximum(theta, -self._half), self._half)
        impulse = np.where(hit, self._inertia * omega / dt, 0.0)
        self._omega = np.where(hit, 0.0, omega)
        out = tau.copy()
        out[joints] = np.where(engaged, t, 0.0) + impulse
        return out
