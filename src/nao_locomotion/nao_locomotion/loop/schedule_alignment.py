"""Put a received contact schedule on the nodes of the MPC's own horizon.

The scheduler's ticks and the MPC's need not coincide (another node, another timer
phase, a schedule one tick old); the MPC needs flags at t + k dt. Each node takes the
schedule's value at the last schedule node at or before it (contacts are piecewise
constant); past the schedule's end the last node repeats.
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule


def align_schedule(schedule: ContactSchedule, t0: float, dt: float,
                   horizon: int) -> ContactSchedule:
    """``schedule`` sampled at ``t0 + k dt``, k = 0..horizon (s)."""
    times = t0 + dt * np.arange(horizon + 1)
    index = np.floor((times - schedule.t0) / schedule.dt + 1e-6).astype(int)
    index = np.clip(index, 0, schedule.horizon)
    return ContactSchedule(t0=t0, dt=dt, contact=schedule.contact[index].copy(),
                           swing_vz=schedule.swing_vz[index].copy(),
                           swing_progress=schedule.swing_progress[index].copy())
