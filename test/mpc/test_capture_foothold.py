"""The foothold's capture-point term: with ``capture_gain`` and ``capture_position_gain``
at 1 (no mean taken off), a swing sole's foothold moves by exactly how far the measured
capture point ξ = c + ċ/ω leads the reference's (the CoM reference standing still),
computed here from the pendulum's ω of the CoM height; the velocity part alone without
the position gain. A steady offset fades with the mean's time constant, and walking
sideways the lateral offset within the sway band moves nothing."""

import numpy as np
import pytest
from schedules import bare_references
from test_capture_growth import DT, HEIGHT, SOLES, SWING_NODES, WIDTH, left_foothold, schedule

from nao_locomotion.mpc.capture_lead import position_lead
from nao_locomotion.mpc.heading_frame import rot_z

GRAVITY = 9.81  # m/s²


def references(capture_gain, position_gain, mean_time=0.0, sway_time=0.0):
    return bare_references(
        WIDTH, capture_gain=capture_gain, capture_position_gain=position_gain,
        position_mean_time=mean_time, position_sway_time=sway_time,
        max_step_length=0.3, min_width_fraction=0.0, max_extra_width=0.3)


def pushed(com_xy, velocity_xy):
    """The reference set at rest at the origin, then the CoM at ``com_xy`` (m) moving at
    ``velocity_xy`` (m/s) one tick later."""
    return [(0.0, np.r_[0.0, 0.0, HEIGHT], np.zeros(3)),
            (DT, np.r_[com_xy, HEIGHT], np.r_[velocity_xy, 0.0])]


@pytest.mark.parametrize("com_xy, velocity_xy", [((0.02, 0.01), (0.15, -0.1)),
                                                 ((-0.025, 0.0), (0.0, 0.2))])
def test_the_foothold_moves_by_the_measured_capture_point_lead(com_xy, velocity_xy):
    at_rest = left_foothold(references(1.0, 1.0), pushed((0.0, 0.0), (0.0, 0.0)))
    moved = left_foothold(references(1.0, 1.0), pushed(com_xy, velocity_xy))
    omega = np.sqrt(GRAVITY / HEIGHT)
    xi = np.asarray(com_xy) + np.asarray(velocity_xy) / omega
    assert moved - at_rest == pytest.approx(xi, abs=1e-9)
    # Without the position part only the velocity's share moves it.
    velocity_only = left_foothold(references(1.0, 0.0), pushed(com_xy, velocity_xy))
    assert velocity_only - at_rest == pytest.approx(np.asarray(velocity_xy) / omega, abs=1e-9)


def test_beyond_the_reference_slack_the_dragged_reference_moves_it_the_rest():
    # 5 cm ahead, beyond the 3 cm slack: the reference is dragged to 3 cm behind the CoM.
    # Without the position part the foothold follows the drag alone (2 cm); with it, the
    # whole 5 cm.
    at_rest = left_foothold(references(0.0, 1.0), pushed((0.0, 0.0), (0.0, 0.0)))
    moved = left_foothold(references(0.0, 1.0), pushed((0.05, 0.0), (0.0, 0.0)))
    assert moved - at_rest == pytest.approx([0.05, 0.0], abs=1e-9)
    dragged = left_foothold(references(0.0, 0.0), pushed((0.05, 0.0), (0.0, 0.0)))
    assert dragged - at_rest == pytest.approx([0.02, 0.0], abs=1e-9)


def test_a_steady_lag_fades_with_the_mean():
    # The CoM held 2 cm behind the reference (within the slack) for 1 s of ticks: the
    # mean's first-order filter (0.5 s) takes all but (1 − DT/τ)^k of it.
    tau, ticks = 0.5, 50
    ref = references(0.0, 1.0, mean_time=tau)
    com = np.r_[-0.02, 0.0, HEIGHT]
    ref.stage_references(0.0, schedule(0.0, SWING_NODES), (0.0, 0.0, 0.0),
                         np.r_[0.0, 0.0, HEIGHT], np.zeros(3), 0.0, SOLES)
    base = ref.footholds[0, :2].copy()
    for k in range(1, ticks + 1):
        ref.stage_references(k * DT, schedule(k * DT, SWING_NODES), (0.0, 0.0, 0.0), com,
                             np.zeros(3), 0.0, SOLES)
    left = (1.0 - DT / tau) ** ticks
    assert ref.footholds[0, :2] - base == pytest.approx([-0.02 * left, 0.0], abs=1e-9)
    assert left < 0.15


def test_walking_sideways_the_sway_band_holds_the_lateral_part():
    # Asked for 0.1 m/s sideways with a 0.2 s sway time: a 2 cm band. The reference has
    # moved 2 mm to the left by the second tick, so 1.5 cm to the left moves nothing
    # sideways; 3 cm left (2.8 cm from the reference) moves the foothold by the 0.8 cm
    # beyond the band; 3 cm right, where the 3 cm slack holds the reference, by 1 cm. The
    # forward part is not banded.
    def foothold(position_gain, offset):
        ref = references(0.0, position_gain, sway_time=0.2)
        ref.stage_references(0.0, schedule(0.0, SWING_NODES), (0.0, 0.1, 0.0),
                             np.r_[0.0, 0.0, HEIGHT], np.zeros(3), 0.0, SOLES)
        ref.stage_references(DT, schedule(DT, SWING_NODES - 1), (0.0, 0.1, 0.0),
                             np.r_[offset, HEIGHT], np.zeros(3), 0.0, SOLES)
        return ref.footholds[0, :2].copy()

    def lead(offset):
        return foothold(1.0, offset) - foothold(0.0, offset)

    assert lead([0.01, 0.015]) == pytest.approx([0.01, 0.0], abs=1e-9)
    assert lead([0.0, 0.03]) == pytest.approx([0.0, 0.008], abs=1e-9)
    assert lead([0.0, -0.03]) == pytest.approx([0.0, -0.01], abs=1e-9)


def test_a_lag_that_turns_with_the_robot_is_steady():
    # Turning at 0.6 rad/s, the CoM 2 cm behind and 1 cm right of its reference in the
    # heading frame: the heading-frame mean takes it as it would walking straight, so the
    # lead decays as (1 − DT/τ)^k; in world axes the same offset turns 1.8 rad in 3 s.
    tau, rate, ticks = 0.5, 0.6, 150
    offset_h = np.array([-0.02, -0.01])
    mean = np.zeros(2)
    for k in range(1, ticks + 1):
        yaw = rate * k * DT
        lead, mean = position_lead(rot_z(yaw) @ offset_h, mean, yaw, DT, tau, 0.0)
    assert np.linalg.norm(lead) == pytest.approx(
        np.linalg.norm(offset_h) * (1.0 - DT / tau) ** ticks, rel=1e-9)
    assert np.linalg.norm(lead) < 1e-4
