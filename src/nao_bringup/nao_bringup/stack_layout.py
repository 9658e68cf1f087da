"""The stack's nodes and their per-pacing overrides: the one policy ``bringup`` and the
launch file (``launch/nao_stack.launch.py``) both start from.

Every stack node gets its YAML from ``config/``, then ``config/stack_timing.yaml`` (the
control period and MPC horizon they share) and, on top, the overrides of the pacing:

* ``wall`` (the default, what a robot has, and what the shipped YAMLs are for): the
  simulator on the pure wall clock; the MPC plans over the latency it measures
  (``compensate_latency``); the estimator keeps a shallow sensor queue, so a node that
  falls behind drops old samples instead of fusing a growing backlog.
* ``bounded`` (``max_controller_lag`` >= 0): real time, but the world never runs more
  than that past the newest answered tick; the MPC compensates unless the bound is 0;
  the estimator's queue is deep (the simulator may send a burst after a wait).
* ``lockstep``: the simulator waits for the controller every control period (tests,
  reproducible scenarios); nothing predicts, the estimator's queue is deep.

All but the simulator run on sim time. Whatever the pacing, the estimator integrates yaw
from the gyro when the simulator's IMU gives none (its ``nao`` profile, as NAO's IMU):
:func:`imu_measures_yaw` reads that from the simulator's YAML. Every node but the
simulator is respawned when it dies (``bringup``'s back-off starts at ``RESPAWN_DELAY``,
launch's ``respawn_delay`` is that delay); the simulator is the robot, and its death
ends the run.
"""

from __future__ import annotations

import pathlib
from dataclasses import dataclass, field
from typing import Any

from nao_locomotion.parameters import build, load_yaml
from nao_locomotion.sim.profiles import sim_profile
from nao_locomotion.sim.simulator import SimParams

#: (package, executable) of the closed-loop stack, in start order.
STACK = (
    ("nao_sim_bridge", "mujoco_sim"),
    ("nao_mpc_ros", "state_estimator"),
    ("nao_mpc_ros", "gait_scheduler"),
    ("nao_mpc_ros", "centroidal_mpc"),
)
#: The timing file every stack node reads after its own YAML: rcl ranks a parameter file's
#: sections by first appearance, and the ``/**`` section (this file and every ``-p``
#: override) must rank after the node's, or the node's YAML would override the ``-p``.
TIMING_CONFIG = "stack_timing.yaml"
#: Nodes whose death ends the run rather than being respawned.
ENDS_THE_RUN = ("mujoco_sim",)
#: First delay between a node's death and its restart (s, wall clock).
RESPAWN_DELAY = 0.5
#: Sensor history of the estimator where the simulator may wait and send bursts [messages].
BURST_SENSOR_QUEUE = 500


@dataclass(frozen=True)
class Pacing:
    """``lockstep``, or real time with ``max_controller_lag`` (s; -1 = pure wall clock)."""

    lockstep: bool = False
    max_controller_lag: float = -1.0

    @property
    def name(self) -> str:
        if self.lockstep:
            return "lockstep"
        return "wall" if self.max_controller_lag < 0.0 else "bounded"


@dataclass(frozen=True)
class NodeLaunch:
    """One node to start: its package, executable (= node name, = YAML name), overrides;
    ``shares_timing``: it reads the stack timing too."""

    package: str
    executable: str
    overrides: dict[str, Any] = field(default_factory=dict)
    shares_timing: bool = True

    @property
    def respawn(self) -> bool:
        """Whether a supervisor restarts it when it dies."""
        return self.executable not in ENDS_THE_RUN

    @property
    def config_name(self) -> str:
        return f"{self.executable}.yaml"

    @property
    def config_names(self) -> tuple[str, ...]:
        """Its parameter files in ``config/``, in the order they must be given."""
        return (self.config_name, TIMING_CONFIG) if self.shares_timing else (self.config_name,)


def imu_measures_yaw(config_dir: str | pathlib.Path) -> bool:
    """Whether the simulator configured in ``config_dir``/mujoco_sim.yaml (its profile
    applied) has an IMU orientation with yaw."""
    values = load_yaml(pathlib.Path(config_dir) / "mujoco_sim.yaml", "mujoco_sim")
    sim = sim_profile(values.get("profile", "ideal"), build(SimParams, values))
    return sim.imu.measures_yaw


def node_overrides(name: str, pacing: Pacing, imu_yaw: bool = True) -> dict[str, Any]:
    """Parameters ``name`` gets on top of its YAML under ``pacing``; ``imu_yaw``: the
    simulator's IMU gives yaw (else the estimator integrates it from the gyro)."""
    realtime = not pacing.lockstep
    if name == "mujoco_sim":
        out: dict[str, Any] = {"pacing": "lockstep" if pacing.lockstep else "realtime"}
        if realtime:
            out["max_controller_lag"] = float(pacing.max_controller_lag)
        return out
    out = {"use_sim_time": True}
    # The YAMLs are those of the wall clock. Without a latency (lockstep, or real time
    # bounded to zero lag) the MPC must not predict, nor prepare ticks ahead; wherever
    # the simulator may wait, it sends a backlog in a burst that the estimator must not
    # drop.
    if name == "centroidal_mpc" and (pacing.lockstep or pacing.max_controller_lag == 0.0):
        out["compensate_latency"] = False
        out["real_time_iteration"] = False
    if name == "state_estimator" and (pacing.lockstep or pacing.max_controller_lag >= 0.0):
        out["sensor_queue_depth"] = BURST_SENSOR_QUEUE
    if name == "state_estimator" and not imu_yaw:
        out["yaw_source"] = "gyro"
    return out


def stack_nodes(pacing: Pacing, sim_only: bool = False,
                imu_yaw: bool = True) -> list[NodeLaunch]:
    """The nodes of a run, in start order (the simulator alone with ``sim_only``);
    ``imu_yaw``: see :func:`node_overrides` (:func:`imu_measures_yaw` of the configs)."""
    nodes = STACK[:1] if sim_only else STACK
    return [NodeLaunch(pkg, exe, node_overrides(exe, pacing, imu_yaw)) for pkg, exe in nodes]


def viewer_nodes(foxglove: bool = False, port: int | None = None) -> list[NodeLaunch]:
    """``tf_publisher`` (the transform tree) and, with ``foxglove``, ``foxglove_bridge``
    (on ``port`` if given). Neither uses sim time: they never read /clock."""
    nodes = [NodeLaunch("nao_recording", "tf_publisher")]
    if foxglove:
        nodes.append(NodeLaunch("nao_recording", "foxglove_bridge",
                                {} if port is None else {"port": int(port)}))
    return nodes


def recorder_node(bag_dir: str) -> NodeLaunch:
    return NodeLaunch("nao_recording", "recorder",
                      {"use_sim_time": True, "output_dir": str(bag_dir)}, shares_timing=False)


def ros_args(overrides: dict[str, Any]) -> list[str]:
    """``-p name:=value`` arguments (YAML spelling of booleans and lists)."""
    out = []
    for key, value in overrides.items():
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, (list, tuple)):
            text = "[" + ", ".join(str(v) for v in value) + "]"
        else:
            text = str(value)
        out += ["-p", f"{key}:={text}"]
    return out
