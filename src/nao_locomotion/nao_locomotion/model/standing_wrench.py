"""The standing weight split: half of m·g on each sole, at its corner centroid.

What a controller commands when it has nothing better (a safe stance): each sole carries
half the weight, its centre of pressure at the centroid of its four corner contact
points (where the MPC's even corner split puts it), so the ankles are not loaded with a
moment the posture does not need.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from nao_locomotion.model.nao_description import CORNER_FRAMES, SOLE_FRAMES
from nao_locomotion.model.robot_model import RobotModel


def even_sole_wrenches(robot: RobotModel, q: np.ndarray, gravity: float = 9.81) -> np.ndarray:
    """(2, 6) sole wrenches on the robot [force N, torque N·m], left then right, each in
    its sole frame with the torque about the sole origin, for configuration ``q``."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    force = np.array([0.0, 0.0, 0.5 * robot.mass * gravity])
    wrench = np.zeros((2, 6))
    for i, sole in enumerate(SOLE_FRAMES):
        frame = data.oMf[robot.frame_id(sole)]
        centre = np.mean([frame.actInv(data.oMf[robot.frame_id(c)]).translation
                          for c in CORNER_FRAMES[sole]], axis=0)
        wrench[i] = np.r_[force, np.cross(centre, force)]
    return wrench
