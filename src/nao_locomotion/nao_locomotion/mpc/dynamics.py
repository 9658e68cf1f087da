r"""Centroidal dynamics of the spec, f(x, u), and its explicit Euler discretisation.

State and input (units SI, world frame z up):

* ``x = [h_com, q]`` with ``h_com = [l (kg m/s), k (kg m²/s)]`` the linear momentum and the
  angular momentum about the CoM in world axes, and ``q = [p_b (m, world), quat_b (x, y,
  z, w), q_j (rad)]`` the configuration of the (reduced) pinocchio model.
* ``u = [v_j (rad/s), F_1 .. F_nc (N, world)]``, ``F_c`` the ground force on the robot at
  contact point c (the 4 sole corners of each foot).

The continuous dynamics ``ẋ = f(x, u)`` written out:

.. math::

    \dot l = \sum_c F_c + m g, \qquad
    \dot k = \sum_c (r_c(q) - p_{com}(q)) \times F_c,

    v_b = A_b(q)^{-1} (h_{com} - A_j(q) v_j), \qquad v = [v_b, v_j],

    \dot p_b = R(quat_b)\, v_{b,lin}, \qquad
    \dot{quat}_b = \tfrac12\, quat_b \otimes [\omega_b, 0], \qquad \dot q_j = v_j,

with ``g = (0, 0, -9.81)``, ``A(q) = [A_b, A_j]`` the centroidal momentum matrix, ``r_c``
the world position of contact c and ``v_b = [v_lin, ω_b]`` in the base frame. ``A_b`` is
inverted in closed form: with ``I_c`` the composite inertia about the CoM (world) and
``h - A_j v_j = [l_b; k_b]``, ``ω_world = I_c⁻¹ k_b``, ``v_lin = R_bᵀ (l_b / m − ω_world ×
(p_com − p_b))``.

Discretisation (the spec's explicit Euler, dt in s): ``h⁺ = h + dt ḣ``, ``q⁺ = q ⊕ v dt``
where ``⊕`` adds ``dt R v_lin`` to the position, multiplies the quaternion by the exact
exponential ``exp(ω dt)`` (so it stays on the unit sphere; it is renormalised against
round-off) and adds ``dt v_j`` to the joints. The semi-implicit option evaluates ``v_b``
from ``h⁺`` instead of ``h`` (q⁺ follows the new momentum).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from nao_locomotion.mpc.kinematics import SymbolicKinematics, quat_to_rotation, skew

GRAVITY = np.array([0.0, 0.0, -9.81])


def quat_multiply(a, b):
    """Hamilton product of quaternions stored (x, y, z, w)."""
    av, aw = a[0:3], a[3]
    bv, bw = b[0:3], b[3]
    return ca.vertcat(aw * bv + bw * av + ca.cross(av, bv), aw * bw - ca.dot(av, bv))


def quat_exp(rotation_vector):
    """Unit quaternion of the rotation vector ``θ`` (rad); series form, exact for |θ| < 1."""
    half_sq = ca.sumsqr(rotation_vector) / 4.0
    # sin(s)/s and cos(s) as even series in s = |θ|/2: smooth at 0, error < 1e-12 for |θ| < 1.
    sinc = 1 - half_sq / 6 + half_sq**2 / 120 - half_sq**3 / 5040 + half_sq**4 / 362880
    cos = 1 - half_sq / 2 + half_sq**2 / 24 - half_sq**3 / 720 + half_sq**4 / 40320
    return ca.vertcat(0.5 * sinc * rotation_vector, cos)


def inverse_3x3(m):
    """Inverse of a 3x3 matrix by cofactors (twice differentiable, unlike a pivoting solve)."""
    cof = ca.vertcat(*[ca.horzcat(*[
        m[(i + 1) % 3, (j + 1) % 3] * m[(i + 2) % 3, (j + 2) % 3]
        - m[(i + 1) % 3, (j + 2) % 3] * m[(i + 2) % 3, (j + 1) % 3] for j in range(3)])
        for i in range(3)])
    det = m[0, 0] * cof[0, 0] + m[0, 1] * cof[0, 1] + m[0, 2] * cof[0, 2]
    return cof.T / det


def quat_conjugate(q):
    return ca.vertcat(-q[0:3], q[3])


class CentroidalDynamics:
    """f(x, u) and its discretisation for a model and a set of contact frames.

    Attributes:
        kin: the symbolic kinematics.
        contact_frames: names of the contact points, in the order of u's forces.
        nx / nu: sizes of x (6 + nq) and u (nj + 3 nc).
    """

    def __init__(self, kin: SymbolicKinematics, contact_frames):
        self.kin = kin
        self.contact_frames = tuple(contact_frames)
        self.nc = len(self.contact_frames)
        self.nj = kin.nj
        self.nq = kin.nq
        self.nx = 6 + kin.nq
        self.nu = kin.nj + 3 * self.nc
        self.mass = kin.mass
        q = kin.q
        self._com = kin.com
        self._cmm = kin.centroidal_map()
        self._contacts = [kin.frame_placement(n)[1] for n in self.contact_frames]
        self._base_velocity = self._build_base_velocity()
        self.f_points = ca.Function("points", [q], [self._com, ca.horzcat(*self._contacts)])

    def _build_base_velocity(self) -> ca.Function:
        """(h, q, v_j) -> v_b (6,) in the base frame, A_b inverted in closed form."""
        kin = self.kin
        h = ca.SX.sym("h", 6)
        vj = ca.SX.sym("vj", self.nj)
        rb = quat_to_rotation(kin.q[3:7])
        hb = h - self._cmm[:, 6:] @ vj
        # A_b's angular block is I_c R_b: read I_c from it instead of summing inertias again.
        inertia_com = self._cmm[3:6, 3:6] @ rb.T
        omega_world = inverse_3x3(inertia_com) @ hb[3:6]
        v_lin_world = hb[0:3] / self.mass - ca.cross(omega_world, self._com - kin.q[0:3])
        vb = ca.vertcat(rb.T @ v_lin_world, rb.T @ omega_world)
        return ca.Function("base_velocity", [h, kin.q, vj], [vb])

    def split(self, x, u):
        """(h, q, v_j, forces as a 3 x nc matrix) from x and u."""
        forces = ca.reshape(u[self.nj:], 3, self.nc)
        return x[0:6], x[6:], u[0:self.nj], forces

    def momentum_rate(self, q, forces):
        """ḣ (6,): net force plus weight, and moment of the contact forces about the CoM."""
        com, points = self.f_points(q)
        lin = self.mass * ca.DM(GRAVITY)
        ang = 0
        for c in range(self.nc):
            lin = lin + forces[:, c]
            ang = ang + ca.cross(points[:, c] - com, forces[:, c])
        return ca.vertcat(lin, ang)

    def velocity(self, h, q, vj):
        """Generalised velocity v = [v_b, v_j] (nv,) consistent with momentum h."""
        return ca.vertcat(self._base_velocity(h, q, vj), vj)

    def continuous(self, x, u):
        """ẋ = f(x, u) with the quaternion derivative ½ quat ⊗ [ω, 0] (x, y, z, w)."""
        h, q, vj, forces = self.split(x, u)
        v = self.velocity(h, q, vj)
        rb = quat_to_rotation(q[3:7])
        quat_dot = 0.5 * quat_multiply(q[3:7], ca.vertcat(v[3:6], 0))
        return ca.vertcat(self.momentum_rate(q, forces), rb @ v[0:3], quat_dot, vj)

    def discrete(self, x, u, dt, semi_implicit: bool = False):
        """x⁺ after one step of dt (s): explicit Euler, quaternion on the manifold."""
        h, q, vj, forces = self.split(x, u)
        h_next = h + dt * self.momentum_rate(q, forces)
        v = self.velocity(h_next if semi_implicit else h, q, vj)
        return ca.vertcat(h_next, integrate_configuration(q, v * dt))


def integrate_configuration(q, dv):
    """``q ⊕ dv`` for the free-flyer configuration: position += R dv_lin (world), quaternion
    ⊗= exp(dv_ang) (base frame, renormalised), joints += dv_j."""
    rb = quat_to_rotation(q[3:7])
    quat = quat_multiply(q[3:7], quat_exp(dv[3:6]))
    quat = quat / ca.norm_2(quat)
    return ca.vertcat(q[0:3] + rb @ dv[0:3], quat, q[7:] + dv[6:])


def tangent_add(x, dx):
    """Chart of the OCP: ``x ⊕ dx`` with dx = [δh (6), δp (world, 3), δθ (base, 3), δq_j].

    The rotation uses ``normalize(quat ⊗ [δθ/2, 1])``, whose inverse is rational
    (``tangent_diff``); both are smooth and exact inverses of each other.
    """
    quat = quat_multiply(x[9:13], ca.vertcat(0.5 * dx[9:12], 1.0))
    quat = quat / ca.norm_2(quat)
    return ca.vertcat(x[0:6] + dx[0:6], x[6:9] + dx[6:9], quat, x[13:] + dx[12:])


def tangent_diff(x, x_ref):
    """``x ⊖ x_ref``, the inverse of :func:`tangent_add` (assumes a rotation under 180°)."""
    rel = quat_multiply(quat_conjugate(x_ref[9:13]), x[9:13])
    return ca.vertcat(x[0:6] - x_ref[0:6], x[6:9] - x_ref[6:9], 2.0 * rel[0:3] / rel[3],
                      x[13:] - x_ref[13:])


def rotation_error(quat, quat_ref):
    """Small-angle rotation vector (rad, body axes) from quat_ref to quat."""
    rel = quat_multiply(quat_conjugate(quat_ref), quat)
    return 2.0 * rel[0:3] * ca.sign(rel[3] + 1e-12)


__all__ = [
    "GRAVITY",
    "CentroidalDynamics",
    "integrate_configuration",
    "quat_exp",
    "quat_multiply",
    "rotation_error",
    "skew",
    "tangent_add",
    "tangent_diff",
]
