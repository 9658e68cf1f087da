"""Exact L1 slacks of the eliminated QP: which rows are soft, HPIPM's fields, the report.

Measured states can make the seed's QP infeasible: walking at 0.3 m/s on estimated states,
the joint velocities that keep a stance sole still from the measured momentum exceeded the
joint velocity limits at node 0 in 1–4 % of the ticks (HPIPM then stops at its minimum
step). The rows a measured state can violate get slacks s ≥ 0 at a cost ρ s (ρ per SI unit
of the row):

* the sole-velocity rows of stage 0 (stance: zero; swing: the height reference v_z + K (z −
  z_ref) = v_z^ref and ω_x = ω_y = 0), kept as rows rather than eliminated;
* sole-velocity combinations the joints cannot reach (rank loss), at every stage;
* joint velocity limits on eliminated inputs, and joint position limits, at every stage.

ρ above the constraint's multiplier makes the penalty exact: the slacks are zero, and the
seed's constraints hold, whenever the hard QP is feasible. Labels name the rows: kind
(:data:`KINDS`) and index (sole row 0–11 = left then right [v_x, v_y, v_z, ω_x, ω_y, ω_z]
or joint index).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CONTACT, JOINT_VELOCITY, UNREACHABLE, JOINT_POSITION = range(4)
KINDS = ("sole_velocity", "joint_velocity", "sole_velocity_unreachable", "joint_position")
SLACK_ACTIVE = 1e-5  #: a slack above this (SI unit of its row) counts as active
_COMPONENTS = ("vx", "vy", "vz", "wx", "wy", "wz")


def labels(kind: int, index) -> np.ndarray:
    """Integer labels of rows of one kind (kind * 1000 + index)."""
    return kind * 1000 + np.asarray(index, dtype=np.int64)


def row_kind(label: int, stance=None) -> str:
    """The kind of a labelled row: ``stance_velocity`` / ``swing_height`` /
    ``swing_orientation`` for a sole row of a stance / swinging sole (``stance``: the
    stage's (2,) contact flags; None: ``sole_velocity``), else a :data:`KINDS` entry."""
    kind, index = divmod(int(label), 1000)
    if kind != CONTACT or stance is None:
        return KINDS[kind]
    if stance[index // 6] > 0.5:
        return "stance_velocity"
    return "swing_height" if index % 6 == 2 else "swing_orientation"


def label_name(label: int, joint_names, stance=None, soles=("l_sole", "r_sole")) -> str:
    """A readable name of a row label, e.g. ``joint_velocity LKneePitch``."""
    kind, index = divmod(int(label), 1000)
    if kind in (JOINT_VELOCITY, JOINT_POSITION):
        what = joint_names[index] if index < len(joint_names) else str(index)
    elif kind == CONTACT:
        what = f"{soles[index // 6]} {_COMPONENTS[index % 6]}"
    else:
        what = str(index)
    return f"{row_kind(label, stance)} {what}"


@dataclass(frozen=True)
class SlackPenalties:
    """L1 weights ρ of the slacks (cost per SI unit of violation).

    Ordered so that an infeasible node 0 gives up the swing sole's height first, then joint
    speed limits, and a stance sole's stillness and the joint angle limits last (1 rad/s
    of joint speed moves a sole by ≈ 0.2 m/s): plans that drag a stance sole made walking
    at 0.3 m/s fall, and a joint angle weighted below a stance sole was planned 0.13 rad
    past its limit.

    Attributes:
        stance_velocity: per m/s (and rad/s) of a stance sole's velocity row.
        swing_velocity: per m/s (rad/s) of a swing sole's height / orientation row.
        joint_velocity: per rad/s beyond a joint velocity limit.
        joint_position: per rad beyond a joint position limit.
        quadratic: ½ Z s² added to every slack's cost, Z = this times the slack's ρ (1/SI
            unit; keeps the interior-point steps well scaled, the penalty stays exact).
        stages: rows and input bounds of stages 0 … stages − 1 and joint position bounds
            of nodes 1 … stages are soft, the rest hard.
    """

    stance_velocity: float
    swing_velocity: float
    joint_velocity: float
    joint_position: float
    quadratic: float = 1.0
    stages: int = 1 << 30

    def of(self, row_labels: np.ndarray, stance=None) -> np.ndarray:
        """ρ of each labelled row; ``stance`` (2,) the stage's contact flags."""
        row_labels = np.asarray(row_labels)
        kind, index = np.divmod(row_labels, 1000)
        rho = np.array([self.stance_velocity, self.joint_velocity, self.stance_velocity,
                        self.joint_position])[kind]
        if stance is not None:
            swing = (kind == CONTACT) & (np.asarray(stance)[np.minimum(index // 6, 1)] < 0.5)
            rho = np.where(swing, self.swing_velocity, rho)
        return rho


def soft_fields(penalties: SlackPenalties, dims: dict, g_labels: list, bx_labels: list,
                bu_labels: list, data: dict, contact=None) -> np.ndarray:
    """Make the rows and bounds of the first ``penalties.stages`` stages soft: HPIPM's
    ``ns`` and slack fields, in place.

    ``g_labels[k]`` / ``bx_labels[k]``: labels of stage k's rows and state bounds (all
    soft); ``bu_labels[k]``: of its input bounds, −1 for the hard ones; ``contact``
    (N+1, 2): the schedule's flags (swing rows get ``swing_velocity``).
    Returns the slack labels (N+1, max ns), −1 where a stage has fewer slacks.
    """
    n = len(g_labels)
    none = np.zeros(0, np.int64)
    g_labels = [g if k < penalties.stages else none for k, g in enumerate(g_labels)]
    bx_labels = [b if k <= penalties.stages else none for k, b in enumerate(bx_labels)]
    bu_soft = [np.flatnonzero(b >= 0) if k < penalties.stages else none
               for k, b in enumerate(bu_labels)]
    ns = np.array([len(g) + len(b) + len(u)
                   for g, b, u in zip(g_labels, bx_labels, bu_soft, strict=True)])
    dims["ns"] = ns.astype(np.int32)
    table = np.full((n, max(1, int(ns.max()))), -1, dtype=np.int64)
    for k in range(n):
        if not ns[k]:
            continue
        nbu, nbx, ng = dims["nbu"][k], dims["nbx"][k], dims["ng"][k]
        nsu, nsx, nsg = len(bu_soft[k]), len(bx_labels[k]), len(g_labels[k])
        rev = np.full(nbu + nbx + ng, -1, dtype=np.int32)
        rev[bu_soft[k]] = np.arange(nsu)
        rev[nbu:nbu + nsx] = nsu + np.arange(nsx)  # a stage's state bounds: all or none
        rev[nbu + nbx:nbu + nbx + nsg] = nsu + nsx + np.arange(nsg)
        stage_labels = np.r_[bu_labels[k][bu_soft[k]], bx_labels[k], g_labels[k]]
        table[k, :ns[k]] = stage_labels
        rho = penalties.of(stage_labels, None if contact is None else contact[k])
        z = penalties.quadratic * rho
        stage = np.array([k])
        for name, value in (("Zl", z), ("Zu", z), ("zl", rho), ("zu", rho), ("idxs_rev", rev)):
            data.setdefault(name, []).append((stage, value[None]))
    return table


def slack_report(table: np.ndarray, SL: np.ndarray, SU: np.ndarray):
    """(largest slack, ((stage, label, value), …) of the active ones, largest first)."""
    if table.size == 0:
        return 0.0, ()
    width = table.shape[1]
    s = np.maximum(SL[:, :width], SU[:, :width])
    s = np.where(table >= 0, s, 0.0)
    active = np.argwhere(s > SLACK_ACTIVE)
    rows = sorted(((int(k), int(table[k, i]), float(s[k, i])) for k, i in active),
                  key=lambda r: -r[2])
    return float(s.max(initial=0.0)), tuple(rows)
