"""Names and files of the NAO description (``urdf/nao.urdf``).

NAO's two hip yaw-pitch joints are driven by one motor: the URDF declares
``RHipYawPitch`` as a mimic of ``LHipYawPitch``, and the robot's interface (and so
``/joint_states`` and every command) carries the 25 motor joints of ``MOTOR_JOINTS``.
"""

from __future__ import annotations

import importlib.resources
import pathlib

LEG_JOINTS: tuple[str, ...] = tuple(
    f"{s}{j}" for s in "LR"
    for j in ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
)
ARM_JOINTS: tuple[str, ...] = tuple(
    f"{s}{j}" for s in "LR"
    for j in ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw", "Hand")
)
HEAD_JOINTS: tuple[str, ...] = ("HeadYaw", "HeadPitch")

#: Joints coupled to another joint, mapped to the joint they follow (multiplier 1).
MIMIC_JOINTS: dict[str, str] = {"RHipYawPitch": "LHipYawPitch"}

#: All 26 revolute joints of the URDF.
URDF_JOINTS: tuple[str, ...] = HEAD_JOINTS + LEG_JOINTS + ARM_JOINTS

#: The 25 motor joints NAO exposes, in NAOqi's body order (head, left arm, left leg,
#: right leg, right arm); the right hip yaw-pitch is the left one's motor.
MOTOR_JOINTS: tuple[str, ...] = (
    HEAD_JOINTS
    + ARM_JOINTS[:6]
    + LEG_JOINTS[:6]
    + tuple(j for j in LEG_JOINTS[6:] if j not in MIMIC_JOINTS)
    + ARM_JOINTS[6:]
)

SOLE_FRAMES: tuple[str, str] = ("l_sole", "r_sole")
CORNER_TAGS: tuple[str, ...] = ("front_left", "front_right", "back_left", "back_right")
#: Sole-corner contact frames per sole, in CORNER_TAGS order.
CORNER_FRAMES: dict[str, tuple[str, ...]] = {
    sole: tuple(f"{sole}_{tag}" for tag in CORNER_TAGS) for sole in SOLE_FRAMES
}
#: FSR frames per sole (front left, front right, rear left, rear right).
FSR_FRAMES: dict[str, tuple[str, ...]] = {
    "l_sole": ("LFsrFL_frame", "LFsrFR_frame", "LFsrRL_frame", "LFsrRR_frame"),
    "r_sole": ("RFsrFL_frame", "RFsrFR_frame", "RFsrRL_frame", "RFsrRR_frame"),
}
#: IMU frame, at the accelerometer, axes aligned with the torso.
IMU_FRAME = "imu_link"
BASE_LINK = "torso"


def urdf_path() -> pathlib.Path:
    """Path of the installed ``nao.urdf``."""
    return pathlib.Path(str(importlib.resources.files("nao_locomotion.model") / "nao.urdf"))


def urdf_text() -> str:
    """The URDF as a string (what ``/robot_description`` carries)."""
    return urdf_path().read_text()
