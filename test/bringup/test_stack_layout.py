"""bringup and the launch file start the same nodes with the same parameters per pacing.

bringup's command lines are parsed by rcl itself (an rclpy context initialised with
them, a node that takes its overrides): the parameters a node sees are its YAML with
exactly the pacing's overrides of ``stack_layout`` on top. The launch file, which needs
launch_ros to run, is checked to build its nodes from the same functions and nothing else.
"""

from __future__ import annotations

import ast
import pathlib
from array import array

import pytest
import rclpy
import yaml
from conftest import CONFIG_DIR, WORKSPACE
from rclpy.node import Node

from nao_bringup.bringup import process_spec
from nao_bringup.stack_layout import (
    Pacing,
    imu_measures_yaw,
    recorder_node,
    stack_nodes,
    viewer_nodes,
)

#: Parameters rclpy declares on every node.
ROS_OWN = {"use_sim_time", "start_type_description_service"}
PACINGS = [Pacing(False, -1.0), Pacing(False, 0.0), Pacing(False, 0.02), Pacing(True, -1.0)]


def parameters_seen(command: list[str], name: str) -> dict:
    """The parameters a node named ``name`` gets from ``command``'s ROS arguments."""
    context = rclpy.Context()
    rclpy.init(args=command, context=context)
    try:
        node = Node(name, context=context, automatically_declare_parameters_from_overrides=True)
        names = node.list_parameters([], 0).names
        values = {p.name: list(p.value) if isinstance(p.value, (list, tuple, array))
                  else p.value for p in node.get_parameters(names)}
        node.destroy_node()
        return values
    finally:
        rclpy.shutdown(context=context)


@pytest.mark.parametrize("pacing", PACINGS, ids=lambda p: f"{p.name}{p.max_controller_lag}")
def test_bringup_command_lines_give_each_node_its_yaml_and_the_pacing_overrides(pacing):
    nodes = [recorder_node("/tmp/bag"), *stack_nodes(pacing), *viewer_nodes(True, 8799)]
    for node in nodes:
        spec = process_spec(node, CONFIG_DIR)
        seen = parameters_seen(spec.command, node.executable)
        expected = {}
        for name in node.config_names:  # its own YAML, then the shared timing (/**)
            with open(CONFIG_DIR / name) as f:
                content = yaml.safe_load(f)
            expected.update(content.get(node.executable, content.get("/**"))["ros__parameters"])
        expected.update(node.overrides)
        assert {k: seen[k] for k in expected} == expected, node.executable
        assert set(seen) <= set(expected) | ROS_OWN, node.executable


def test_pacings_differ_where_they_should():
    by_name = {p.name + str(p.max_controller_lag): {n.executable: n.overrides
                                                    for n in stack_nodes(p)} for p in PACINGS}
    wall, lockstep = by_name["wall-1.0"], by_name["lockstep-1.0"]
    assert wall["mujoco_sim"] == {"pacing": "realtime", "max_controller_lag": -1.0}
    # The shipped YAMLs are the wall clock's: it overrides nothing but sim time.
    assert wall["centroidal_mpc"] == wall["state_estimator"] == {"use_sim_time": True}
    assert lockstep["mujoco_sim"] == {"pacing": "lockstep"}
    assert lockstep["centroidal_mpc"]["compensate_latency"] is False
    assert lockstep["centroidal_mpc"]["real_time_iteration"] is False
    assert lockstep["state_estimator"]["sensor_queue_depth"] == 500
    assert by_name["bounded0.0"]["centroidal_mpc"]["compensate_latency"] is False
    assert by_name["bounded0.0"]["centroidal_mpc"]["real_time_iteration"] is False
    assert "compensate_latency" not in by_name["bounded0.02"]["centroidal_mpc"]


def test_launch_file_builds_its_nodes_from_the_stack_layout_only():
    path = WORKSPACE / "src/nao_bringup/launch/nao_stack.launch.py"
    tree = ast.parse(pathlib.Path(path).read_text())
    imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
                and node.module == "nao_bringup.stack_layout" for alias in node.names}
    assert {"Pacing", "stack_nodes", "recorder_node"} <= imported
    calls = [node for node in ast.walk(tree) if isinstance(node, ast.Call)
             and getattr(node.func, "id", None) == "Node"]
    assert len(calls) == 1  # one construction, inside the loop over stack_nodes()
    params = next(k.value for k in calls[0].keywords if k.arg == "parameters")
    assert [ast.unparse(e) for e in params.elts] == [
        "*(os.path.join(config, c) for c in n.config_names)", "n.overrides"]


@pytest.mark.parametrize("profile, yaw", [("ideal", True), ("nao", False)])
def test_the_estimator_integrates_yaw_when_the_simulated_imu_has_none(tmp_path, profile, yaw):
    content = yaml.safe_load((CONFIG_DIR / "mujoco_sim.yaml").read_text())
    content["mujoco_sim"]["ros__parameters"]["profile"] = profile
    (tmp_path / "mujoco_sim.yaml").write_text(yaml.safe_dump(content))
    assert imu_measures_yaw(tmp_path) is yaw
    for pacing in PACINGS:
        estimator = next(n for n in stack_nodes(pacing, imu_yaw=imu_measures_yaw(tmp_path))
                         if n.executable == "state_estimator")
        assert estimator.overrides.get("yaw_source", "imu") == ("imu" if yaw else "gyro")
