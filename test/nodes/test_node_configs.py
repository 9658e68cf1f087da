"""Every node's config/ file loads, validates and mirrors its schema's defaults."""

import pytest
from conftest import CONFIG_DIR

from nao_locomotion.parameters import load_yaml, validate
from nao_mpc_ros.centroidal_mpc_node import NODE_SCHEMA as MPC_NODE_SCHEMA
from nao_mpc_ros.gait_scheduler_node import NODE_SCHEMA as GAIT_NODE_SCHEMA
from nao_mpc_ros.player_node import PLAYER_SCHEMA
from nao_mpc_ros.recorder_node import RECORDER_SCHEMA
from nao_mpc_ros.state_estimator_node import NODE_SCHEMA as ESTIMATOR_NODE_SCHEMA
from nao_mpc_ros.teleop_keyboard import SCHEMA as TELEOP_SCHEMA
from nao_sim_bridge.sim_parameters import SCHEMA as SIM_SCHEMA


@pytest.mark.parametrize(("node", "schema"), [
    ("mujoco_sim", SIM_SCHEMA), ("state_estimator", ESTIMATOR_NODE_SCHEMA),
    ("gait_scheduler", GAIT_NODE_SCHEMA), ("centroidal_mpc", MPC_NODE_SCHEMA),
    ("teleop_keyboard", TELEOP_SCHEMA), ("recorder", RECORDER_SCHEMA),
    ("player", PLAYER_SCHEMA)])
def test_config_mirrors_schema_defaults(node, schema):
    values = load_yaml(CONFIG_DIR / f"{node}.yaml", node)
    assert set(values) == {p.name for p in schema}
    assert validate(schema, values) == validate(schema)
