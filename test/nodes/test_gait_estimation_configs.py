"""config/ files of the estimator, scheduler and teleop mirror their schemas' defaults."""

import pytest
from conftest import CONFIG_DIR

from nao_locomotion.parameters import load_yaml, validate
from nao_mpc_ros.gait_scheduler_node import NODE_SCHEMA as GAIT_NODE_SCHEMA
from nao_mpc_ros.state_estimator_node import NODE_SCHEMA as ESTIMATOR_NODE_SCHEMA
from nao_mpc_ros.teleop_keyboard import SCHEMA as TELEOP_SCHEMA


@pytest.mark.parametrize(("node", "schema"), [
    ("state_estimator", ESTIMATOR_NODE_SCHEMA), ("gait_scheduler", GAIT_NODE_SCHEMA),
    ("teleop_keyboard", TELEOP_SCHEMA)])
def test_config_mirrors_schema_defaults(node, schema):
    values = load_yaml(CONFIG_DIR / f"{node}.yaml", node)
    assert set(values) == {p.name for p in schema}
    assert validate(schema, values) == validate(schema)
