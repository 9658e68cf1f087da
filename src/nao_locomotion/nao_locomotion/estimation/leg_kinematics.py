"""Leg kinematics for the estimator: soles relative to the torso from measured joints.

Forward kinematics (pinocchio) of the sole frames with the base fixed at the origin:
the sole position in the torso frame and its velocity relative to the torso due to the
joint velocities, both in torso axes. Only the leg joints matter; the others are left
at zero. Joint values arrive by name (the 25 motor joints of ``/joint_states``); the
mimic joint RHipYawPitch takes LHipYawPitch's value.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from nao_locomotion.model import (
    CORNER_FRAMES,
    IMU_FRAME,
    LEG_JOINTS,
    MIMIC_JOINTS,
    SOLE_FRAMES,
    RobotModel,
)

#: Leg joints a measurement must carry (the mimic joint follows its leader).
REQUIRED_JOINTS: tuple[str, ...] = tuple(j for j in LEG_JOINTS if j not in MIMIC_JOINTS)


class MissingJointsError(ValueError):
    """A joint measurement lacks leg joints the kinematics needs."""


class LegKinematics:
    """Sole positions and velocities relative to the torso, torso axes."""

    def __init__(self, robot: RobotModel):
        self.robot = robot
        self._data = robot.model.createData()
        self._q = pin.neutral(robot.model)
        self._q[:7] = [0, 0, 0, 0, 0, 0, 1]
        self._v = np.zeros(robot.nv)
        self._sole_ids = [robot.frame_id(f) for f in SOLE_FRAMES]
        # Sole outline (x, y bounds in each sole frame) from the corner frames.
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, pin.neutral(robot.model))
        corners = [np.array([(data.oMf[self._sole_ids[k]].actInv(
            data.oMf[robot.frame_id(c)])).translation[:2] for c in CORNER_FRAMES[sole]])
            for k, sole in enumerate(SOLE_FRAMES)]
        self.sole_lower = np.array([c.min(axis=0) for c in corners])
        self.sole_upper = np.array([c.max(axis=0) for c in corners])
        imu = robot.model.frames[robot.frame_id(IMU_FRAME)]
        # The IMU is fixed on the torso (the root joint's body).
        self.R_torso_imu = np.array(imu.placement.rotation)
        self._index_cache: dict[tuple[str, ...], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def _indices(self, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        key = tuple(names)
        cached = self._index_cache.get(key)
        if cached is not None:
            return cached
        where = {n: i for i, n in enumerate(key)}
        missing = [j for j in REQUIRED_JOINTS if j not in where]
        if missing:
            raise MissingJointsError(f"joint measurement lacks {missing}")
        src, iq, iv = [], [], []
        for joint in LEG_JOINTS:
            src.append(where[MIMIC_JOINTS.get(joint, joint)])
            iq.append(self.robot.q_index[joint])
            iv.append(self.robot.v_index[joint])
        cached = (np.array(src), np.array(iq), np.array(iv))
        self._index_cache[key] = cached
        return cached

    def soles(self, names: Sequence[str], positions: np.ndarray,
              velocities: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Sole positions (2, 3) (m) and velocities (2, 3) (m/s) relative to the torso.

        Both in torso axes. ``velocities`` None gives zero relative velocities.

        Raises:
            MissingJointsError: when a required leg joint is absent from ``names``.
        """
        pos, vel, _, _ = self.sole_motion(names, positions, velocities)
        return pos, vel

    def sole_motion(self, names: Sequence[str], positions: np.ndarray,
                    velocities: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Sole frames relative to the torso, torso axes.

        Returns:
            positions (2, 3) m, linear velocities (2, 3) m/s, rotations (2, 3, 3)
            (sole axes -> torso axes), angular velocities (2, 3) rad/s.
        """
        src, iq, iv = self._indices(names)
        self._q[iq] = np.asarray(positions, dtype=float)[src]
        self._v[:] = 0.0
        if velocities is not None:
            self._v[iv] = np.asarray(velocities, dtype=float)[src]
        model, data = self.robot.model, self._data
        pin.forwardKinematics(model, data, self._q, self._v)
        pos = np.empty((2, 3))
        vel = np.empty((2, 3))
        rot = np.empty((2, 3, 3))
        ang = np.empty((2, 3))
        for k, fid in enumerate(self._sole_ids):
            placement = pin.updateFramePlacement(model, data, fid)
            pos[k] = placement.translation
            rot[k] = placement.rotation
            twist = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            vel[k] = twist.linear
            ang[k] = twist.angular
        return pos, vel, rot, ang
