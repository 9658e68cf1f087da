"""The pinocchio model of NAO with a free-flyer base, and its nominal standing pose.

Configuration ``q = [p_base (m, world), quat_base (x, y, z, w), q_j (rad)]`` with the
26 URDF joints in pinocchio's order; velocity ``v = [v_base (m/s, local), w_base
(rad/s, local), v_j (rad/s)]``, as pinocchio's free flyer defines them. The world
frame is z-up with the floor at z = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nao_locomotion.model.nao_description import (
    BASE_LINK,
    MIMIC_JOINTS,
    MOTOR_JOINTS,
    SOLE_FRAMES,
    urdf_path,
)

#: Nominal standing pose (rad): knees bent, soles flat, arms down beside the body.
#: Ankle pitch closes the leg chain so the sole stays parallel to the torso.
_HIP_PITCH = math.radians(-21.3)
_KNEE = math.radians(49.0)
NOMINAL_JOINT_ANGLES: dict[str, float] = {
    **{f"{s}HipPitch": _HIP_PITCH for s in "LR"},
    **{f"{s}KneePitch": _KNEE for s in "LR"},
    **{f"{s}AnklePitch": -(_HIP_PITCH + _KNEE) for s in "LR"},
    **{f"{s}ShoulderPitch": math.radians(90.0) for s in "LR"},
    "LShoulderRoll": math.radians(5.0),
    "RShoulderRoll": math.radians(-5.0),
    # NAO's elbow roll stops at 88.5 deg; 86 deg keeps the arm off the limit.
    "LElbowRoll": math.radians(-86.0),
    "RElbowRoll": math.radians(86.0),
}


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in pinocchio's joint order: rad, rad/s, N·m."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


class RobotModel:
    """NAO's pinocchio model with name-to-index helpers.

    Attributes:
        model: pinocchio model, free-flyer root named ``root_joint``.
        joint_names: the 26 actuated URDF joints in pinocchio's order.
        q_index / v_index: joint name -> index in q / v.
    """

    def __init__(self, model: pin.Model):
        self.model = model
        self.joint_names: tuple[str, ...] = tuple(model.names[2:])
        self.q_index = {n: model.joints[model.getJointId(n)].idx_q for n in self.joint_names}
        self.v_index = {n: model.joints[model.getJointId(n)].idx_v for n in self.joint_names}
        self.mass = float(sum(inertia.mass for inertia in model.inertias))
        self._nominal_q = self._standing_configuration()

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    def frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise KeyError(f"no frame {name!r} in the NAO model")
        return self.model.getFrameId(name)

    def joint_vector(self, values: dict[str, float], default: float = 0.0) -> np.ndarray:
        """Joint-space vector (26,) in pinocchio's order from a name -> value map."""
        return np.array([values.get(n, default) for n in self.joint_names])

    def expand_motor(self, motor_values: dict[str, float]) -> dict[str, float]:
        """Map the 25 motor joints to the 26 URDF joints (mimic joints copy their motor)."""
        out = dict(motor_values)
        for follower, leader in MIMIC_JOINTS.items():
            if leader in out:
                out[follower] = out[leader]
        return out

    def nominal_configuration(self) -> np.ndarray:
        """Standing configuration q (nq,): nominal joints, soles flat on z = 0.

        The base sits above the midpoint of the soles, level, at the height that puts
        the lower sole on the floor. A fresh copy each call (computed once).
        """
        return self._nominal_q.copy()

    def _standing_configuration(self) -> np.ndarray:
        q = pin.neutral(self.model)
        for name, angle in NOMINAL_JOINT_ANGLES.items():
            q[self.q_index[name]] = angle
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        soles = [data.oMf[self.frame_id(f)].translation for f in SOLE_FRAMES]
        q[0:2] -= 0.5 * (soles[0][:2] + soles[1][:2])
        q[2] = -min(s[2] for s in soles)
        return q


def joint_limits(robot: RobotModel) -> JointLimits:
    """Position, velocity and effort limits of the 26 joints from the URDF."""
    m = robot.model
    iq = [robot.q_index[n] for n in robot.joint_names]
    iv = [robot.v_index[n] for n in robot.joint_names]
    return JointLimits(
        lower=np.asarray(m.lowerPositionLimit)[iq].copy(),
        upper=np.asarray(m.upperPositionLimit)[iq].copy(),
        velocity=np.asarray(m.velocityLimit)[iv].copy(),
        effort=np.asarray(m.effortLimit)[iv].copy(),
    )


def load_robot_model() -> RobotModel:
    """Load ``nao.urdf`` with a free-flyer base (mimic joints kept as joints)."""
    model = pin.buildModelFromUrdf(str(urdf_path()), pin.JointModelFreeFlyer())
    if model.names[1] != "root_joint" or not model.existFrame(BASE_LINK):
        raise RuntimeError("unexpected NAO model structure")
    missing = set(MOTOR_JOINTS) - set(model.names)
    if missing:
        raise RuntimeError(f"NAO model lacks joints {sorted(missing)}")
    return RobotModel(model)
