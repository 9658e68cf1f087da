"""The closed loop composed from the core: what the nodes do, in one process.

``MpcTick`` is the MPC's control tick (safe states, latency compensation, the solve) that
the ``centroidal_mpc`` node and ``StackLoop`` both run; ``StackLoop`` runs simulator,
estimator, gait scheduler and that tick in sim-time lockstep without ROS, for scenario
runs and tuning.
"""

from nao_locomotion.loop.mpc_observation import mpc_observation
from nao_locomotion.loop.mpc_tick import MpcTick
from nao_locomotion.loop.stack_loop import LoopParams, StackLoop, TickRecord

__all__ = ["LoopParams", "MpcTick", "StackLoop", "TickRecord", "mpc_observation"]
