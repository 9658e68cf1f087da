"""Contact schedules for the MPC tests (a test-local swing profile, not the gait module's)."""

import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule


def single_step(t0, horizon=25, dt=0.02, start=5, length=15, height=0.02, foot=0):
    """Both soles in stance except ``foot`` swinging over nodes [start, start + length).

    Swing height z(s) = 16 h s² (1 − s)², s ∈ [0, 1] (a quartic Bezier-like bump); the
    velocity reference is its time derivative.
    """
    contact = np.ones((horizon + 1, 2))
    vz = np.zeros((horizon + 1, 2))
    progress = np.zeros((horizon + 1, 2))
    duration = length * dt
    for k in range(start, min(start + length, horizon + 1)):
        s = (k - start) / length
        contact[k, foot] = 0.0
        progress[k, foot] = s
        vz[k, foot] = height * 16 * (2 * s * (1 - s) ** 2 - 2 * s**2 * (1 - s)) / duration
    return ContactSchedule(t0, dt, contact, vz, progress)
