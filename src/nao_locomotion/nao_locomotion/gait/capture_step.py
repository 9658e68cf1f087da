"""When to take a recovery step, and with which sole: the instantaneous capture point.

The capture point of the linear inverted pendulum, ξ = c + ċ/ω with ω = √(g/z_c) (c, ċ
the CoM's horizontal position and velocity, z_c its height above the floor), is where
the centre of pressure would have to be for the CoM to come to rest over it. Ankles and
hips can move the centre of pressure anywhere in the support polygon (the convex hull
of the stance soles' corners) and, through the trunk's angular momentum, a little
beyond; when ξ lies farther than a margin outside that polygon (the gait's
``capture_margin``), standing still cannot hold the robot and a step must move the
polygon under ξ.

Everything here is in the world frame (x, y in m, velocities in m/s, heading in rad),
computed from the estimated state; the module is pure geometry, so it has no state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nao_locomotion.gait.contact_schedule import LEFT, RIGHT

GRAVITY = 9.81  #: m/s²
#: Lowest CoM height (m) ω is computed from (a robot on the floor has no capture point).
MIN_COM_HEIGHT = 0.05


@dataclass(frozen=True)
class BalanceObservation:
    """The estimated balance state the trigger reads (world frame).

    Attributes:
        com: CoM position (3,), m, z above the floor.
        com_velocity: CoM velocity (3,), m/s.
        sole_corners: (2, 4, 2) x/y of each sole's four corners (left, right), m.
        yaw: base heading (rad); "lateral" is along its y axis.
    """

    com: np.ndarray
    com_velocity: np.ndarray
    sole_corners: np.ndarray
    yaw: float


@dataclass(frozen=True)
class CaptureAssessment:
    """The capture point, how far it lies outside the polygon, and the sole to step with.

    ``outside`` (m) is the distance from ``capture_point`` (2,) to the support polygon,
    negative inside (minus the distance to its nearest edge). ``foot`` is the sole that
    would step (LEFT or RIGHT).
    """

    capture_point: np.ndarray
    outside: float
    foot: int


def capture_point(com: np.ndarray, com_velocity: np.ndarray,
                  gravity: float = GRAVITY) -> np.ndarray:
    """ξ = c + ċ/ω (2,), ω = √(g / z_c), of a CoM at ``com`` (3,) moving at ``com_velocity``."""
    omega = math.sqrt(gravity / max(float(com[2]), MIN_COM_HEIGHT))
    return np.asarray(com[:2], dtype=float) + np.asarray(com_velocity[:2], dtype=float) / omega


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise hull vertices (k, 2) of ``points`` (n, 2) (Andrew's monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in np.asarray(points, dtype=float)})
    if len(pts) < 3:
        return np.array(pts)

    def half(seq):
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], p) <= 0.0:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(reversed(pts)))


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def outside_distance(point: np.ndarray, hull: np.ndarray) -> float:
    """Distance (m) of ``point`` (2,) outside the convex polygon ``hull`` (k, 2, counter-
    clockwise); inside, minus the distance to the nearest edge."""
    p = np.asarray(point, dtype=float)
    a, b = hull, np.roll(hull, -1, axis=0)
    edge = b - a
    length = np.linalg.norm(edge, axis=1)
    # Along the outward normal (dy, -dx) of each counter-clockwise edge (dx, dy).
    rel = p - a
    signed = (rel[:, 0] * edge[:, 1] - rel[:, 1] * edge[:, 0]) / length
    if np.all(signed <= 0.0):
        return float(signed.max())
    s = np.clip((rel * edge).sum(axis=1) / length**2, 0.0, 1.0)
    return float(np.min(np.linalg.norm(a + s[:, None] * edge - p, axis=1)))


def assess(observation: BalanceObservation, preferred: int | None = None,
           gravity: float = GRAVITY) -> CaptureAssessment:
    """The capture point against the polygon of both soles, and the sole to step with.

    The sole: the one on the side the capture point leaves towards, when it lies beyond
    that sole's outer edge (in the heading frame); else ``preferred`` (the walk's next
    swing foot) or, standing, the sole farther from the capture point, the less loaded
    one.
    """
    xi = capture_point(observation.com, observation.com_velocity, gravity)
    corners = np.asarray(observation.sole_corners, dtype=float)
    outside = outside_distance(xi, convex_hull(corners.reshape(-1, 2)))
    c, s = math.cos(observation.yaw), math.sin(observation.yaw)
    lateral = corners @ np.array([-s, c])  # (2, 4): y in the heading frame
    xi_lateral = float(xi @ np.array([-s, c]))
    if xi_lateral > lateral[LEFT].max():
        foot = LEFT
    elif xi_lateral < lateral[RIGHT].min():
        foot = RIGHT
    elif preferred is not None:
        foot = preferred
    else:
        centres = corners.mean(axis=1)
        foot = int(np.argmax(np.linalg.norm(centres - xi, axis=1)))
    return CaptureAssessment(xi, outside, foot)
