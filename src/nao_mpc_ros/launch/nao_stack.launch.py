"""Launch the NAO stack on a full ROS 2 Jazzy install (what `bringup` does without ROS CLI).

    ros2 launch nao_mpc_ros nao_stack.launch.py lockstep:=true record:=true

Each node gets its YAML from this package's share/config; all but the simulator run on
sim time. `record:=true` adds the stack's recorder writing to `bag_dir`.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

NODES = (
    ("nao_mpc_ros", "state_estimator"),
    ("nao_mpc_ros", "gait_scheduler"),
    ("nao_mpc_ros", "centroidal_mpc"),
)


def generate_launch_description():
    config = os.path.join(get_package_share_directory("nao_mpc_ros"), "config")
    lockstep = LaunchConfiguration("lockstep")
    pacing = PythonExpression(["'lockstep' if '", lockstep, "' == 'true' else 'realtime'"])
    sim = Node(package="nao_sim_bridge", executable="mujoco_sim", name="mujoco_sim",
               output="screen",
               parameters=[os.path.join(config, "mujoco_sim.yaml"),
                           {"pacing": pacing,
                            "max_controller_lag": LaunchConfiguration("max_controller_lag")}])
    # Pure wall clock: a lagging estimator drops old samples instead of fusing a backlog.
    queue = PythonExpression(["5 if '", lockstep, "' != 'true' and float('",
                              LaunchConfiguration("max_controller_lag"), "') < 0 else 500"])
    extra = {"state_estimator": {"sensor_queue_depth": queue}}
    nodes = [
        Node(package=pkg, executable=exe, name=exe, output="screen",
             parameters=[os.path.join(config, f"{exe}.yaml"),
                         {"use_sim_time": True, **extra.get(exe, {})}])
        for pkg, exe in NODES
    ]
    recorder = Node(package="nao_mpc_ros", executable="recorder", name="recorder",
                    output="screen", condition=IfCondition(LaunchConfiguration("record")),
                    parameters=[os.path.join(config, "recorder.yaml"),
                                {"use_sim_time": True,
                                 "output_dir": LaunchConfiguration("bag_dir")}])
    return LaunchDescription([
        DeclareLaunchArgument("lockstep", default_value="false",
                              description="simulator waits for the controller every period"),
        DeclareLaunchArgument("max_controller_lag", default_value="0.0",
                              description="real time: the simulator slows down rather than "
                                          "run more than this (s) past the period of the "
                                          "newest tick answered (0: no latency in sim time; "
                                          "-1.0: pure wall clock)"),
        DeclareLaunchArgument("record", default_value="true",
                              description="record the run to an MCAP bag"),
        DeclareLaunchArgument("bag_dir", default_value="runs/launch",
                              description="bag directory of the recording"),
        recorder, sim, *nodes,
    ])
