"""Launch the NAO stack on a full ROS 2 Jazzy install (what `bringup` does without ROS CLI).

    ros2 launch nao_bringup nao_stack.launch.py                       # wall clock
    ros2 launch nao_bringup nao_stack.launch.py lockstep:=true record:=true

The nodes and their per-pacing overrides come from ``nao_bringup.stack_layout``, the
same function ``bringup`` uses; each node gets its YAML files (its own, then the stack
timing) from this package's share/config. Every node but the simulator is respawned
``RESPAWN_DELAY`` after it dies (``bringup`` backs off from there); the recorder too under
``bringup``, which gives a restarted recorder a new bag directory, but not here: launch
restarts a node with the same command line, and a recorder refuses a bag directory that
already holds a bag (a dead recorder stays down). The simulator's death shuts the
launch down, and with ``respawn:=false`` any node's does, as ``bringup --no-respawn``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, Shutdown
from launch_ros.actions import Node

from nao_bringup.stack_layout import (
    RESPAWN_DELAY,
    Pacing,
    imu_measures_yaw,
    recorder_node,
    stack_nodes,
    viewer_nodes,
)


def _nodes(context):
    config = os.path.join(get_package_share_directory("nao_bringup"), "config")
    arg = context.launch_configurations
    pacing = Pacing(arg["lockstep"] == "true", float(arg["max_controller_lag"]))
    # The TF tree; foxglove_bridge is apt's.
    nodes = stack_nodes(pacing, imu_yaw=imu_measures_yaw(config)) + viewer_nodes()
    if arg["record"] == "true":
        nodes.insert(0, recorder_node(arg["bag_dir"]))
    respawn = arg["respawn"] == "true"
    return [Node(package=n.package, executable=n.executable, name=n.executable,
                 output="screen", respawn=respawn and n.respawn and n.executable != "recorder",
                 respawn_delay=RESPAWN_DELAY,
                 on_exit=None if respawn and n.respawn
                 else Shutdown(reason=f"{n.executable} exited"),
                 parameters=[*(os.path.join(config, c) for c in n.config_names), n.overrides])
            for n in nodes]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("lockstep", default_value="false",
                              description="simulator waits for the controller every period"),
        DeclareLaunchArgument("max_controller_lag", default_value="-1.0",
                              description="real time: the simulator slows down rather than "
                                          "run more than this (s) past the period of the "
                                          "newest tick answered (-1.0: pure wall clock; 0: "
                                          "no latency in sim time)"),
        DeclareLaunchArgument("record", default_value="true",
                              description="record the run to an MCAP bag"),
        DeclareLaunchArgument("respawn", default_value="true",
                              description="restart a node that dies (the simulator's death "
                                          "always ends the run); false: any death ends it"),
        DeclareLaunchArgument("bag_dir", default_value="runs/launch",
                              description="bag directory of the recording"),
        OpaqueFunction(function=_nodes),
    ])
