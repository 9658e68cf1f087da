"""The posture that ends a step where it is: swing sole down beside, torso over both.

For the onboard fallback's ``step_down`` mode. From the measured joint angles and torso
orientation (the robot's own sensors), with pinocchio forward kinematics:

* the stance sole is the lower one; the floor is at its height;
* the swing sole comes straight down to the floor where it is (same x, y and heading),
  flat; the stance sole stays, made flat;
* the torso goes level, at the standing pose's height above the soles, heading between
  theirs, horizontally ``centering`` of the way from where it is to over the soles'
  midpoint (0: it stays, the step ends under the body as it is; 1: centred).

The leg joints that give both soles those placements relative to the torso come from a
damped least-squares inverse kinematics (the two legs share ``LHipYawPitch``, so 11
joints for 12 constraints: the least-squares compromise). Arms and head keep the
standing pose. Everything is in the torso's gravity-aligned frame at the trip; angles
(rad), lengths (m).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from nao_locomotion.model.nao_description import MIMIC_JOINTS, MOTOR_JOINTS, SOLE_FRAMES
from nao_locomotion.model.robot_model import RobotModel, joint_limits

LEG_JOINTS = tuple(n for n in MOTOR_JOINTS if n[1:].startswith(("Hip", "Knee", "Ankle")))
ITERATIONS = 50
DAMPING = 1e-4
TOLERANCE = 1e-6


def _yaw(rotation: np.ndarray) -> float:
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))


def _level(yaw: float, position: np.ndarray | list[float]) -> pin.SE3:
    return pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, yaw), np.asarray(position, dtype=float))


class StepDownPosture:
    """``posture(q_motor, base_quat_xyzw)``: the step-down posture (25,) in MOTOR_JOINTS
    order (see the module docstring)."""

    def __init__(self, robot: RobotModel, standing: np.ndarray, centering: float = 0.0):
        self.robot = robot
        self.centering = centering
        self.model = robot.model
        self.data = self.model.createData()
        self.standing = standing.copy()
        self._soles = [robot.frame_id(s) for s in SOLE_FRAMES]
        self._motor_q = [robot.q_index[n] for n in MOTOR_JOINTS]
        self._mimic = [(robot.q_index[f], MOTOR_JOINTS.index(m))
                       for f, m in MIMIC_JOINTS.items()]
        self._leg = [MOTOR_JOINTS.index(n) for n in LEG_JOINTS]
        self._others = [i for i in range(len(MOTOR_JOINTS)) if i not in self._leg]
        limits = joint_limits(robot)
        names = list(robot.joint_names)
        self._lower = limits.lower[[names.index(n) for n in LEG_JOINTS]]
        self._upper = limits.upper[[names.index(n) for n in LEG_JOINTS]]
        self._leg_v = [robot.v_index[n] for n in LEG_JOINTS]
        self._mimic_v = [(robot.v_index[f], LEG_JOINTS.index(m))
                         for f, m in MIMIC_JOINTS.items() if m in LEG_JOINTS]
        nominal = self._soles_in_torso(standing, np.array([0.0, 0.0, 0.0, 1.0]))
        self.height = -float(np.mean([s.translation[2] for s in nominal]))

    def _configuration(self, q_motor: np.ndarray, quat_xyzw) -> np.ndarray:
        q = pin.neutral(self.model)
        q[3:7] = quat_xyzw
        q[self._motor_q] = q_motor
        for iq, m in self._mimic:
            q[iq] = q_motor[m]
        return q

    def _soles_in_torso(self, q_motor: np.ndarray, quat_xyzw) -> list[pin.SE3]:
        """Sole placements in the torso-origin, world-aligned frame."""
        pin.framesForwardKinematics(self.model, self.data, self._configuration(q_motor, quat_xyzw))
        return [self.data.oMf[i].copy() for i in self._soles]

    def targets(self, q_motor: np.ndarray, quat_xyzw) -> list[pin.SE3]:
        """Where the soles should be relative to the level torso of the safe posture."""
        soles = self._soles_in_torso(q_motor, quat_xyzw)
        floor = min(s.translation[2] for s in soles)
        placed = [_level(_yaw(s.rotation), [*s.translation[:2], floor]) for s in soles]
        yaws = [_yaw(s.rotation) for s in placed]
        heading = float(np.arctan2(np.mean(np.sin(yaws)), np.mean(np.cos(yaws))))
        middle = 0.5 * (placed[0].translation[:2] + placed[1].translation[:2])
        x, y = self.centering * middle  # the torso is at the origin now
        torso = _level(heading, [x, y, floor + self.height])
        return [torso.actInv(s) for s in placed]

    def __call__(self, q_motor: np.ndarray, quat_xyzw) -> np.ndarray:
        goals = self.targets(q_motor, quat_xyzw)
        level = np.array([0.0, 0.0, 0.0, 1.0])
        q = np.array(q_motor, dtype=float)
        q[self._others] = self.standing[self._others]
        for _ in range(ITERATIONS):
            config = self._configuration(q, level)
            pin.computeJointJacobians(self.model, self.data, config)
            pin.updateFramePlacements(self.model, self.data)
            errors, rows = [], []
            for frame, goal in zip(self._soles, goals, strict=True):
                current = self.data.oMf[frame]
                errors.append(pin.log6(current.actInv(goal)).vector)
                jac = pin.getFrameJacobian(self.model, self.data, frame, pin.LOCAL)
                cols = jac[:, self._leg_v].copy()
                for iv, k in self._mimic_v:
                    cols[:, k] += jac[:, iv]
                rows.append(cols)
            error, jac = np.concatenate(errors), np.vstack(rows)
            if float(error @ error) < TOLERANCE ** 2:
                break
            step = np.linalg.solve(jac.T @ jac + DAMPING * np.eye(jac.shape[1]), jac.T @ error)
            q[self._leg] = np.clip(q[self._leg] + step, self._lower, self._upper)
        return q
