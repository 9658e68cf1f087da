"""Launch the NAO stack on a full ROS 2 Jazzy install (what `bringup` does without ROS CLI).

    ros2 launch nao_bringup nao_stack.launch.py                       # wall clock
    ros2 launch nao_bringup nao_stack.launch.py lockstep:=true record:=true

The nodes and their per-pacing overrides come from ``nao_bringup.stack_layout``, the
same function ``bringup`` uses; each node gets its YAML files (its own, then the stack
timing) from this package's share/config.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch_ros.actions import Node

from nao_bringup.stack_layout import (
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
    return [Node(package=n.package, executable=n.executable, name=n.executable,
                 output="screen",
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
        DeclareLaunchArgument("bag_dir", default_value="runs/launch",
                              description="bag directory of the recording"),
        OpaqueFunction(function=_nodes),
    ])
