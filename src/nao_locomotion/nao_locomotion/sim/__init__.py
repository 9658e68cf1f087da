"""The MuJoCo-simulated NAO (ROS-free): model, sensors, low level, simulator, renderer."""

from nao_locomotion.sim.commands import CommandError, JointPlan, PlanSample, SoleWrenchCommand
from nao_locomotion.sim.low_level import JointState, LowLevelController, LowLevelParams
from nao_locomotion.sim.mujoco_model import ModelOptions, NaoMjModel
from nao_locomotion.sim.simulator import ImuNoise, Observation, SimParams, Simulator

__all__ = [
    "CommandError",
    "ImuNoise",
    "JointPlan",
    "JointState",
    "LowLevelController",
    "LowLevelParams",
    "ModelOptions",
    "NaoMjModel",
    "Observation",
    "PlanSample",
    "SimParams",
    "Simulator",
    "SoleWrenchCommand",
]
