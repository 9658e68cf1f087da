"""The contact schedule over an MPC horizon: what the gait scheduler hands the MPC.

Feet are ordered as ``SOLE_FRAMES`` (left, right). Node k of the horizon sits at time
``t0 + k * dt``. On ``/gait/contact_schedule`` (trajectory_msgs/JointTrajectory) a
schedule is one point per node: ``positions`` = contact flags, ``velocities`` = swing
z-velocity reference, ``effort`` = swing progress; ``header.stamp`` = ``t0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Sole indices of the schedule's columns (``SOLE_FRAMES`` order).
LEFT, RIGHT = 0, 1


@dataclass(frozen=True)
class ContactSchedule:
    """Contact flags and swing references at the nodes of a horizon.

    Attributes:
        t0: time of node 0 (s, the clock in use).
        dt: node spacing (s).
        contact: (N+1, 2) flags, 1.0 = the sole is in stance, 0.0 = swing.
        swing_vz: (N+1, 2) reference z-velocity of a swinging sole (m/s, world z; 0 in stance).
        swing_progress: (N+1, 2) fraction of the current swing elapsed at the node
            (0 at lift-off, 1 at touchdown; 0 in stance).
    """

    t0: float
    dt: float
    contact: np.ndarray
    swing_vz: np.ndarray
    swing_progress: np.ndarray

    def __post_init__(self):
        shape = np.shape(self.contact)
        if len(shape) != 2 or shape[1] != 2 or shape[0] < 2:
            raise ValueError(f"contact must be (N+1, 2) with N >= 1, got {shape}")
        for name in ("swing_vz", "swing_progress"):
            if np.shape(getattr(self, name)) != shape:
                raise ValueError(f"{name} must have the shape of contact {shape}")
        if not self.dt > 0.0:
            raise ValueError(f"dt must be positive, got {self.dt}")

    @property
    def horizon(self) -> int:
        """Number of intervals N."""
        return self.contact.shape[0] - 1

    def swings(self, foot: int) -> list[tuple[int, int | None]]:
        """(first swing node, touchdown node or None past the horizon) of each swing of
        ``foot``, in order."""
        out, k, contact = [], 0, self.contact[:, foot]
        n1 = len(contact)
        while k < n1:
            if contact[k] > 0.5:
                k += 1
                continue
            start = k
            while k < n1 and contact[k] < 0.5:
                k += 1
            out.append((start, k if k < n1 else None))
        return out

    @classmethod
    def standing(cls, t0: float, dt: float, horizon: int) -> ContactSchedule:
        """Both soles in stance at every node."""
        ones = np.ones((horizon + 1, 2))
        zeros = np.zeros((horizon + 1, 2))
        return cls(t0, dt, ones, zeros, zeros.copy())


def align_schedule(schedule: ContactSchedule, t0: float, dt: float,
                   horizon: int) -> ContactSchedule:
    """``schedule`` sampled at ``t0 + k dt``, k = 0..horizon (s): each node takes the value
    at the last schedule node at or before it (contacts are piecewise constant), the last
    node repeating past the schedule's end. The scheduler's ticks and the MPC's need not
    coincide (another node, another timer phase, a schedule one tick old), and the MPC
    prepares a tick ahead on the schedule it has."""
    times = t0 + dt * np.arange(horizon + 1)
    index = np.floor((times - schedule.t0) / schedule.dt + 1e-6).astype(int)
    index = np.clip(index, 0, schedule.horizon)
    return ContactSchedule(t0=t0, dt=dt, contact=schedule.contact[index].copy(),
                           swing_vz=schedule.swing_vz[index].copy(),
                           swing_progress=schedule.swing_progress[index].copy())
