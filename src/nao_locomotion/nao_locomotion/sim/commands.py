"""Low-level commands of the simulated NAO: a joint plan on its own timeline, sole wrenches.

A :class:`JointPlan` holds what ``/mpc/joint_trajectory`` carries: a stamp ``t0``
(s, sim time of the state it was computed from) and points at ``t0 + time_from_start``
with positions (rad), velocities (rad/s) and optional accelerations (rad/s²) of some
of the 25 motor joints. :meth:`JointPlan.evaluate` samples it at any time ``t``:
positions and velocities linearly interpolated between the two points around ``t``
(the plan's own timeline; never re-anchored to a measurement), accelerations from the
plan or, if it has none, the velocity slope of that interval. Before the first point
the first point holds, after the last the last position holds with zero velocity.

Validation turns bad input into :class:`CommandError` (refused) or clamps values to
the URDF limits, returning the reasons so the caller can log them.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from nao_locomotion.model.nao_description import MIMIC_JOINTS, MOTOR_JOINTS, SOLE_FRAMES

#: Largest plan accepted (points); an MPC horizon is tens of nodes.
MAX_POINTS = 2000


class CommandError(ValueError):
    """A command was refused (the message says why)."""


@dataclass(frozen=True)
class PlanSample:
    """A plan evaluated at one time: (25,) arrays in MOTOR_JOINTS order."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


@dataclass
class JointPlan:
    """Planned motor-joint trajectory (see the module docstring).

    Attributes:
        t0: plan start (s, sim time).
        times: (n,) point times relative to ``t0`` (s), strictly increasing.
        q, v, a: (n, 25) in MOTOR_JOINTS order; joints the plan leaves out carry the
            ``default`` posture with zero velocity and acceleration.
        has_accel: whether ``a`` came from the plan (else from velocity differences).
    """

    t0: float
    times: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    has_accel: bool = False
    warnings: list[str] = field(default_factory=list)

    def __post_init__(self):
        self._times: list[float] = np.asarray(self.times, dtype=float).tolist()
        self._qv = np.stack([self.q, self.v], axis=1)  # (n, 2, 25): both in one operation

    @property
    def start(self) -> float:
        """When the plan takes over (s, sim time): its first point. A controller that
        planned over a latency starts its plan that long after the state it answers."""
        return self.t0 + float(self.times[0])

    @property
    def end_time(self) -> float:
        return self.t0 + float(self.times[-1])

    def evaluate(self, t: float) -> PlanSample:
        """Plan at sim time ``t`` (s)."""
        s = t - self.t0
        times = self.times
        if s <= times[0]:
            return PlanSample(self.q[0].copy(), self.v[0].copy(),
                              self.a[0].copy() if len(times) > 1 else np.zeros(len(MOTOR_JOINTS)))
        if s >= times[-1]:
            n = len(MOTOR_JOINTS)
            return PlanSample(self.q[-1].copy(), np.zeros(n), np.zeros(n))
        k = int(np.searchsorted(times, s, side="right")) - 1
        w = (s - times[k]) / (times[k + 1] - times[k])
        q = (1.0 - w) * self.q[k] + w * self.q[k + 1]
        v = (1.0 - w) * self.v[k] + w * self.v[k + 1]
        a = (1.0 - w) * self.a[k] + w * self.a[k + 1] if self.has_accel else self.a[k]
        return PlanSample(q, v, a)

    def evaluate_into(self, t: float, qv: np.ndarray) -> np.ndarray:
        """:meth:`evaluate`'s positions and velocities at ``t`` written into the rows of
        ``qv`` (2, 25), which it returns (the same numbers, without allocating)."""
        s = t - self.t0
        times = self._times  # Python floats: the same arithmetic, without numpy scalars
        if s <= times[0]:
            qv[:] = self._qv[0]
        elif s >= times[-1]:
            qv[0] = self.q[-1]
            qv[1] = 0.0
        else:
            k = bisect.bisect_right(times, s) - 1
            w = (s - times[k]) / (times[k + 1] - times[k])
            np.multiply(1.0 - w, self._qv[k], out=qv)
            qv += w * self._qv[k + 1]
        return qv


