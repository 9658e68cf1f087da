"""Walking figures from a run's :class:`TickRecord` list, measured on ground truth.

All speeds are in the heading frame of the true torso yaw at each tick (vx forward, vy
left, m/s), turning rates from the unwrapped true yaw (rad/s). "Steady" figures use the
records inside a time window (s, sim time). A sole is "loaded" when its true normal
force exceeds ``LOADED_FORCE``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from nao_locomotion.loop.stack_loop import TickRecord
from nao_locomotion.model import LEG_JOINTS, MOTOR_JOINTS
from nao_locomotion.mpc.soft_constraints import SLACK_ACTIVE

LOADED_FORCE = 5.0  #: N
JOINT_SPEED_LIMIT = 6.4  #: NAO's fastest leg motor (rad/s); roll joints are limited to 4.16
STANDING_SPEED = 0.05  #: torso speed below which the robot counts as still (m/s)
STANDING_HOLD = 0.5  #: how long it must stay still to count as standing (s)
_LEG = [MOTOR_JOINTS.index(n) for n in LEG_JOINTS if n in MOTOR_JOINTS]


def _heading_velocity(records: Sequence[TickRecord]) -> np.ndarray:
    """(n, 2) true torso velocity in the heading frame (m/s)."""
    yaw = np.array([r.true_yaw for r in records])
    v = np.array([r.true_velocity_world[:2] for r in records])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]], axis=1)


def _yaw(quat_xyzw: np.ndarray) -> float:
    x, y, z, w = quat_xyzw
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def _angle_between(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) between rows of two (n, 4) unit quaternion arrays."""
    dot = np.abs(np.sum(q1 * q2, axis=1)) / (np.linalg.norm(q1, axis=1)
                                              * np.linalg.norm(q2, axis=1))
    return 2.0 * np.arccos(np.clip(dot, -1.0, 1.0))


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) index ranges where ``mask`` is True."""
    edges = np.diff(np.r_[0, mask.astype(int), 0])
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def stance_slip(records: Sequence[TickRecord]) -> dict[str, float]:
    """Horizontal travel of loaded soles (mm): largest and mean over stance intervals.

    A stance interval: the schedule says stance and the sole carries load (a sole the
    plan already lifts may still drag, which is not slip). Per interval, the largest
    distance of the sole origin from where it was at the interval's second tick (the
    first may still be the impact).
    """
    soles = np.array([r.true_sole_position for r in records])
    loaded = np.array([r.true_sole_force_z for r in records]) > LOADED_FORCE
    loaded &= np.array([r.schedule_contact for r in records]) > 0.5
    slips = []
    for foot in range(2):
        for start, end in _runs(loaded[:, foot]):
            if end - start < 3:
                continue
            xy = soles[start + 1:end, foot, :2]
            slips.append(float(np.max(np.linalg.norm(xy - xy[0], axis=1))))
    if not slips:
        return {"slip_max_mm": float("nan"), "slip_mean_mm": float("nan"), "stances": 0}
    return {"slip_max_mm": 1e3 * max(slips), "slip_mean_mm": 1e3 * float(np.mean(slips)),
            "stances": len(slips)}


def stance_width(records: Sequence[TickRecord]) -> dict[str, float]:
    """Lateral sole separation in the heading frame while both soles are loaded (m)."""
    loaded = np.array([r.true_sole_force_z for r in records]) > LOADED_FORCE
    both = loaded.all(axis=1)
    if not both.any():
        return {"width_mean_m": float("nan"), "width_min_m": float("nan")}
    d = np.array([r.true_sole_position[0, :2] - r.true_sole_position[1, :2] for r in records])
    yaw = np.array([r.true_yaw for r in records])
    lateral = -np.sin(yaw) * d[:, 0] + np.cos(yaw) * d[:, 1]
    return {"width_mean_m": float(np.mean(lateral[both])),
            "width_min_m": float(np.min(lateral[both]))}


def soles_touching(records: Sequence[TickRecord]) -> dict[str, int]:
    """Ticks in which the feet touched each other (MuJoCo contacts between their boxes,
    read at the sensor samples)."""
    return {"soles_touching_ticks": int(sum(r.soles_touching for r in records))}


def estimator_error(records: Sequence[TickRecord]) -> dict[str, float]:
    """Estimate vs ground truth: velocity RMSE (m/s), orientation error (deg), drift.

    Drift is the change of the horizontal position error over the records (m) and as a
    fraction of the true horizontal path length; yaw drift the estimated minus the true
    heading at the end and its largest magnitude (deg).
    """
    v_err = np.array([r.estimated_velocity_world - r.true_velocity_world for r in records])
    angle = _angle_between(np.array([r.estimated_orientation for r in records]),
                           np.array([r.true_orientation for r in records]))
    p_err = np.array([r.estimated_position - r.true_position for r in records])
    true_xy = np.array([r.true_position[:2] for r in records])
    path = float(np.sum(np.linalg.norm(np.diff(true_xy, axis=0), axis=1)))
    drift = float(np.linalg.norm(p_err[-1, :2] - p_err[0, :2]))
    yaw_err = np.angle(np.exp(1j * (np.array([_yaw(r.estimated_orientation) for r in records])
                                    - np.array([r.true_yaw for r in records]))))
    return {"vel_rmse": float(np.sqrt(np.mean(np.sum(v_err**2, axis=1)))),
            "vel_rmse_xy": float(np.sqrt(np.mean(np.sum(v_err[:, :2]**2, axis=1)))),
            "orient_err_mean_deg": float(np.degrees(np.mean(angle))),
            "orient_err_max_deg": float(np.degrees(np.max(angle))),
            "drift_m": drift, "path_m": path,
            "drift_fraction": drift / path if path > 0.05 else float("nan"),
            "height_err_m": float(p_err[-1, 2]),
            "yaw_drift_deg": float(np.degrees(yaw_err[-1])),
            "yaw_err_max_deg": float(np.degrees(np.abs(yaw_err).max()))}


def stop_time(records: Sequence[TickRecord], t_stop: float) -> float:
    """Time from ``t_stop`` (s) until standing: scheduler standing and torso still.

    Still means a true horizontal torso speed below ``STANDING_SPEED`` for
    ``STANDING_HOLD`` s (or to the end of the run). NaN when never reached.
    """
    t = np.array([r.t for r in records])
    speed = np.linalg.norm(np.array([r.true_velocity_world[:2] for r in records]), axis=1)
    standing = np.array([r.gait_mode == "standing" for r in records])
    still = standing & (speed < STANDING_SPEED)
    for i in np.flatnonzero(still & (t >= t_stop)):
        window = (t >= t[i]) & (t <= t[i] + STANDING_HOLD)
        if still[window].all() and t[-1] >= t[i] + min(STANDING_HOLD, 0.2):
            return float(t[i] - t_stop)
    return float("nan")


def push_excursion(records: Sequence[TickRecord], t_push: float) -> float:
    """Largest horizontal torso deviation (mm) after ``t_push`` (s) from the path the
    torso would have kept at its velocity just before the push."""
    t = np.array([r.t for r in records])
    xy = np.array([r.true_position[:2] for r in records])
    before = np.flatnonzero(t < t_push)
    if before.size == 0 or t[-1] <= t_push:
        return float("nan")
    i = before[-1]
    v = records[i].true_velocity_world[:2]
    after = t > t_push
    path = xy[i] + np.outer(t[after] - t[i], v)
    return 1e3 * float(np.max(np.linalg.norm(xy[after] - path, axis=1)))


def steady_filtered_command(records: Sequence[TickRecord], window: tuple[float, float]
                            ) -> tuple[float, float, float] | None:
    """The command filter's output over ``window`` (s) when it holds still there (within
    1e-6 m/s or rad/s), else None."""
    commands = np.array([r.command for r in records if window[0] <= r.t <= window[1]])
    if len(commands) == 0 or np.ptp(commands, axis=0).max() > 1e-6:
        return None
    return tuple(float(c) for c in commands[-1])  # type: ignore[return-value]


def walking_figures(records: Sequence[TickRecord], window: tuple[float, float],
                    command: tuple[float, float, float] | None) -> dict[str, float]:
    """Mean heading-frame speed and turning rate over ``window`` vs ``command``."""
    t = np.array([r.t for r in records])
    sel = (t >= window[0]) & (t <= window[1])
    if sel.sum() < 2:
        return {}
    v = _heading_velocity(records)[sel]
    yaw = np.unwrap(np.array([r.true_yaw for r in records]))[sel]
    ts = t[sel]
    out = {"vx_mean": float(v[:, 0].mean()), "vy_mean": float(v[:, 1].mean()),
           "wz_mean": float((yaw[-1] - yaw[0]) / (ts[-1] - ts[0]))}
    if command is not None:
        for key, value in zip(("vx", "vy", "wz"), command, strict=True):
            if abs(value) > 1e-6:
                out[f"{key}_ratio"] = out[f"{key}_mean"] / value
    return out


def mpc_figures(records: Sequence[TickRecord]) -> dict:
    """How the MPC answered: failed ticks (per 10,000 and by cause), slacks, violation.

    ``mpc_failure_causes``: {cause: ticks} (:mod:`nao_locomotion.mpc.failure`);
    ``accepted_iterates``: plans from an unconverged QP within its acceptance tolerance;
    ``slack_ticks``: fresh plans with a slack above ``SLACK_ACTIVE`` (the seed's
    constraints relaxed), ``slack_max`` its largest value (m/s, rad/s or rad);
    ``violation_*``: constraint violation of the fresh plans (SI units of each row);
    ``qp_iterations_*``: interior-point iterations per tick.
    """
    ok = np.array([r.mpc_ok for r in records])
    causes: dict[str, int] = {}
    for r in records:
        if not r.mpc_ok:
            key = r.mpc_cause or "unknown"
            causes[key] = causes.get(key, 0) + 1
    slack = np.array([r.mpc_slack for r in records])[ok]
    violation = np.array([r.mpc_violation for r in records])[ok]
    iterations = np.array([r.qp_iterations for r in records])
    fresh = violation.size > 0
    return {"ticks": len(records),
            "failures_per_10k": 1e4 * float(np.mean(~ok)),
            "mpc_failure_causes": dict(sorted(causes.items())),
            "accepted_iterates": int(sum(r.mpc_status.startswith("ok:") for r in records)),
            "slack_ticks": int(np.sum(slack > SLACK_ACTIVE)),
            "slack_max": float(slack.max()) if fresh else float("nan"),
            "violation_p99": float(np.nanpercentile(violation, 99)) if fresh else float("nan"),
            "violation_max": float(np.nanmax(violation)) if fresh else float("nan"),
            "qp_iterations_median": float(np.median(iterations)),
            "qp_iterations_p95": float(np.percentile(iterations, 95)),
            "qp_iterations_max": int(iterations.max())}


def run_figures(records: Sequence[TickRecord]) -> dict[str, float | None]:
    """Fall time (None: did not fall), joint speeds and MPC status over the whole run."""
    peak = np.array([r.joint_speed_peak[_LEG] for r in records]).max(axis=1)
    solve = np.array([r.solve_time for r in records])
    known = bool(np.isfinite(solve).any())
    fall = next((r.t for r in records if r.fallen), None)
    return {"fell": fall is not None, "fall_time": fall, "t_end": records[-1].t,
            "joint_speed_p99": float(np.percentile(peak, 99)),
            "joint_speed_max": float(peak.max()),
            "ticks_over_6_4": float(np.mean(peak > JOINT_SPEED_LIMIT)),
            "solve_ms_median": 1e3 * float(np.nanmedian(solve)) if known else float("nan"),
            "solve_ms_p95": 1e3 * float(np.nanpercentile(solve, 95)) if known else float("nan"),
            "mpc_failures": int(sum(not r.mpc_ok for r in records)), **mpc_figures(records)}
