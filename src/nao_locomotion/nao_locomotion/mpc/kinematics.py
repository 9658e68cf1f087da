"""CasADi symbolic kinematics of a (reduced) pinocchio model with a free-flyer base.

pinocchio's PyPI wheel has no ``pinocchio.casadi``, so the quantities the MPC needs are
rebuilt here as CasADi SX expressions from the numeric pinocchio model:

* placements of joints and frames in the world (forward kinematics),
* the centre of mass ``p_com(q)`` (m, world),
* the centroidal momentum matrix ``A(q)`` with ``h = A(q) v = [linear (kg m/s);
  angular about the CoM (kg m²/s)]``, world axes (pinocchio's ``computeCentroidalMap``),
* frame Jacobians in LOCAL_WORLD_ALIGNED (origin velocity and angular velocity in world
  axes).

Conventions are pinocchio's: ``q = [p_base (world), quat_base (x, y, z, w), q_j]``,
``v = [v_base (base frame), w_base (base frame), v_j]``. Only revolute joints (aligned
or unaligned axis) below the free flyer are supported, which is all NAO has.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

_AXES = {"RX": (1.0, 0.0, 0.0), "RY": (0.0, 1.0, 0.0), "RZ": (0.0, 0.0, 1.0)}


def skew(a) -> ca.SX:
    """Cross-product matrix ``[a]x`` of a 3-vector."""
    return ca.vertcat(
        ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]), ca.horzcat(-a[1], a[0], 0)
    )


def quat_to_rotation(quat) -> ca.SX:
    """Rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = quat[0], quat[1], quat[2], quat[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        ca.horzcat(2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        ca.horzcat(2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def axis_rotation(axis: np.ndarray, angle) -> ca.SX:
    """Rodrigues' formula: rotation by ``angle`` (rad) about the unit ``axis``."""
    k = ca.DM(pin.skew(np.asarray(axis, dtype=float)))
    return ca.DM.eye(3) + ca.sin(angle) * k + (1 - ca.cos(angle)) * (k @ k)


def joint_axis(joint: pin.JointModel) -> np.ndarray:
    """Unit axis (joint frame) of a revolute joint model."""
    kind = joint.shortname().replace("JointModel", "")
    if kind in _AXES:
        return np.array(_AXES[kind])
    if kind == "RevoluteUnaligned":
        return np.asarray(joint.extract().axis, dtype=float)
    raise ValueError(f"unsupported joint type {joint.shortname()}")


def reduced_model(model: pin.Model, keep_joints, q_reference: np.ndarray) -> pin.Model:
    """The model with every actuated joint outside ``keep_joints`` locked at ``q_reference``."""
    keep = set(keep_joints)
    unknown = keep - set(model.names)
    if unknown:
        raise KeyError(f"joints {sorted(unknown)} are not in the model")
    lock = [model.getJointId(n) for n in model.names[2:] if n not in keep]
    return pin.buildReducedModel(model, lock, q_reference)


@dataclass
class SymbolicKinematics:
    """SX expressions of the kinematics of ``model`` at the symbolic configuration ``q``.

    Attributes:
        model: the pinocchio model (free flyer first).
        q: SX symbol (nq,).
        mass: total mass (kg).
        com: SX (3,) centre of mass in world (m).
        rotations / positions: per joint index, SX world rotation (3x3) and origin (3,).
    """

    model: pin.Model

    def __post_init__(self):
        m = self.model
        if m.joints[1].shortname() != "JointModelFreeFlyer":
            raise ValueError("the model's first joint must be a free flyer")
        self.nq, self.nv = m.nq, m.nv
        self.nj = m.nv - 6
        self.q = ca.SX.sym("q", m.nq)
        self.mass = float(sum(inertia.mass for inertia in m.inertias))
        self._axes_local = {}
        self.rotations = {1: quat_to_rotation(self.q[3:7])}
        self.positions = {1: self.q[0:3]}
        for i in range(2, m.njoints):
            joint = m.joints[i]
            axis = joint_axis(joint)
            self._axes_local[i] = axis
            parent = m.parents[i]
            placement = m.jointPlacements[i]
            r_parent, p_parent = self.rotations[parent], self.positions[parent]
            r_fixed = r_parent @ ca.DM(placement.rotation)
            self.positions[i] = p_parent + r_parent @ ca.DM(placement.translation)
            self.rotations[i] = r_fixed @ axis_rotation(axis, self.q[joint.idx_q])
        weighted = sum(
            inertia.mass * self._body_com(i) for i, inertia in enumerate(m.inertias) if i > 0
        )
        self.com = weighted / self.mass

    def _body_com(self, i: int) -> ca.SX:
        return self.positions[i] + self.rotations[i] @ ca.DM(self.model.inertias[i].lever)

    def _point_jacobian(self, joint_id: int, point) -> tuple[ca.SX, ca.SX]:
        """Linear (3, nv) and angular (3, nv) Jacobian of a point fixed on ``joint_id``'s body.

        World axes; the base columns follow pinocchio's local free-flyer velocity.
        """
        m = self.model
        lin = ca.SX.zeros(3, self.nv)
        ang = ca.SX.zeros(3, self.nv)
        r_base, p_base = self.rotations[1], self.positions[1]
        lin[:, 0:3] = r_base
        lin[:, 3:6] = -skew(point - p_base) @ r_base
        ang[:, 3:6] = r_base
        for j in m.supports[joint_id]:
            if j < 2:
                continue
            axis_world = self.rotations[j] @ ca.DM(self._axes_local[j])
            col = m.joints[j].idx_v
            lin[:, col] = ca.cross(axis_world, point - self.positions[j])
            ang[:, col] = axis_world
        return lin, ang

    def frame_placement(self, name: str) -> tuple[ca.SX, ca.SX]:
        """World rotation (3x3) and origin (3,) of frame ``name``."""
        frame = self.model.frames[self.model.getFrameId(name)]
        parent = frame.parentJoint
        r = self.rotations[parent] @ ca.DM(frame.placement.rotation)
        p = self.positions[parent] + self.rotations[parent] @ ca.DM(frame.placement.translation)
        return r, p

    def frame_jacobian(self, name: str) -> ca.SX:
        """(6, nv) LOCAL_WORLD_ALIGNED Jacobian of frame ``name``: [linear; angular]."""
        frame = self.model.frames[self.model.getFrameId(name)]
        _, p = self.frame_placement(name)
        lin, ang = self._point_jacobian(frame.parentJoint, p)
        return ca.vertcat(lin, ang)

    def centroidal_map(self) -> ca.SX:
        """Centroidal momentum matrix A(q) (6, nv), as pinocchio's computeCentroidalMap."""
        a = ca.SX.zeros(6, self.nv)
        for i in range(1, self.model.njoints):
            inertia = self.model.inertias[i]
            c = self._body_com(i)
            lin, ang = self._point_jacobian(i, c)
            r = self.rotations[i]
            inertia_world = r @ ca.DM(inertia.inertia) @ r.T
            a[0:3, :] += inertia.mass * lin
            a[3:6, :] += inertia_world @ ang + inertia.mass * skew(c - self.com) @ lin
        return a
