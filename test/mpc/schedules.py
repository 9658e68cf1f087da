"""Contact schedules for the MPC tests (a test-local swing profile, not the gait module's),
the stage references of a robot at rest under a command, and a bare reference generator."""

import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc.references import ReferenceGenerator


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


def references_at_rest(mpc, command, nodes=6):
    """Stage parameters (nodes, N_PARAM) the MPC's references give a robot at rest on both
    soles (CoM 0.3 m up, soles 0.1 m apart) asked for ``command`` (vx, vy, wz)."""
    schedule = ContactSchedule(0.0, 0.02, np.ones((nodes, 2)), np.zeros((nodes, 2)),
                               np.zeros((nodes, 2)))
    soles = (np.array([[0.0, 0.05, 0.0], [0.0, -0.05, 0.0]]), np.zeros(2),
             np.tile([0.0, 0.0, 1.0], (2, 1)))
    mpc.references.reset()
    return mpc.references.stage_references(0.0, schedule, command, np.array([0.0, 0.0, 0.3]),
                                           np.zeros(3), 0.0, soles)


def bare_references(width=0.1, **fields) -> ReferenceGenerator:
    """A reference generator of a 5.3 kg robot with its soles ``width`` (m) apart, no
    capture-point feedback and the shipped reach limits; ``fields``: others, or these
    replaced."""
    defaults = dict(
        mass=5.3, yaw_inertia=0.05, base_height=0.33,
        sole_offsets=np.array([[0.0, width / 2], [0.0, -width / 2]]),
        corner_centre=np.zeros(2), toe_length=0.1, foothold_window=0.6, capture_gain=0.0,
        slack=0.03, yaw_slack=0.2, relax_time=0.3, max_step_length=0.16,
        min_width_fraction=1.0, max_extra_width=0.15, max_foot_yaw=0.4)
    return ReferenceGenerator(**{**defaults, **fields})
