"""The optimal control problem of the spec, as CasADi functions of (x, u, stage parameters).

Per stage k (x_k, u_k, p_k) the OCP has

* dynamics ``x_{k+1} = F(x_k, u_k)`` (:mod:`nao_locomotion.mpc.dynamics`),
* path rows ``c(x, u, p)`` with bounds switched by the contact flags σ (see
  :func:`stage_bounds`): per sole the 6-D velocity of the sole frame (LOCAL_WORLD_ALIGNED;
  zero in stance; in swing ``v_z + K (z − z_ref) = v_z^ref`` and the flat-foot rows
  ``ω_x − K_t (n_y − n_y^ref) = 0``, ``ω_y + K_t (n_x − n_x^ref) = 0``, n the sole normal in
  world axes, n^ref = 0 (flat) but at node 0, see :mod:`~nao_locomotion.mpc.references`); joint
  position and velocity limits as bounds,
* the friction cone by its inner pyramid, as an input parametrisation with the same
  physics: each corner force is ``F_c = G λ_c`` with the columns of G the pyramid's edges
  on the exact cone ``‖F_xy‖ ≤ μ F_z`` and ``λ_c ≥ 0`` (stance) or ``λ_c = 0`` (swing), so
  ``F_z ≥ 0``, the pyramid and ``F = 0`` in swing are bounds, not QP rows. The QP's input is
  ``u = [v_j, λ]``; the dynamics see ``[v_j, F]`` (:meth:`CentroidalOcp.dynamics_input`),
* least-squares cost ``Σ w r²`` of the residuals :meth:`CentroidalOcp.stage_residual`: the
  spec's state and input tracking (momentum from the commanded twist, its sideways part in
  the reference heading frame at a weight that the references lower walking sideways;
  nominal posture, zero joint velocity, even weight split) plus what makes it walk: CoM
  x/y, base height and orientation (yaw) references integrated from the command, the hip
  yaw-pitch coupling, and a soft foothold for the swing foot: x/y in late swing, yaw over
  the whole swing (a foot that turns freely early in swing lands twisted), and optionally
  (``w_sole_clearance`` > 0) a one-sided penalty on a swing sole coming closer to the other
  sole than their outlines allow (:mod:`~nao_locomotion.mpc.sole_clearance`). Terminal cost =
  factor × the state part of the stage cost.

NAO's single hip yaw-pitch motor: both hip yaw-pitch joints stay free in the model, tied by a
stiff cost, so double support keeps 12 leg joints for 12 foot-velocity rows; the motor is
sent their mean.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from nao_locomotion.model import CORNER_FRAMES, LEG_JOINTS, SOLE_FRAMES
from nao_locomotion.mpc.config import MpcConfig
from nao_locomotion.mpc.dynamics import (
    CentroidalDynamics,
    quat_multiply,
    rotation_error,
    tangent_add,
    tangent_diff,
)
from nao_locomotion.mpc.kinematics import SymbolicKinematics, quat_to_rotation
from nao_locomotion.mpc.sole_clearance import (
    fore_aft_clearance,
    lateral_clearance,
    sole_outline,
)

#: Layout of the stage parameter vector p_k (per foot entries: left, right).
P_CONTACT, P_SWING_VZ, P_SWING_ZREF = slice(0, 2), slice(2, 4), slice(4, 6)
P_VEL, P_ANG_MOM, P_COM_XY, P_BASE_Z, P_YAW = (
    slice(6, 9), slice(9, 12), slice(12, 14), 14, 15)
P_FOOT_XY, P_FOOT_YAW, P_FOOT_W, P_FORCE_Z, P_YAW_W = (
    slice(16, 20), slice(20, 22), slice(22, 24), slice(24, 26), slice(26, 28))
#: per foot (n_x, n_y) of the sole normal the swing tilt feedback steers to (0 = flat)
P_TILT_REF = slice(28, 32)
#: square root of the sideways linear momentum weight (set from the command)
P_SIDE_W = 32
#: square root of the arms' joint velocity weight (set from the command)
P_ARM_W = 33
#: per foot (x, y, ψ) of the other sole, which a swing sole keeps its sideways clearance
#: from (:mod:`~nao_locomotion.mpc.sole_clearance`): origin x/y (m, world), yaw (rad); per
#: foot that penalty's weight's square root (0 or 1)
P_CLEAR, P_CLEAR_W = slice(34, 40), slice(40, 42)
N_PARAM = 42

N_VEL_ROWS = 6 * len(SOLE_FRAMES)
CORNERS: tuple[str, ...] = tuple(c for sole in SOLE_FRAMES for c in CORNER_FRAMES[sole])


class CentroidalOcp:
    """Dynamics, path rows and residuals of the OCP, plus their Gauss-Newton linearisation.

    Decision variables of the QP are tangent steps ``δx = [δh, δp, δθ, δq_j]`` (ndx =
    12 + nj) about a linearisation point x̄ (see :func:`tangent_add`) and ``δu``.
    """

    def __init__(self, config: MpcConfig, model, q_nominal: np.ndarray, joint_limits):
        self.config = config
        self.kin = SymbolicKinematics(model)
        self.dyn = CentroidalDynamics(self.kin, CORNERS)
        self.nx, self.nj = self.dyn.nx, self.dyn.nj
        self.ndx = 12 + self.nj
        self.nc = self.dyn.nc
        self.generators = friction_generators(config.friction, config.friction_edges)
        self.n_edges = self.generators.shape[1]
        self.nu = self.nj + self.n_edges * self.nc
        self.ng = N_VEL_ROWS
        self.q_nominal = np.asarray(q_nominal, dtype=float)
        self.joint_names = tuple(model.names[2:])
        self.joint_lower, self.joint_upper, velocity = joint_limits
        self.joint_velocity = np.asarray(velocity) * config.joint_velocity_fraction
        self.mass = self.dyn.mass
        names = self.joint_names
        self._hyp = ((names.index("LHipYawPitch"), names.index("RHipYawPitch"))
                     if {"LHipYawPitch", "RHipYawPitch"} <= set(names) else None)
        # Joints in ``joints`` that are not leg joints are arms: their velocity weight is a
        # stage parameter (docs/walking.md, "Arm swing").
        self._legs = np.array([n in LEG_JOINTS for n in names])
        self.sole_outline = sole_outline(model, q_nominal)
        self._sole_kin = [(self.kin.frame_placement(s), self.kin.frame_jacobian(s))
                          for s in SOLE_FRAMES]
        self._build_functions()

    # ---- symbolic pieces -------------------------------------------------------------
    def _sole_terms(self, q):
        """Per sole: world rotation, origin and Jacobian at q (SX)."""
        out = []
        for (rot, pos), jac in self._sole_kin:
            sub = ca.Function("sole", [self.kin.q], [rot, pos, jac])
            out.append(sub(q))
        return out

    def dynamics_input(self, u):
        """``[v_j, F_1 … F_nc]`` of the dynamics from the QP input ``[v_j, λ]``."""
        lam = ca.reshape(u[self.nj:], self.n_edges, self.nc)
        return ca.vertcat(u[0:self.nj], ca.vec(ca.DM(self.generators) @ lam))

    def corner_forces(self, U: np.ndarray) -> np.ndarray:
        """(n, nc, 3) corner forces (N, world) of QP inputs U (n, nu)."""
        lam = U[:, self.nj:].reshape(len(U), self.nc, self.n_edges)
        return lam @ self.generators.T

    def input_from_forces(self, vj: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """A QP input (nu,) producing vertical corner forces ``forces[:, 2]`` (nc, 3)."""
        lam = np.repeat(forces[:, 2:3] / self.n_edges, self.n_edges, axis=1)
        return np.r_[vj, lam.ravel()]

    def applied_velocity(self, x, u):
        """Generalised velocity the step applies (from h, or from h⁺ if semi-implicit).

        ``u`` is the dynamics input ``[v_j, F]``.
        """
        h, q, vj, forces = self.dyn.split(x, u)
        if self.config.semi_implicit:
            h = h + self.config.horizon_dt * self.dyn.momentum_rate(q, forces)
        return self.dyn.velocity(h, q, vj)

    def path_rows(self, x, u, p):
        """Path rows c(x, u, p) (ng,): the 6-D velocity of each sole (QP input u)."""
        q = x[6:]
        v = self.applied_velocity(x, self.dynamics_input(u))
        rows = []
        cfg = self.config
        for foot, (rot, pos, jac) in enumerate(self._sole_terms(q)):
            twist = jac @ v
            swing = 1 - p[P_CONTACT][foot]
            z_feedback = cfg.swing_z_gain * swing * (pos[2] - p[P_SWING_ZREF][foot])
            # ω = K n × e_z turns the sole normal n towards its reference (flat: e_z); for
            # a small tilt ṅ = −K (n − e_z): the swing sole lands flat, not as it lifted off.
            tilt = p[P_TILT_REF][2 * foot:2 * foot + 2]
            k_tilt = cfg.swing_tilt_gain * swing
            rows.append(ca.vertcat(twist[0:2], twist[2] + z_feedback,
                                   twist[3] - k_tilt * (rot[1, 2] - tilt[1]),
                                   twist[4] + k_tilt * (rot[0, 2] - tilt[0]), twist[5]))
        return ca.vertcat(*rows)

    def state_residual(self, x, p):
        """Weighted state residuals (cost = their squared norm)."""
        cfg = self.config
        h, q = x[0:6], x[6:]
        com, _ = self.dyn.f_points(q)
        yaw = p[P_YAW]
        quat_ref = ca.vertcat(0, 0, ca.sin(yaw / 2), ca.cos(yaw / 2))
        # Linear momentum error in the reference heading frame: forward and vertical at
        # w_linear_momentum, sideways at the weight p[P_SIDE_W]² the references set from
        # the command (docs/walking.md, "Faster walking on nao").
        error = h[0:3] - self.mass * p[P_VEL]
        lateral = -ca.sin(yaw) * error[0] + ca.cos(yaw) * error[1]
        r = [
            np.sqrt(cfg.w_linear_momentum) * ca.vertcat(
                ca.cos(yaw) * error[0] + ca.sin(yaw) * error[1], error[2]),
            p[P_SIDE_W] * lateral,
            np.sqrt(cfg.w_angular_momentum) * (h[3:6] - p[P_ANG_MOM]),
            np.sqrt(cfg.w_com_xy) * (com[0:2] - p[P_COM_XY]),
            np.sqrt(cfg.w_base_height) * (q[2] - p[P_BASE_Z]),
            np.sqrt(cfg.w_base_orientation) * rotation_error(q[3:7], quat_ref),
            np.sqrt(cfg.w_joint) * (q[7:] - self.q_nominal[7:]),
        ]
        if self._hyp is not None:
            r.append(np.sqrt(cfg.w_hip_coupling) * (q[7 + self._hyp[0]] - q[7 + self._hyp[1]]))
        return ca.vertcat(*r)

    def stage_residual(self, x, u, p):
        """Weighted stage residuals: state, input and foothold terms."""
        cfg = self.config
        vj = u[0:self.nj]
        forces = ca.reshape(self.dynamics_input(u)[self.nj:], 3, self.nc)
        per_foot = self.nc // len(SOLE_FRAMES)
        force_ref = ca.vertcat(*[
            ca.vertcat(0, 0, p[P_FORCE_Z][c // per_foot]) for c in range(self.nc)])
        velocity_weight = ca.vertcat(*[np.sqrt(cfg.w_joint_velocity) if leg else p[P_ARM_W]
                                       for leg in self._legs])
        r = [self.state_residual(x, p), velocity_weight * vj,
             np.sqrt(cfg.w_force) * (ca.vec(forces) - force_ref)]
        for foot, (rot, pos, _) in enumerate(self._sole_terms(x[6:])):
            weight = p[P_FOOT_W][foot]  # 0 or 1: the square root is itself
            target = p[P_FOOT_XY][2 * foot:2 * foot + 2]
            yaw = p[P_FOOT_YAW][foot]
            yaw_error = rot[1, 0] * ca.cos(yaw) - rot[0, 0] * ca.sin(yaw)
            r.append(weight * np.sqrt(cfg.w_foothold) * (pos[0:2] - target))
            r.append(p[P_YAW_W][foot] * np.sqrt(cfg.w_foot_yaw) * yaw_error)
            if cfg.w_sole_clearance > 0.0:  # off: the cost exactly as without the term
                r.append(p[P_CLEAR_W][foot] * np.sqrt(cfg.w_sole_clearance)
                         * self._clearance_shortfall(foot, rot, pos, p))
        return ca.vertcat(*r)

    def _clearance_shortfall(self, foot, rot, pos, p):
        """How far (m) the sole ``foot`` (rotation ``rot``, origin ``pos``) is from being
        apart from the other sole, sideways or fore and aft (the nearer), by the
        clearances of their outlines at its yaw plus ``sole_clearance_margin`` (0 when
        apart). One-sided: the penalty acts where the linearisation point is inside, so
        the swing sole moves freely elsewhere."""
        x, y, other_yaw = (p[P_CLEAR][3 * foot + i] for i in range(3))
        co, so = ca.cos(other_yaw), ca.sin(other_yaw)
        # The sole's yaw from the other's, from its x axis: no wrap at ±π.
        relative = ca.atan2(co * rot[1, 0] - so * rot[0, 0], co * rot[0, 0] + so * rot[1, 0])
        mid = other_yaw + 0.5 * relative
        side = 1.0 if foot == 0 else -1.0
        dx, dy = pos[0] - x, pos[1] - y
        margin = self.config.sole_clearance_margin
        sideways = (lateral_clearance(self.sole_outline, side * relative) + margin
                    - side * (-ca.sin(mid) * dx + ca.cos(mid) * dy))
        fore_aft = (fore_aft_clearance(self.sole_outline, side * relative) + margin
                    - ca.fabs(ca.cos(mid) * dx + ca.sin(mid) * dy))
        # Apart on either axis is apart: a sole a step ahead may come closer sideways.
        return ca.fmax(0.0, ca.fmin(sideways, fore_aft))

    def terminal_residual(self, x, p):
        return np.sqrt(self.config.terminal_factor) * self.state_residual(x, p)

    # ---- numeric functions -----------------------------------------------------------
    def _build_functions(self):
        cfg = self.config
        x, u, xn = ca.SX.sym("x", self.nx), ca.SX.sym("u", self.nu), ca.SX.sym("xn", self.nx)
        p = ca.SX.sym("p", N_PARAM)
        dx, du = ca.SX.sym("dx", self.ndx), ca.SX.sym("du", self.nu)
        step = self.dyn.discrete(x, self.dynamics_input(u), cfg.horizon_dt, cfg.semi_implicit)
        self.f_step = ca.Function("step", [x, u], [step])
        self.f_path = ca.Function("path", [x, u, p], [self.path_rows(x, u, p)])
        self.f_residual = ca.Function("residual", [x, u, p], [self.stage_residual(x, u, p)])
        self.f_terminal = ca.Function("terminal", [x, p], [self.terminal_residual(x, p)])
        self.f_diff = ca.Function("diff", [xn, x], [tangent_diff(xn, x)])
        self.f_add = ca.Function("add", [x, dx], [tangent_add(x, dx)])

        # Linearisation about (x̄, ū): δx⁺ = A δx + B δu + b with b = F(x̄, ū) ⊖ x̄⁺.
        xp, up = tangent_add(x, dx), u + du
        gap = tangent_diff(self.f_step(xp, up), xn)
        rows = self.f_path(xp, up, p)
        res = self.f_residual(xp, up, p)
        steps = ca.vertcat(dx, du)

        def at_zero(expr):
            return ca.substitute(expr, steps, ca.DM.zeros(steps.shape))

        jx, ju = ca.jacobian(res, dx), ca.jacobian(res, du)
        r0 = at_zero(res)
        jx0, ju0 = at_zero(jx), at_zero(ju)
        outputs = [
            at_zero(ca.jacobian(gap, dx)), at_zero(ca.jacobian(gap, du)), at_zero(gap),
            at_zero(ca.jacobian(rows, dx)), at_zero(ca.jacobian(rows, du)), at_zero(rows),
            jx0.T @ jx0, ju0.T @ jx0, ju0.T @ ju0, jx0.T @ r0, ju0.T @ r0, ca.sumsqr(r0),
        ]
        self.f_linearize = ca.Function(
            "linearize", [x, u, xn, p], [ca.densify(o) for o in outputs],
            ["x", "u", "xn", "p"],
            ["A", "B", "b", "C", "D", "c", "Q", "S", "R", "qx", "qu", "cost"])
        rt = self.f_terminal(xp, p)
        jt = at_zero(ca.jacobian(rt, dx))
        rt0 = at_zero(rt)
        self.f_linearize_terminal = ca.Function(
            "linearize_terminal", [x, p],
            [ca.densify(jt.T @ jt), ca.densify(jt.T @ rt0), ca.sumsqr(rt0)],
            ["x", "p"], ["Q", "qx", "cost"])

    # ---- bounds ----------------------------------------------------------------------
    def stage_bounds(self, contact: np.ndarray, swing_vz: np.ndarray):
        """Bounds of the path rows and of u for one stage.

        Args:
            contact: (2,) flags of (left, right) sole, 1 = stance.
            swing_vz: (2,) swing z-velocity reference (m/s).

        Returns:
            (lg, ug, lu, uu) arrays.
        """
        big = self.config.bound_inf
        lg, ug = np.zeros(self.ng), np.zeros(self.ng)
        per_foot = self.nc // len(SOLE_FRAMES)
        lu = np.r_[-self.joint_velocity, np.zeros(self.n_edges * self.nc)]
        uu = np.r_[self.joint_velocity, np.zeros(self.n_edges * self.nc)]
        for foot in range(len(SOLE_FRAMES)):
            rows = slice(6 * foot, 6 * foot + 6)
            if contact[foot] > 0.5:
                lam = slice(self.nj + self.n_edges * per_foot * foot,
                            self.nj + self.n_edges * per_foot * (foot + 1))
                uu[lam] = big
            else:
                lg[rows] = [-big, -big, swing_vz[foot], 0.0, 0.0, -big]
                ug[rows] = [big, big, swing_vz[foot], 0.0, 0.0, big]
        return lg, ug, lu, uu

    def state_bounds(self):
        """(lx, ux) of x in the raw coordinates that have limits (joints), ±inf elsewhere."""
        big = self.config.bound_inf
        lx = np.r_[np.full(13, -big), self.joint_lower]
        ux = np.r_[np.full(13, big), self.joint_upper]
        return lx, ux


def friction_generators(mu: float, edges: int) -> np.ndarray:
    """(3, edges) edges of a pyramid inscribed in the cone ‖F_xy‖ ≤ μ F_z (unit F_z).

    Four edges at 45° give the axis-aligned pyramid |F_x|, |F_y| ≤ μ/√2 F_z; three give a
    triangle (inscribed friction μ/2 in its worst direction).
    """
    offset = np.pi / 4 if edges == 4 else 0.0
    angles = offset + 2 * np.pi * np.arange(edges) / edges
    return np.vstack([mu * np.cos(angles), mu * np.sin(angles), np.ones(edges)])


def yaw_of(quat: np.ndarray) -> float:
    """Heading (rad) of a quaternion (x, y, z, w): the yaw of its x axis."""
    x, y, z, w = quat
    return float(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def yaw_quaternion(yaw: float) -> np.ndarray:
    return np.array([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


__all__ = ["CORNERS", "N_PARAM", "CentroidalOcp", "quat_multiply", "quat_to_rotation",
           "yaw_of", "yaw_quaternion"]
