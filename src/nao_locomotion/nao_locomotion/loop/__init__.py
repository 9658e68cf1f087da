"""The closed loop composed from the core: what the nodes do, in one process.

``mpc_observation`` is the estimate-to-MPC-state step the ``centroidal_mpc`` node uses;
``StackLoop`` runs simulator, estimator, gait scheduler and MPC in sim-time lockstep
without ROS, for scenario runs and tuning.
"""

from nao_locomotion.loop.mpc_observation import mpc_observation
from nao_locomotion.loop.schedule_alignment import align_schedule
from nao_locomotion.loop.stack_loop import LoopParams, StackLoop, TickRecord

__all__ = ["LoopParams", "StackLoop", "TickRecord", "align_schedule", "mpc_observation"]
