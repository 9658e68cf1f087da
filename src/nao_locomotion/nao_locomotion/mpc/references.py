"""Stage references of the OCP from the command, the schedule and the estimated state.

Frames: world z up; the command (vx, vy, wz) is in the base heading frame (m/s, rad/s).

* heading ψ_k and CoM x/y path: integrated from the command starting at an internal
  reference (kept within ``yaw_slack`` and ``slack`` of the estimate); with a zero command
  the CoM reference relaxes (time constant ``relax_time``) to the centre of the sole
  corners while both soles stand, so standing loads them evenly, and stays put while
  stepping (in place, or closing a stop);
* momentum: ``l = m v_world``, ``k_z = I_zz wz``; its sideways weight (heading frame) goes
  from ``side_momentum_weights[0]`` at v_y = 0 to ``[1]`` at ``|v_y| >= side_momentum_speed``:
  walking sideways the CoM sways about v_y every step, and damping that cost the side
  steps; standing, straight and in a recovery step the forward weight holds the robot;
* foothold of a swinging sole (Raibert / capture-point style): at its touchdown node k_td,
  ``CoM_ref(k_td) + R_z(ψ)·(nominal offset of that sole) + v·T_swing/2 + g_cp (v_com − v)
  √(z_com/g)`` (the next touchdown's also + the error's growth until then,
  :mod:`~nao_locomotion.mpc.capture_growth`), then kept reachable from the stance sole and
  off its side (see :meth:`ReferenceGenerator._reachable`; the stance sole of a later
  swing in the horizon is at its own planned foothold), weighted over swing progress
  ≥ ``foothold_window`` and at touchdown; the yaw target ψ(k_td) is weighted over the whole swing;
* sideways clearance of a swing sole from the other one, over the swing and at touchdown:
  the other sole's x/y and yaw where it stands (:meth:`ReferenceGenerator._clearance`);
* swing height reference z_ref_k integrated backwards from the floor's height at the
  foothold at touchdown (:mod:`~nao_locomotion.mpc.floor_plane`: the plane through the
  stance soles with their measured normal; with ``floor_time`` 0 the floor at z = 0), for
  the optional height feedback of the v_z row; the sole normal's reference is flat (0);
* node 0 (the measured state, fixed in the QP): the height and tilt references are moved
  towards the measured sole so that their feedback asks at most ``node0_height`` m/s and
  ``node0_tilt`` rad/s. Node 0's joint speeds are pinned by the measured momentum and the
  stance sole; a full correction there (K = 20 1/s: 1 cm = 0.2 m/s on top of the swing
  profile's 0.3 m/s) made most of the infeasible QPs of walking at 0.3 m/s. The nodes
  after it, whose momentum the forces change, correct the rest.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc.capture_growth import CaptureGrowth, GrowthMemory, capture_error
from nao_locomotion.mpc.capture_lead import position_lead
from nao_locomotion.mpc.dynamics import GRAVITY
from nao_locomotion.mpc.floor_plane import FloorPlane, follow_floor
from nao_locomotion.mpc.heading_frame import rot_z, wrap_angle
from nao_locomotion.mpc.ocp import (
    N_PARAM,
    P_ANG_MOM,
    P_ARM_W,
    P_BASE_Z,
    P_CLEAR,
    P_CLEAR_W,
    P_COM_XY,
    P_CONTACT,
    P_FOOT_W,
    P_FOOT_XY,
    P_FOOT_YAW,
    P_FORCE_Z,
    P_SIDE_W,
    P_SWING_VZ,
    P_SWING_ZREF,
    P_TILT_REF,
    P_VEL,
    P_YAW,
    P_YAW_W,
)
from nao_locomotion.mpc.swing_path import forward_share, path_points

G = -float(GRAVITY[2])  #: gravity's magnitude (m/s²)
#: Longest time between two ticks the references integrate the command over (s): a
#: longer gap (a paused loop) is not walked off in one tick.
MAX_TICK_GAP = 0.2
#: Lowest CoM height (m) the capture-point feedback's time constant is computed from.
MIN_COM_HEIGHT = 0.05
#: Swing duration (s) assumed when the schedule's progress gives none (a one-node swing).
FALLBACK_SWING_TIME = 0.3


@dataclass
class ReferenceState:
    """What the reference generator remembers between ticks (``capture``: the growth
    term's error mean and push gate, :class:`CaptureGrowth`; ``floor``: the floor plane,
    None while it is taken as level)."""

    com_xy: np.ndarray
    yaw: float
    t: float
    capture: GrowthMemory = field(default_factory=GrowthMemory)
    floor: FloorPlane | None = None
    #: the slow mean of the CoM's offset from ``com_xy`` (m, heading frame)
    offset_mean: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass
class ReferenceGenerator:
    """Builds the (N+1, N_PARAM) stage parameters each tick.

    Args:
        mass: robot mass (kg). yaw_inertia: composite I_zz about the CoM (kg m²).
        base_height: nominal base height (m). sole_offsets: (2, 2) nominal x/y of each sole
            relative to the CoM in the heading frame when standing evenly loaded.
        corner_centre: (2,) x/y of the corner centroid in a sole frame (m).
        toe_length: sole origin to toe (m).
        foothold_window, capture_gain, slack (m), yaw_slack (rad), relax_time (s),
        max_step_length (m), min_width_fraction, max_extra_width (m), max_foot_yaw (rad),
        side_momentum_weights ((kg m/s)^-2): the MpcConfig ``w_linear_momentum`` and
            ``w_lateral_momentum``; side_momentum_speed (m/s): ``lateral_momentum_speed``.
        arm_velocity_weights ((rad/s)^-2): ``w_arm_velocity`` and ``w_arm_velocity_walking``;
            arm_swing_speed (m/s): ``arm_swing_speed``.
        z_gain, tilt_gain (1/s), node0_height (m/s), node0_tilt (rad/s), side_step_lead:
            the MpcConfig fields ``foothold_window``, ``capture_gain``,
            ``com_reference_slack``, ``yaw_reference_slack``, ``com_relax_time``,
            ``max_step_length``, ``min_width_fraction``, ``max_extra_width``,
            ``max_foot_yaw``, ``swing_z_gain``, ``swing_tilt_gain``,
            ``node0_height_correction``, ``node0_tilt_correction``, ``side_step_lead``.
        capture_position_gain, position_mean_time (s), position_sway_time (s): the
            MpcConfig ``capture_position_gain``, ``capture_position_mean_time``,
            ``capture_position_sway_time`` (the foothold's share of the CoM's offset from
            its reference, :func:`~nao_locomotion.mpc.capture_lead.position_lead`; 0:
            velocity part only).
        growth: the foothold's capture-point growth term (None: none).
        floor_time: time constant (s) of the floor plane the swing soles land on (the
            MpcConfig ``floor_time``; 0: a level floor at z = 0).
        path_weight: square-root share of the foothold weight on the swing path before
            ``foothold_window`` (the MpcConfig ``swing_path_weight``; 0: no path);
            path_lift, path_side_speed (m/s): ``swing_path_lift``, ``swing_path_side_speed``.
        clearance: set the rows of a swing sole's sideways clearance from the other
            (:mod:`~nao_locomotion.mpc.sole_clearance`; the MpcConfig
            ``w_sole_clearance`` > 0).
    """

    mass: float
    yaw_inertia: float
    base_height: float
    sole_offsets: np.ndarray
    corner_centre: np.ndarray
    toe_length: float
    foothold_window: float
    capture_gain: float
    slack: float
    yaw_slack: float
    relax_time: float
    max_step_length: float
    min_width_fraction: float
    max_extra_width: float
    max_foot_yaw: float
    capture_position_gain: float = 0.0
    position_mean_time: float = 1.0
    position_sway_time: float = 0.2
    z_gain: float = 0.0
    tilt_gain: float = 0.0
    node0_height: float = np.inf
    node0_tilt: float = np.inf
    side_step_lead: float = 0.0
    side_momentum_weights: tuple[float, float] = (10.0, 10.0)
    side_momentum_speed: float = 0.05
    arm_velocity_weights: tuple[float, float] = (0.01, 0.01)
    arm_swing_speed: float = 0.2
    growth: CaptureGrowth | None = None
    floor_time: float = 0.0
    path_weight: float = 0.0
    path_lift: float = 0.0
    path_side_speed: float = 0.01
    clearance: bool = False
    state: ReferenceState | None = None

    def reset(self):
        self.state = None

    def update(self, t, schedule: ContactSchedule, command, com, com_velocity, yaw, soles,
               node0_soles=None):
        """Stage parameters: :meth:`stage_references`, then :meth:`node0_feedback` from
        ``node0_soles`` (``(positions, normals)``, when node 0 is a newer state than
        ``soles``; default: those)."""
        p = self.stage_references(t, schedule, command, com, com_velocity, yaw, soles)
        positions, normals = node0_soles or (soles[0], soles[2])
        self.node0_feedback(p[0], positions, normals)
        return p

    def stage_references(self, t, schedule: ContactSchedule, command, com, com_velocity, yaw,
                         soles):
        """Stage parameters but node 0's height and tilt feedback; advances the memory.

        Args:
            t: time of node 0 (s). command: (vx, vy, wz) heading frame.
            com / com_velocity: estimated CoM (3,) (m) and its velocity (3,) (m/s), world.
            yaw: estimated base heading (rad). soles: ``(positions, yaws, normals)`` of
                the estimate's soles: (2, 3) origins (m), (2,) yaws (rad), (2, 3) unit
                normals (world).
        """
        positions, sole_yaws, normals = soles
        vx, vy, wz = (float(c) for c in command)
        n1, dt = schedule.contact.shape[0], schedule.dt
        centre = np.mean([positions[f, :2] + rot_z(sole_yaws[f]) @ self.corner_centre
                          for f in range(2)], axis=0)
        if self.state is None:
            self.state = ReferenceState(com[:2].copy(), float(yaw), t)
        st = self.state
        elapsed = float(np.clip(t - st.t, 0.0, MAX_TICK_GAP))
        st.t = t
        if self.floor_time > 0.0:
            st.floor = follow_floor(st.floor, positions, normals, schedule.contact[0] > 0.5,
                                    elapsed, self.floor_time)
        st.yaw = float(yaw + np.clip(wrap_angle(st.yaw + wz * elapsed - yaw), -self.yaw_slack,
                                     self.yaw_slack))
        moving = abs(vx) + abs(vy) + abs(wz) > 1e-6
        stepping = bool(np.any(schedule.contact < 0.5))
        if moving:
            st.com_xy = st.com_xy + rot_z(st.yaw) @ np.array([vx, vy]) * elapsed
        elif not stepping:
            st.com_xy = st.com_xy + (centre - st.com_xy) * min(1.0, elapsed / self.relax_time)
        # Stepping on a zero command the reference stays put: following the soles' centre
        # it would let the footholds walk away step by step.
        st.com_xy = com[:2] + np.clip(st.com_xy - com[:2], -self.slack, self.slack)

        p = np.zeros((n1, N_PARAM))
        yaws = st.yaw + wz * dt * np.arange(n1)
        c, s = np.cos(yaws), np.sin(yaws)
        v_world = np.stack([c * vx - s * vy, s * vx + c * vy], axis=1)  # R_z(ψ_k) (vx, vy)
        com_path = st.com_xy + np.vstack([np.zeros(2), np.cumsum(v_world[:-1] * dt, axis=0)])
        p[:, P_CONTACT] = schedule.contact
        p[:, P_SWING_VZ] = schedule.swing_vz * (1 - schedule.contact)
        p[:, P_VEL.start:P_VEL.start + 2] = v_world
        p[:, P_ANG_MOM.start + 2] = self.yaw_inertia * wz
        p[:, P_SIDE_W] = _weight_root(self.side_momentum_weights, vy, self.side_momentum_speed)
        p[:, P_ARM_W] = _weight_root(self.arm_velocity_weights, vx, self.arm_swing_speed)
        p[:, P_COM_XY] = com_path
        p[:, P_BASE_Z] = self.base_height
        p[:, P_YAW] = yaws
        n_stance = np.maximum(schedule.contact.sum(axis=1), 1.0)
        p[:, P_FORCE_Z] = schedule.contact * (self.mass * G / (4.0 * n_stance))[:, None]
        omega = np.sqrt(G / max(float(com[2]), MIN_COM_HEIGHT))
        capture = self.capture_gain * (com_velocity[:2] - v_world[0]) / omega
        lead, st.offset_mean = position_lead(com[:2] - st.com_xy, st.offset_mean, st.yaw,
                                             elapsed, self.position_mean_time,
                                             self.position_sway_time * abs(vy))
        capture = capture + self.capture_position_gain * lead
        deviation = np.zeros(2)
        if self.growth is not None:
            error = capture_error(com[:2], com_velocity[:2], st.com_xy, v_world[0], omega)
            deviation, st.capture = self.growth.deviation(error, st.capture, st.yaw,
                                                          elapsed, vy)
        # While a detected push is caught, and in the steps of a zero command (recovery
        # steps standing, a stop's closing step), the swing sole moves as the plan needs.
        path_weight = 0.0 if not moving else self.path_weight * (
            1.0 - (self.growth.gate(st.capture) if self.growth is not None else 0.0))
        self.footholds = np.full((2, 3), np.nan)
        swings = sorted((start, foot, touchdown) for foot in range(2)
                        for start, touchdown in schedule.swings(foot))
        # Where each sole stands when the other one lands: measured now, then planned.
        standing = [(positions[f, :2].copy(), float(sole_yaws[f])) for f in range(2)]
        for i, (start, foot, touchdown) in enumerate(swings):
            shift = np.zeros(2)
            if self.growth is not None and i == 0:  # the next touchdown catches the error
                t_td = dt * (touchdown if touchdown is not None else n1 - 1)
                shift = self.growth.shift(deviation, omega, t_td)
            target, yaw_td = self._swing_foot(p, schedule, foot, start, touchdown,
                                              positions[foot], com_path, yaws, v_world,
                                              capture + shift, standing[1 - foot], st.floor,
                                              standing[foot][0], path_weight)
            self._clearance(p, foot, start, touchdown, standing[1 - foot])
            standing[foot] = (target, yaw_td)
        return p

    def node0_feedback(self, p0, positions, normals):
        """Node 0's height and tilt references (in ``p0``, in place) within the correction
        limits of the measured swing soles: ``positions`` (2, 3) m, ``normals`` (2, 3)."""
        heights, tilts = positions[:, 2], normals[:, :2]
        for foot in np.flatnonzero(p0[P_CONTACT] < 0.5):
            z = P_SWING_ZREF.start + foot
            if self.z_gain > 0:
                limit = self.node0_height / self.z_gain
                p0[z] = heights[foot] - np.clip(heights[foot] - p0[z], -limit, limit)
            if self.tilt_gain > 0:
                n = tilts[foot]
                limit = self.node0_tilt / self.tilt_gain
                scale = min(1.0, limit / max(float(np.linalg.norm(n)), 1e-12))
                tilt = slice(P_TILT_REF.start + 2 * foot, P_TILT_REF.start + 2 * foot + 2)
                p0[tilt] = n * (1.0 - scale)

    def _swing_foot(self, p, schedule, foot, start, touchdown, position, com_path, yaws,
                    v_world, capture, other, floor, anchor, path_weight):
        """Fill one swing's rows of ``p``; returns its foothold (x, y) and yaw. It lands
        on ``floor`` (None: z = 0); its path starts at ``anchor`` (x, y): where the sole
        is, or its planned foothold for its second swing in the horizon."""
        dt = schedule.dt
        contact = schedule.contact[:, foot]
        progress = schedule.swing_progress[:, foot]
        vz = schedule.swing_vz[:, foot] * (1 - contact)
        n1 = len(contact)
        td = touchdown if touchdown is not None else n1 - 1
        end = touchdown if touchdown is not None else n1
        rate = np.diff(progress[start:start + 2]).item() if end - start > 1 else 0.0
        t_swing = dt / rate if rate > 1e-6 else FALLBACK_SWING_TIME
        heading = rot_z(yaws[td])
        # Sideways the trailing sole cannot close in past the stance width: side_step_lead
        # of the share |v_y| T_swing / 2 moves outwards on either sole (the leading one
        # steps further, the trailing one closes in less).
        side = 1.0 if foot == 0 else -1.0
        v_side = float((heading.T @ v_world[td])[1])
        lead = self.side_step_lead * side * abs(v_side) * t_swing / 2
        target = (com_path[td] + heading @ (self.sole_offsets[foot] + np.array([0.0, lead]))
                  + v_world[td] * t_swing / 2 + capture)
        target, yaw_td = self._reachable(foot, target, float(yaws[td]), other)
        zref = p[:, P_SWING_ZREF.start + foot]
        if touchdown is not None:
            z_td = 0.0 if floor is None else floor.height_at(target)
            zref[start:touchdown] = z_td - np.cumsum(vz[start:touchdown][::-1])[::-1] * dt
        else:
            zref[start:] = position[2] + np.r_[0.0, np.cumsum(vz[start:-1])] * dt
        nodes = np.arange(start, td)
        late = progress[nodes] >= self.foothold_window
        early = nodes[~late]
        window = [*nodes[late], *([touchdown] if touchdown is not None else [])]
        xy = slice(P_FOOT_XY.start + 2 * foot, P_FOOT_XY.start + 2 * foot + 2)
        weight = (path_weight * forward_share(target - anchor, heading)
                  * max(0.0, 1.0 - abs(v_side) / self.path_side_speed))
        if early.size and weight > 0.0:
            p[early, P_FOOT_W.start + foot] = weight
            p[early, xy] = path_points(progress[early], anchor, target, self.path_lift)
        for j in window:
            p[j, P_FOOT_W.start + foot] = 1.0
            p[j, xy] = target
        last = touchdown + 1 if touchdown is not None else n1
        p[start:last, P_YAW_W.start + foot] = 1.0
        p[start:last, P_FOOT_YAW.start + foot] = yaw_td
        if np.isnan(self.footholds[foot, 0]):
            self.footholds[foot] = [target[0], target[1], 0.0]
        return target, yaw_td

    def _clearance(self, p, foot, start, touchdown, other):
        """The sideways clearance rows of one swing of ``foot``, over its nodes and its
        touchdown: the ``other`` sole's (x/y, yaw) where it stands."""
        if not self.clearance:
            return
        (x, y), yaw = other
        last = touchdown + 1 if touchdown is not None else p.shape[0]
        p[start:last, P_CLEAR.start + 3 * foot:P_CLEAR.start + 3 * foot + 3] = [x, y, yaw]
        p[start:last, P_CLEAR_W.start + foot] = 1.0

    def _reachable(self, foot, target, yaw, other):
        """The foothold kept reachable from the other (stance) sole and off its side.

        In that sole's heading frame the swing sole lands at most ``max_step_length``
        ahead or behind, and laterally between ``min_width_fraction`` of the nominal
        stance width (plus the toe's sideways swing ``toe_length |sin Δψ|`` of a yawed
        sole) and that width plus ``max_extra_width`` on its own side; its yaw within
        ``max_foot_yaw`` of the other sole's.
        """
        other_xy, other_yaw = other
        side = 1.0 if foot == 0 else -1.0
        nominal = float(self.sole_offsets[0, 1] - self.sole_offsets[1, 1])
        yaw = other_yaw + float(np.clip(wrap_angle(yaw - other_yaw), -self.max_foot_yaw,
                                        self.max_foot_yaw))
        mid = 0.5 * (yaw + other_yaw)
        rel = rot_z(-mid) @ (target - other_xy)
        rel[0] = np.clip(rel[0], -self.max_step_length, self.max_step_length)
        # Yawed soles swing their toes (and heels) sideways: keep that much more apart.
        clearance = (self.min_width_fraction * nominal
                     + self.toe_length * abs(np.sin(yaw - other_yaw)))
        rel[1] = side * np.clip(side * rel[1], clearance, nominal + self.max_extra_width)
        return other_xy + rot_z(mid) @ rel, yaw


def _weight_root(weights: tuple[float, float], command: float, full: float) -> float:
    """√w of a weight going linearly from ``weights[0]`` at a zero ``command`` to
    ``weights[1]`` at |command| ≥ ``full``."""
    share = min(1.0, abs(command) / full)
    return float(np.sqrt(weights[0] + (weights[1] - weights[0]) * share))
