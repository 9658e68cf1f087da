"""FSR distribution: total force and centre of pressure preserved, pads never pull."""

import itertools

import numpy as np
import pytest

from nao_locomotion.sim.fsr import FsrArray, contact_wrench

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


def reference_pad_forces(pads: np.ndarray, points: np.ndarray,
                         forces: np.ndarray) -> np.ndarray:
    """The distribution written out: pads, else each triple, else least squares per pair
    and single pad (total-force row weighted 1e3), matrices built and solved per call."""
    on_sole = points[:, 2] < 0.003
    fn = np.clip(forces[on_sole, 2], 0.0, None)
    if fn.sum() <= 0.0:
        return np.zeros(4)
    A = np.vstack([np.ones(4), pads.T])
    b = np.array([fn.sum(), fn @ points[on_sole, 0], fn @ points[on_sole, 1]])
    f = np.linalg.pinv(A) @ b
    if f.min() >= 0.0:
        return f
    best = None
    for subset in itertools.combinations(range(4), 3):
        sol = np.linalg.solve(A[:, subset], b)
        if sol.min() >= 0.0 and (best is None or sol @ sol < best[1] @ best[1]):
            best = (list(subset), sol)
    if best is None:
        best_err = np.inf
        W = np.diag([1e3, 1.0, 1.0])
        for subset in [s for k in (2, 1) for s in itertools.combinations(range(4), k)]:
            sol = np.linalg.lstsq(W @ A[:, subset], W @ b, rcond=None)[0]
            err = np.linalg.norm((A[:, subset] @ sol - b)[1:])
            if sol.min() >= 0.0 and err < best_err - 1e-12:
                best, best_err = (list(subset), sol), err
    out = np.zeros(4)
    out[best[0]] = best[1]
    return out


def test_pad_forces_equal_the_distribution_written_out_inside_and_beyond_the_pads():
    # CoPs from the heel edge to beyond the toe and past both sides, one to three contacts.
    fsr = FsrArray(PADS)
    rng = np.random.default_rng(1)
    branches = {"pads": 0, "triple": 0, "outside": 0}
    for _ in range(3000):
        k = int(rng.integers(1, 4))
        points = np.column_stack([rng.uniform(-0.06, 0.12, k), rng.uniform(-0.05, 0.06, k),
                                  rng.uniform(-0.001, 0.004, k)])
        forces = np.column_stack([rng.normal(0, 2, (k, 2)), rng.uniform(-2, 30, k)])
        expected = reference_pad_forces(PADS, points, forces)
        got = fsr.forces(points, forces)
        assert np.abs(got - expected).max() <= 1e-9 * max(1.0, np.abs(expected).max())
        b = fsr._A @ got
        inside = np.all(np.linalg.pinv(fsr._A) @ b >= 0.0)
        branches["pads" if inside else "triple" if np.count_nonzero(got) == 3
                 else "outside"] += got.any()
    assert min(branches.values()) > 100, branches


def test_contact_wrench_is_the_sum_of_the_forces_and_of_their_moments():
    rng = np.random.default_rng(2)
    points, forces = rng.normal(0, 0.05, (5, 3)), rng.normal(0, 10, (5, 3))
    w = contact_wrench(points, forces)
    assert w[:3] == pytest.approx(forces.sum(axis=0), abs=1e-12)
    assert w[3:] == pytest.approx(np.cross(points, forces).sum(axis=0), abs=1e-12)
    assert np.all(contact_wrench(np.zeros((0, 3)), np.zeros((0, 3))) == 0.0)
