"""The eliminated QP's stages 0 … N-1 as HPIPM batches: a part per set of stages, merged.

:class:`~nao_locomotion.mpc.eliminated_qp.EliminatedQp` reduces stages in batches of one
equality pattern. A :class:`StageReduction` holds what that yields for some of the stages:
HPIPM's field batches, the per-stage sizes, the maps back to δu and the row labels. The
real-time iteration (:mod:`~nao_locomotion.mpc.preparation`) reduces stages 1 … N-1 before
the estimate arrives and only the stages it changes (node 0 at least) after it: the two
parts, on disjoint stages, merge into the QP of the whole horizon.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DIM_NAMES = ("nx", "nu", "nbx", "nbu", "ng")


@dataclass
class StageReduction:
    """Reduced stages of a horizon of N stages (N+1 nodes).

    Attributes:
        stages: (N+1,) which stages this part holds.
        data: HPIPM field name -> list of ``(stage indices, values)`` batches.
        dims: ``nx`` … ``ng`` -> (N+1,) int32 sizes (zero on the stages not held).
        maps: ``(stage indices, M, T, t)`` batches with δu = M δx + T v + t.
        g_labels / bu_labels: per stage (N+1), labels of its general rows and input bounds.
        row_batches: ``(stage indices, C or None, D, lg, ug, labels)`` of the general rows,
            for the failure report.
    """

    stages: np.ndarray
    data: dict = field(default_factory=dict)
    dims: dict = field(default_factory=dict)
    maps: list = field(default_factory=list)
    g_labels: list = field(default_factory=list)
    bu_labels: list = field(default_factory=list)
    row_batches: list = field(default_factory=list)

    @classmethod
    def empty(cls, horizon: int, stages: np.ndarray) -> StageReduction:
        none = np.zeros(0, np.int64)
        return cls(np.asarray(stages, bool).copy(),
                   dims={d: np.zeros(horizon + 1, dtype=np.int32) for d in DIM_NAMES},
                   g_labels=[none] * (horizon + 1), bu_labels=[none] * (horizon + 1))

    def add(self, name: str, stages: np.ndarray, values: np.ndarray) -> None:
        self.data.setdefault(name, []).append((stages, values))

    def without(self, drop: np.ndarray) -> StageReduction:
        """This part less the stages ``drop`` (N+1,) marks (batches keep their order)."""
        if not np.any(self.stages & drop):
            return self
        keep = self.stages & ~drop
        out = StageReduction.empty(len(keep) - 1, keep)

        def kept(batches):
            for stages, *values in batches:
                mask = keep[stages]
                if mask.all():
                    yield (stages, *values)
                elif mask.any():
                    # Per-stage values lead with the stage axis; row labels are 1-D.
                    yield (stages[mask], *(v if v is None or np.ndim(v) < 2 else v[mask]
                                           for v in values))

        out.data = {name: [(s, v) for s, v in kept(batches)]
                    for name, batches in self.data.items()}
        out.maps = list(kept(self.maps))
        out.row_batches = list(kept(self.row_batches))
        for name, sizes in self.dims.items():
            out.dims[name] = np.where(keep, sizes, 0).astype(np.int32)
        out.g_labels = [g if keep[k] else out.g_labels[k] for k, g in enumerate(self.g_labels)]
        out.bu_labels = [b if keep[k] else out.bu_labels[k]
                         for k, b in enumerate(self.bu_labels)]
        return out

    def merged(self, other: StageReduction) -> StageReduction:
        """One part of both (their stages must not overlap)."""
        if np.any(self.stages & other.stages):
            raise ValueError("stage reductions overlap")
        out = StageReduction.empty(len(self.stages) - 1, self.stages | other.stages)
        for part in (self, other):
            for name, batches in part.data.items():
                out.data.setdefault(name, []).extend(batches)
            out.maps.extend(part.maps)
            out.row_batches.extend(part.row_batches)
        for name in DIM_NAMES:
            out.dims[name] = (self.dims[name] + other.dims[name]).astype(np.int32)
        out.g_labels = [g if self.stages[k] else o for k, (g, o) in
                        enumerate(zip(self.g_labels, other.g_labels, strict=True))]
        out.bu_labels = [b if self.stages[k] else o for k, (b, o) in
                         enumerate(zip(self.bu_labels, other.bu_labels, strict=True))]
        return out
