"""NAO's foot force sensors (FSR) from MuJoCo contacts, and the sole wrench they give.

Method. Each foot's contacts whose point lies on the sole plane (within
``SOLE_TOLERANCE`` of it, in the sole frame) are summed into a normal force ``F_z``
(sole z, clipped at 0: pads measure pressure only) and a centre of pressure ``c``.
These are distributed over the four FSR positions ``p_i`` (sole frame, x/y) by the
minimum-norm ``f >= 0`` with ``sum f_i = F_z`` and ``sum f_i p_i = F_z c`` (a small
QP solved exactly by its active sets: all four pads, else the best of the four pad
triples). Inside the FSR quadrilateral this preserves total force and CoP exactly;
outside it (load on the toe tip or heel edge, beyond the pads) the CoP reported is the
nearest one the pads can express, while the total is kept.

What the sole wrench from the FSRs measures: force z and torques x/y about the sole
origin. What it does not: tangential (friction) forces and torque about z (zero in
the message), side contacts (e.g. foot against foot), and any load carried outside
the sole plane.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import mujoco
import numpy as np

#: Contact points farther than this above the sole plane (m) do not load the pads.
SOLE_TOLERANCE = 0.003
#: (p x f)_i = S[j, k] - S[k, j] with S = sum p f^T, (i, j, k) cyclic; flat indices of S.
_CROSS_PLUS, _CROSS_MINUS = [5, 6, 1], [7, 2, 3]
#: Weight of the total-force row over the moment rows when the CoP lies beyond the pads.
_TOTAL_WEIGHT = 1e3


def sole_contacts(model: mujoco.MjModel, data: mujoco.MjData,
                  feet: Sequence[tuple[int, int]]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Contacts acting on each foot of ``feet`` ((foot geom, sole site) pairs): points and
    forces in that sole's site frame.

    Returns:
        per foot: (points (k, 3) in m, forces (k, 3) in N on the foot), in the sole frame.
    """
    contacts = data.contact
    g1, g2 = contacts.geom1, contacts.geom2
    touching = [(g1 == geom) | (g2 == geom) for geom, _ in feet]
    mine = np.nonzero(np.logical_or.reduce(touching))[0]
    wrenches = np.empty((len(mine), 6))
    for k, i in enumerate(mine.tolist()):
        mujoco.mj_contactForce(model, data, i, wrenches[k])
    # The contact frame's rows are world axes; the force acts from geom1 onto geom2.
    world = (wrenches[:, None, :3] @ contacts.frame[mine].reshape(-1, 3, 3))[:, 0]
    pos, first = contacts.pos[mine], g1[mine]
    out = []
    for (geom, site), on_foot in zip(feet, touching, strict=True):
        sel = on_foot[mine]
        forces = world[sel]
        forces[first[sel] == geom] *= -1.0
        rot = data.site_xmat[site].reshape(3, 3)
        out.append(((pos[sel] - data.site_xpos[site]) @ rot, forces @ rot))
    return out


def contact_wrench(points: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Full contact wrench (6,) ``[f, tau about the origin]`` of point forces (ground truth)."""
    out = np.zeros(6)
    if len(points) == 0:
        return out
    out[:3] = forces.sum(axis=0)
    # sum of points x forces from the sum of their outer products (np.cross is slow)
    s = (points.T @ forces).ravel()
    out[3:] = s[_CROSS_PLUS] - s[_CROSS_MINUS]
    return out


class FsrArray:
    """The four pressure pads of one foot.

    Args:
        positions: (4, 2) pad positions in the sole frame (m), FL, FR, RL, RR.
    """

    def __init__(self, positions: np.ndarray):
        self.positions = np.asarray(positions, dtype=float)[:, :2]
        self._A = np.vstack([np.ones(4), self.positions.T])
        # Pad forces -> sole wrench [0, 0, f_z, tau_x, tau_y, 0].
        self._to_wrench = np.zeros((4, 6))
        self._to_wrench[:, 2] = 1.0
        self._to_wrench[:, 3] = self.positions[:, 1]
        self._to_wrench[:, 4] = -self.positions[:, 0]
        self._pinv = np.linalg.pinv(self._A)
        triples = [list(s) for s in itertools.combinations(range(4), 3)]
        self._triple_pads = np.array(triples)
        self._triple_inv = np.array([np.linalg.inv(self._A[:, s]) for s in triples])
        # Beyond the pads: the total-force row weighted first, then the moment rows in
        # least squares; the weighted pseudo-inverses of the constant pad matrices.
        weight = np.diag([_TOTAL_WEIGHT, 1.0, 1.0])
        self._subsets = [[list(s) for s in itertools.combinations(range(4), k)]
                         for k in (2, 1)]
        #: per subset size: (m, k, 3) weighted pseudo-inverses, (m, 2, k) moment rows
        self._subset_solve = [np.array([np.linalg.pinv(weight @ self._A[:, s]) @ weight
                                        for s in group]) for group in self._subsets]
        self._subset_moments = [np.array([self._A[1:, s] for s in group])
                                for group in self._subsets]

    def forces(self, points: np.ndarray, contact_forces: np.ndarray) -> np.ndarray:
        """Pad forces (4,) in N from contacts (sole frame) as the module docstring says."""
        if len(points) == 0:
            return np.zeros(4)
        on_sole = points[:, 2] < SOLE_TOLERANCE
        fn = np.maximum(contact_forces[on_sole, 2], 0.0)
        # [total, first moments about y and x]: (1, x, y) of each point weighted by fn.
        moments = points[on_sole]
        moments[:, 2] = 1.0
        b = (fn @ moments)[[2, 0, 1]]
        if b[0] <= 0.0:
            return np.zeros(4)
        f = self._pinv @ b
        if f.min() >= 0.0:
            return f
        # The best of the four pad triples: the smallest norm among those that do not pull
        # (the first of equal ones).
        sols = self._triple_inv @ b
        feasible = sols.min(axis=1) >= 0.0
        if not feasible.any():
            return self._outside(b)
        norms = np.where(feasible, np.einsum("ij,ij->i", sols, sols), np.inf)
        best = int(np.argmin(norms))
        f = np.zeros(4)
        f[self._triple_pads[best]] = sols[best]
        return f

    def _outside(self, b: np.ndarray) -> np.ndarray:
        # CoP beyond the pads: exact total, CoP as close as pairs or one pad can get. In
        # order (pairs, then single pads), a subset replaces the best so far only when its
        # error is smaller by more than 1e-12.
        subsets, sols, errors = [], [], []
        for group, solve, moments in zip(self._subsets, self._subset_solve,
                                         self._subset_moments, strict=True):
            sol = solve @ b
            residual = np.einsum("mik,mk->mi", moments, sol) - b[1:]
            subsets += group
            sols += list(sol)
            errors += np.where(sol.min(axis=1) < 0.0, np.inf,
                               np.linalg.norm(residual, axis=1)).tolist()
        best, best_err = None, np.inf
        for i, err in enumerate(errors):
            if err < best_err - 1e-12:
                best, best_err = i, err
        # A single pad carries the (positive) total exactly: some subset always fits.
        assert best is not None
        f = np.zeros(4)
        f[subsets[best]] = sols[best]
        return f

    def sole_wrench(self, pad_forces: np.ndarray) -> np.ndarray:
        """Sole-frame wrench (6,) ``[0, 0, f_z, tau_x, tau_y, 0]`` about the sole origin."""
        return pad_forces @ self._to_wrench
