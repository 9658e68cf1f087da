"""Sideways footholds with ``side_step_lead``: the leading sole (on the side of v_y) takes
the trailing sole's share v_y T_swing / 2 of the lateral step, which the trailing sole
loses where the stance-width clamp does not hold it anyway (docs/walking.md)."""

import numpy as np
import pytest
from schedules import bare_references

from nao_locomotion.gait.contact_schedule import ContactSchedule

DT, NODES, SWING_NODES = 0.02, 26, 15   # a 0.3 s swing from node 0, touchdown at node 15
WIDTH = 0.1


def generator(lead):
    return bare_references(WIDTH, side_step_lead=lead)


def foothold_y(foot, lead, vy, width=WIDTH):
    """Lateral foothold of ``foot`` (0 left, 1 right) swinging from node 0, robot at rest
    with its soles ``width`` apart about the CoM, command (0, vy, 0)."""
    contact = np.ones((NODES, 2))
    contact[:SWING_NODES, foot] = 0.0
    progress = np.zeros((NODES, 2))
    progress[:SWING_NODES, foot] = np.arange(SWING_NODES) / SWING_NODES
    schedule = ContactSchedule(0.0, DT, contact, np.zeros((NODES, 2)), progress)
    soles = (np.array([[0.0, width / 2, 0.0], [0.0, -width / 2, 0.0]]), np.zeros(2),
             np.tile([0.0, 0.0, 1.0], (2, 1)))
    ref = generator(lead)
    ref.stage_references(0.0, schedule, (0.0, vy, 0.0), np.array([0.0, 0.0, 0.3]),
                         np.zeros(3), 0.0, soles)
    return float(ref.footholds[foot, 1])


def test_the_leading_sole_takes_the_trailing_share():
    vy, t_swing = 0.1, SWING_NODES * DT
    share = vy * t_swing / 2
    # Left leads walking left: one more share outwards.
    assert foothold_y(0, 1.0, vy) - foothold_y(0, 0.0, vy) == pytest.approx(share)
    assert foothold_y(0, 0.5, vy) - foothold_y(0, 0.0, vy) == pytest.approx(share / 2)
    # Mirrored: the right sole leads walking right.
    assert foothold_y(1, 0.0, -vy) - foothold_y(1, 1.0, -vy) == pytest.approx(share)
    # Walking right the left sole trails. From the nominal width its foothold is held at
    # the stance width from the right sole either way; after a wide step (soles 0.3 m
    # apart) its share goes: it lands one share less far towards the motion.
    assert foothold_y(0, 1.0, -vy) == pytest.approx(foothold_y(0, 0.0, -vy))
    assert foothold_y(0, 1.0, -vy) == pytest.approx(-WIDTH / 2 + WIDTH)
    wide = 0.3
    assert (foothold_y(0, 1.0, -vy, wide) - foothold_y(0, 0.0, -vy, wide)
            == pytest.approx(share))


def test_without_lateral_speed_nothing_moves():
    assert foothold_y(0, 1.0, 0.0) == pytest.approx(foothold_y(0, 0.0, 0.0))
