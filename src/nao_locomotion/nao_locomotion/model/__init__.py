"""The NAO H25 V5 description shared by the whole stack."""

from nao_locomotion.model.nao_description import (
    ARM_JOINTS,
    CORNER_FRAMES,
    FSR_FRAMES,
    IMU_FRAME,
    LEG_JOINTS,
    MIMIC_JOINTS,
    MOTOR_JOINTS,
    SOLE_FRAMES,
    URDF_JOINTS,
    urdf_path,
    urdf_text,
)
from nao_locomotion.model.robot_model import (
    NOMINAL_JOINT_ANGLES,
    RobotModel,
    joint_limits,
    load_robot_model,
)

__all__ = [
    "ARM_JOINTS",
    "CORNER_FRAMES",
    "FSR_FRAMES",
    "IMU_FRAME",
    "LEG_JOINTS",
    "MIMIC_JOINTS",
    "MOTOR_JOINTS",
    "NOMINAL_JOINT_ANGLES",
    "SOLE_FRAMES",
    "URDF_JOINTS",
    "RobotModel",
    "joint_limits",
    "load_robot_model",
    "urdf_path",
    "urdf_text",
]
