"""Whole-body torque feed-forward from pinocchio: inverse dynamics minus Jᵀ·wrenches.

For a planned joint state ``(q_j, v_j, a_j)`` and commanded sole wrenches ``w_s``
(force and torque about the sole origin, sole frame, acting on the robot):

    tau = M(q) [a_b; a_j] + h(q, v) - sum_s J_s(q)ᵀ w_s        (joint rows)

where the base acceleration ``a_b`` is the one the floating-base rows make consistent
with the wrenches (``M_bb a_b = sum J_bᵀ w - h_b - M_bj a_j``): the plan says nothing
about the base, the wrenches do. The base orientation is the measured torso
orientation (it sets the direction of gravity); the base twist is taken as zero
(NAO's Coriolis terms are small and the low level has no base velocity). ``J_s`` is
pinocchio's LOCAL frame Jacobian, so ``J_sᵀ w_s`` is the generalized force of a
wrench expressed in the sole frame.

:func:`static_wrenches` gives the wrenches of standing still: the weight split
between the soles by the lever rule along the line joining them, with centres of
pressure that put the resultant under the centre of mass.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from nao_locomotion.model.nao_description import MIMIC_JOINTS, MOTOR_JOINTS, SOLE_FRAMES
from nao_locomotion.model.robot_model import RobotModel


class WholeBodyFeedforward:
    """Joint torques for a planned motion and commanded contact wrenches."""

    def __init__(self, robot: RobotModel):
        self.robot = robot
        self.model = robot.model
        self.data = self.model.createData()
        self.gravity = float(np.linalg.norm(self.model.gravity.linear))
        # MOTOR_JOINTS (25) -> pinocchio velocity index (26 joints + 6 base).
        self._motor_v = np.array([robot.v_index[n] for n in MOTOR_JOINTS])
        self._motor_q = np.array([robot.q_index[n] for n in MOTOR_JOINTS])
        self._mimic = [(robot.q_index[f], robot.v_index[f], MOTOR_JOINTS.index(m))
                       for f, m in MIMIC_JOINTS.items()]
        self._sole_ids = {s: robot.frame_id(s) for s in SOLE_FRAMES}
        self._upper6 = np.triu_indices(6, 1)
        self._lower6 = (self._upper6[1], self._upper6[0])

    def configuration(self, q_motor: np.ndarray, base_quat_xyzw) -> np.ndarray:
        """Pinocchio q (nq,) from 25 motor angles and a torso orientation (base at 0)."""
        q = pin.neutral(self.model)
        q[3:7] = base_quat_xyzw
        q[self._motor_q] = q_motor
        for iq, _, m in self._mimic:
            q[iq] = q_motor[m]
        return q

    def _velocity(self, x_motor: np.ndarray) -> np.ndarray:
        v = np.zeros(self.model.nv)
        v[self._motor_v] = x_motor
        for _, iv, m in self._mimic:
            v[iv] = x_motor[m]
        return v

    def to_motor(self, tau: np.ndarray) -> np.ndarray:
        """Generalized joint forces (nv,) -> 25 motor torques (a shared motor sums its joints)."""
        out = tau[self._motor_v].copy()
        for _, iv, m in self._mimic:
            out[m] += tau[iv]
        return out

    def torques(self, q_motor: np.ndarray, v_motor: np.ndarray, a_motor: np.ndarray,
                base_quat_xyzw, wrenches: dict[str, np.ndarray]) -> np.ndarray:
        """Motor torques (25,) in N·m (see the module docstring)."""
        m, d = self.model, self.data
        q = self.configuration(q_motor, base_quat_xyzw)
        v = self._velocity(v_motor)
        a = self._velocity(a_motor)
        # b0 = M [0; a_j] + h; crba fills the upper triangle, enough for the base rows.
        b0 = pin.rnea(m, d, q, v, a)
        M = pin.crba(m, d, q)
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        f_gen = np.zeros(m.nv)
        for sole, w in wrenches.items():
            J = pin.getFrameJacobian(m, d, self._sole_ids[sole], pin.LOCAL)
            f_gen += J.T @ w
        M_bb = M[:6, :6].copy()
        M_bb[self._lower6] = M_bb[self._upper6]
        a_b = np.linalg.solve(M_bb, f_gen[:6] - b0[:6])
        tau = b0 - f_gen
        tau[6:] += M[:6, 6:].T @ a_b
        return self.to_motor(tau)

    def static_wrenches(self, q_motor: np.ndarray, base_quat_xyzw) -> dict[str, np.ndarray]:
        """Sole wrenches (sole frame, about the sole origin) that hold the robot's weight."""
        m, d = self.model, self.data
        q = self.configuration(q_motor, base_quat_xyzw)
        com = pin.centerOfMass(m, d, q)
        pin.updateFramePlacements(m, d)
        soles = {s: d.oMf[i] for s, i in self._sole_ids.items()}
        p_l, p_r = (soles[s].translation for s in SOLE_FRAMES)
        axis = (p_r - p_l)[:2]
        span = float(axis @ axis)
        lam_r = float(np.clip((com[:2] - p_l[:2]) @ axis / span, 0.0, 1.0)) if span > 0 else 0.5
        shares = {SOLE_FRAMES[0]: 1.0 - lam_r, SOLE_FRAMES[1]: lam_r}
        # Common horizontal offset of every CoP from its sole so the resultant is under the CoM.
        offset = com[:2] - (shares[SOLE_FRAMES[0]] * p_l[:2] + lam_r * p_r[:2])
        weight = self.robot.mass * self.gravity
        out = {}
        for sole, placement in soles.items():
            f_world = np.array([0.0, 0.0, shares[sole] * weight])
            # (offset, 0) x (0, 0, f_z), written out: np.cross is slow on 3-vectors.
            torque = np.array([offset[1] * f_world[2], -offset[0] * f_world[2], 0.0])
            rot = placement.rotation
            out[sole] = np.concatenate([rot.T @ f_world, rot.T @ torque])
        return out