def joint_plan(t0: float, joint_names: Sequence[str], times: Sequence[float],
               positions: Sequence[Sequence[float]], velocities: Sequence[Sequence[float]],
               accelerations: Sequence[Sequence[float]], default: np.ndarray,
               lower: np.ndarray, upper: np.ndarray, vmax: np.ndarray) -> JointPlan:
    """A validated :class:`JointPlan` from message-like fields.

    ``default``, ``lower``, ``upper``, ``vmax``: (25,) in MOTOR_JOINTS order (rad, rad/s).
    Positions outside the joint limits and velocities beyond the velocity limits are
    clamped (reasons in ``plan.warnings``). Empty velocities mean zero.

    Raises:
        CommandError: unknown or repeated joints, no points, non-increasing or
            non-finite times, wrong lengths, NaN/inf values.
    """
    if not math.isfinite(t0):
        raise CommandError(f"plan stamp {t0!r} is not finite")
    names = list(joint_names)
    unknown = [n for n in names if n not in MOTOR_JOINTS and n not in MIMIC_JOINTS]
    if unknown:
        raise CommandError(f"unknown joints {unknown}")
    if len(set(names)) != len(names):
        raise CommandError("repeated joint names")
    n_pts = len(times)
    if n_pts == 0 or n_pts > MAX_POINTS:
        raise CommandError(f"plan has {n_pts} points (1..{MAX_POINTS} accepted)")
    t = np.asarray(times, dtype=float)
    if not np.all(np.isfinite(t)) or t[0] < 0.0 or np.any(np.diff(t) <= 0.0):
        raise CommandError("time_from_start must be finite, >= 0 and strictly increasing")

    def matrix(rows, what: str) -> np.ndarray | None:
        if not any(len(r) for r in rows):
            return None
        arr = np.array([list(r) for r in rows], dtype=float) if all(
            len(r) == len(names) for r in rows) else None
        if arr is None:
            raise CommandError(f"every point needs {len(names)} {what}")
        if not np.all(np.isfinite(arr)):
            raise CommandError(f"{what} contain NaN or inf")
        return arr

    pos = matrix(positions, "positions")
    if pos is None:
        raise CommandError("plan has no positions")
    vel = matrix(velocities, "velocities")
    acc = matrix(accelerations, "accelerations")

    # Motor columns: LHipYawPitch wins over its mimic if both are given.
    columns = {}
    for col, name in enumerate(names):
        motor = MIMIC_JOINTS.get(name, name)
        if motor not in columns or name == motor:
            columns[motor] = col
    idx = {n: i for i, n in enumerate(MOTOR_JOINTS)}
    q = np.tile(default, (n_pts, 1))
    v = np.zeros((n_pts, len(MOTOR_JOINTS)))
    a = np.zeros_like(v)
    for motor, col in columns.items():
        q[:, idx[motor]] = pos[:, col]
        if vel is not None:
            v[:, idx[motor]] = vel[:, col]
        if acc is not None:
            a[:, idx[motor]] = acc[:, col]

    warnings = []
    clamped = np.clip(q, lower, upper)
    if np.any(clamped != q):
        bad = sorted({MOTOR_JOINTS[j] for j in np.nonzero(clamped != q)[1]})
        warnings.append(f"positions clamped to joint limits: {bad}")
    vclamped = np.clip(v, -vmax, vmax)
    if np.any(vclamped != v):
        bad = sorted({MOTOR_JOINTS[j] for j in np.nonzero(vclamped != v)[1]})
        warnings.append(f"velocities clamped to limits: {bad}")
    if acc is None and n_pts > 1:
        a[:-1] = np.diff(vclamped, axis=0) / np.diff(t)[:, None]
    return JointPlan(t0=t0, times=t, q=clamped, v=vclamped, a=a,
                     has_accel=acc is not None, warnings=warnings)


@dataclass(frozen=True)
class SoleWrenchCommand:
    """Commanded contact wrench on the robot at one sole.

    Attributes:
        sole: "l_sole" or "r_sole".
        stamp: control tick it answers (s, sim time).
        wrench: (6,) ``[force (N), torque (N·m) about the sole origin]``, sole frame.
    """

    sole: str
    stamp: float
    wrench: np.ndarray


def sole_wrench_command(sole: str, frame_id: str, stamp: float, wrench: Sequence[float],
                        max_force: float) -> tuple[SoleWrenchCommand, list[str]]:
    """A validated sole wrench; forces beyond ``max_force`` (N) are scaled down.

    Raises:
        CommandError: wrong frame, NaN/inf.
    """
    if sole not in SOLE_FRAMES:
        raise CommandError(f"unknown sole {sole!r}")
    if frame_id != sole:
        raise CommandError(f"wrench for {sole} must be in frame {sole!r}, got {frame_id!r}")
    w = np.asarray(wrench, dtype=float)
    if w.shape != (6,) or not np.all(np.isfinite(w)) or not math.isfinite(stamp):
        raise CommandError("wrench contains NaN or inf")
    warnings = []
    norm = float(np.linalg.norm(w[:3]))
    if norm > max_force:
        w = w * (max_force / norm)
        warnings.append(f"{sole} force {norm:.1f} N scaled to {max_force:.1f} N")
    return SoleWrenchCommand(sole, stamp, w), warnings
