"""Contact detection per sole from the measured normal force, with hysteresis.

The normal force is the z component (sole frame, N) of the measured wrench the floor
exerts on the robot at that sole: positive when the sole is loaded. A sole becomes in
contact when the force rises above ``on_force`` and leaves contact when it falls below
``off_force`` (< ``on_force``), so force ripple around one threshold does not chatter.
"""

from __future__ import annotations

import numpy as np


class ContactDetector:
    """Hysteresis on the normal force of each sole (left, right)."""

    def __init__(self, on_force: float, off_force: float, initial: bool = True):
        if not off_force < on_force:
            raise ValueError(f"contact off force {off_force} N must be below the on force "
                             f"{on_force} N")
        self.on_force = float(on_force)
        self.off_force = float(off_force)
        self._initial = bool(initial)
        self.reset()

    def reset(self) -> None:
        """Forget the state: the next step decides from the force alone."""
        self._state: np.ndarray | None = None

    @property
    def state(self) -> np.ndarray:
        """(2,) bool contact flags of the last step."""
        return (np.full(2, self._initial) if self._state is None else self._state.copy())

    def step(self, normal_force: np.ndarray, t: float) -> np.ndarray:
        """Update with the (2,) normal forces (N) measured at ``t`` (s); return the flags.

        On the first step a force between the thresholds counts as contact when
        ``initial`` is True (a robot started standing).
        """
        force = np.asarray(normal_force, dtype=float)
        if self._state is None:
            self._state = np.where(force >= self.on_force, True,
                                   np.where(force <= self.off_force, False, self._initial))
            return self._state.copy()
        self._state = np.where(self._state, force > self.off_force, force >= self.on_force)
        return self._state.copy()
