"""FSR distribution: total force and centre of pressure preserved, pads never pull."""

import numpy as np
import pytest

from nao_locomotion.sim.fsr import FsrArray

PADS = np.array([[0.07025, 0.0299], [0.07025, -0.0231], [-0.03025, 0.0299],
                 [-0.02965, -0.0191]])


def test_inside_the_pads_total_and_cop_are_exact():
    fsr = FsrArray(PADS)
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(-0.02, 0.06, 6), rng.uniform(-0.015, 0.025, 6),
                              np.zeros(6)])
    forces = np.column_stack([np.zeros((6, 2)), rng.uniform(1, 5, 6)])
    pads = fsr.forces(points, forces)
    assert pads.min() >= 0
    total = forces[:, 2].sum()
    assert pads.sum() == pytest.approx(total)
    cop = forces[:, 2] @ points[:, :2] / total
    assert pads @ PADS / pads.sum() == pytest.approx(cop)
    w = fsr.sole_wrench(pads)
    assert w[2] == pytest.approx(total)
    assert w[3] == pytest.approx(forces[:, 2] @ points[:, 1])
    assert w[4] == pytest.approx(-(forces[:, 2] @ points[:, 0]))


def test_load_on_the_toe_keeps_the_total_and_moves_the_cop_to_the_front_pads():
    fsr = FsrArray(PADS)
    pads = fsr.forces(np.array([[0.105, 0.0, 0.0]]), np.array([[0.0, 0.0, 20.0]]))
    assert pads.min() >= 0
    assert pads.sum() == pytest.approx(20.0)
    assert pads[2:].sum() == pytest.approx(0.0, abs=1e-9)


def test_pulling_and_raised_contacts_do_not_load_the_pads():
    fsr = FsrArray(PADS)
    points = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.02]])
    forces = np.array([[0.0, 0.0, -3.0], [0.0, 0.0, 5.0]])
    assert fsr.forces(points, forces) == pytest.approx(np.zeros(4))
