"""The MPC parameter schema documents every field, and config/ carries that text."""

from itertools import pairwise

from conftest import CONFIG_DIR

from nao_locomotion.mpc.config import MpcConfig, config_from_parameters, mpc_schema


def test_every_number_has_a_unit_and_every_field_a_description():
    for param in mpc_schema():
        # More than a label: a sentence of its own beside the name.
        assert len(param.description.replace(param.name, "").split()) >= 3, param.name
        if param.kind in (int, float):
            assert param.unit, param.name


def test_yaml_comments_are_the_schema_descriptions():
    lines = (CONFIG_DIR / "centroidal_mpc.yaml").read_text().splitlines()
    comments = {line.split(":")[0].strip(): previous.strip().removeprefix("# ")
                for previous, line in pairwise(lines)
                if previous.strip().startswith("#")}
    for param in mpc_schema():
        assert comments[param.name] == param.describe()


def test_schema_defaults_are_the_config_defaults():
    assert config_from_parameters({}) == MpcConfig()
