"""The floor plane of the stance soles (mpc/floor_plane.py) and what the references make of
it: a swing sole's height reference ends at the floor's height at the foothold
(docs/walking.md, "The sloped floor"). Hand-computed values."""

import numpy as np
import pytest
from schedules import bare_references

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc.floor_plane import MAX_SLOPE, FloorPlane, follow_floor
from nao_locomotion.mpc.ocp import P_SWING_ZREF, P_TILT_REF

SLOPE = np.radians(3.0)
DT, NODES, SWING_NODES = 0.02, 26, 15  # the left sole swings over nodes 0 … 14


def sloped_normal(slope=SLOPE, heading=0.0):
    """Unit normal of a floor rising by ``slope`` (rad) towards ``heading`` (rad)."""
    return np.array([-np.sin(slope) * np.cos(heading), -np.sin(slope) * np.sin(heading),
                     np.cos(slope)])


def test_the_plane_passes_through_the_soles_with_their_normal():
    n = sloped_normal(heading=np.pi / 2)  # rises towards +y
    positions = np.array([[0.0, 0.05, 0.01], [0.0, -0.05, 0.01 - 0.1 * np.tan(SLOPE)]])
    plane = follow_floor(None, positions, np.tile(n, (2, 1)), np.ones(2, bool), 0.02, 0.2)
    np.testing.assert_allclose(plane.normal, n)
    assert plane.height_at(positions[0, :2]) == pytest.approx(positions[0, 2])
    assert plane.height_at(positions[1, :2]) == pytest.approx(positions[1, 2])
    # 0.1 m further uphill: 0.1 tan(3°) = 5.2 mm higher.
    assert (plane.height_at(positions[0, :2] + [0.0, 0.1]) - positions[0, 2]
            == pytest.approx(0.1 * np.tan(SLOPE)))


def test_a_plane_tilted_less_than_level_slope_is_level_at_its_point():
    point = np.array([0.0, 0.0, 0.004])
    for slope, rise in ((np.radians(0.9), 0.0), (np.radians(1.1), 0.1 * np.tan(np.radians(1.1)))):
        plane = FloorPlane(sloped_normal(slope), point)
        assert plane.height_at(np.array([0.1, 0.0])) == pytest.approx(0.004 + rise)


def test_the_normal_is_filtered_and_a_swing_sole_is_not_floor():
    level = FloorPlane(np.array([0.0, 0.0, 1.0]), np.zeros(3))
    tilted = sloped_normal()
    normals = np.array([tilted, [0.0, 0.0, 1.0]])  # the right sole swings, level
    positions = np.array([[0.0, 0.05, 0.002], [0.0, -0.05, 0.03]])
    plane = follow_floor(level, positions, normals, np.array([True, False]), 0.05, 0.2)
    # A quarter of the way (dt / τ) from level to the stance sole's normal, renormalised.
    expected = level.normal + 0.25 * (tilted - level.normal)
    np.testing.assert_allclose(plane.normal, expected / np.linalg.norm(expected))
    np.testing.assert_allclose(plane.point, positions[0])
    # No sole standing (a flight the schedule does not plan): the plane stays.
    assert follow_floor(plane, positions, normals, np.zeros(2, bool), 0.05, 0.2) is plane


def test_a_sole_on_its_edge_tilts_the_plane_at_most_max_slope():
    steep = sloped_normal(slope=np.radians(40.0))
    plane = follow_floor(None, np.zeros((2, 3)), np.tile(steep, (2, 1)), np.ones(2, bool),
                         0.02, 0.2)
    assert np.arccos(plane.normal[2]) == pytest.approx(MAX_SLOPE)
    assert np.linalg.norm(plane.normal) == pytest.approx(1.0)


def generator(floor_time):
    return bare_references(z_gain=20.0, tilt_gain=10.0, floor_time=floor_time)


def swing_references(floor_time, command=(0.2, 0.0, 0.0)):
    """(stage parameters, footholds) of the left sole swinging from node 0 while the right
    one stands on a floor rising 3° forward (+x), robot at rest above the soles."""
    contact = np.ones((NODES, 2))
    contact[:SWING_NODES, 0] = 0.0
    progress = np.zeros((NODES, 2))
    progress[:SWING_NODES, 0] = np.arange(SWING_NODES) / SWING_NODES
    schedule = ContactSchedule(0.0, DT, contact, np.zeros((NODES, 2)), progress)
    n = sloped_normal()
    soles = (np.array([[0.0, 0.05, 0.01], [0.0, -0.05, 0.0]]), np.zeros(2),
             np.array([[0.0, 0.0, 1.0], n]))  # the swinging left sole lifted level
    ref = generator(floor_time)
    p = ref.stage_references(0.0, schedule, command, np.array([0.0, 0.0, 0.3]),
                             np.zeros(3), 0.0, soles)
    return p, ref.footholds


def test_the_swing_sole_lands_at_the_floors_height():
    p, footholds = swing_references(floor_time=0.2)
    n = sloped_normal()
    x_td = footholds[0, 0]
    assert x_td > 0.02  # a step forward: uphill
    # Zero velocity reference: z_ref is the floor's height at the foothold over the swing.
    z_floor = -n[0] * x_td / n[2]  # the plane through the right sole origin (z = 0)
    assert z_floor == pytest.approx(x_td * np.tan(SLOPE))
    np.testing.assert_allclose(p[:SWING_NODES, P_SWING_ZREF.start], z_floor)
    # Its normal is still steered level: landing parallel to the floor was tried and not
    # kept (docs/walking.md, "The sloped floor").
    np.testing.assert_array_equal(p[:, P_TILT_REF], 0.0)


def test_with_floor_time_0_the_floor_is_level_at_z_0():
    p, _ = swing_references(floor_time=0.0)
    np.testing.assert_array_equal(p[:SWING_NODES, P_SWING_ZREF.start], 0.0)
