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
        # Only the joints with play (a few) have a state: the others always pass the
        # torque. Per joint in Python floats: for so few numbers the same IEEE arithmetic
        # as numpy's, without its per-call cost.
        self._joints = np.nonzero(self.has_play)[0]
        self._half = self.half[self._joints].tolist()
        self._inertia = self.inertia[self._joints].tolist()
        self.reset()

    def reset(self) -> None:
        """Motor sides in the middle of their gaps, at rest."""
        self._theta = [0.0] * len(self._joints)
        self._omega = [0.0] * len(self._joints)

    @property
    def theta(self) -> np.ndarray:
        """(n,) motor-side angle in the gap relative to the joint (rad)."""
        return self._full(self._theta)

    @property
    def omega(self) -> np.ndarray:
        """(n,) its rate (rad/s)."""
        return self._full(self._omega)

    def _full(self, values: list[float]) -> np.ndarray:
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
        torques = tau.take(self._joints).tolist()
        theta, omega = self._theta, self._omega
        if all(th * t >= h * abs(t)
               for th, t, h in zip(theta, torques, self._half, strict=True)):
            return tau
        accelerations = a_joint.take(self._joints).tolist()
        out = []
        for i, (t, h, inertia) in enumerate(zip(torques, self._half, self._inertia,
                                                strict=True)):
            if theta[i] * t >= h * abs(t):  # engaged: the torque passes
                omega[i] = 0.0
                out.append(t)
                continue
            w = omega[i] + dt * (t / inertia - accelerations[i])
            th = theta[i] + dt * w
            theta[i] = min(max(th, -h), h)
            if abs(th) >= h:  # impact: the relative momentum passes within the step
                omega[i] = 0.0
                out.append(inertia * w / dt)
            else:
                omega[i] = w
                out.append(0.0)
        result = tau.copy()
        result[self._joints] = out
        return result
