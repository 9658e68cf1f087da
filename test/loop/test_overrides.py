"""nao_locomotion.loop.overrides: the scenario scripts' ``--set group.name=value``."""

from __future__ import annotations

import pytest

from nao_locomotion.loop import LoopParams
from nao_locomotion.loop.overrides import OverrideError, loop_params, parse_value
from nao_locomotion.parameters import ParameterError


@pytest.mark.parametrize("text, value", [("3", 3), ("-1", -1), ("0.5", 0.5), ("1e-5", 1e-5),
                                         ("true", True), ("False", False),
                                         ("stiffness", "stiffness"), ("0.9,1", [0.9, 1])])
def test_values_are_typed_as_written(text, value):
    parsed = parse_value(text)
    assert parsed == value and type(parsed) is type(value)


def test_each_group_reaches_its_dataclass():
    params = loop_params(["mpc.qp_tol=1e-5", "gait.swing_duration=0.25", "sim.plant_seed=4",
                         "lowlevel.control_mode=stiffness", "filter.max_forward_speed=0.1",
                         "tick.fall_tilt=0.6", "loop.plan_latency=0.02"])
    default = LoopParams()
    assert params.mpc.qp_tol == 1e-5 != default.mpc.qp_tol
    assert params.gait.swing_duration == 0.25 != default.gait.swing_duration
    assert params.sim.model.plant.plant_seed == 4
    assert params.sim.low_level.control_mode == "stiffness"
    assert params.command_filter.max_forward_speed == 0.1
    assert params.tick.fall_tilt == 0.6
    assert params.plan_latency == 0.02


def test_an_imu_without_yaw_makes_the_estimator_integrate_the_gyro():
    assert loop_params([], "nao").estimator.yaw_source == "gyro"
    assert loop_params([], "ideal").estimator.yaw_source == LoopParams().estimator.yaw_source
    assert loop_params(["estimator.yaw_source=imu"], "nao").estimator.yaw_source == "imu"


@pytest.mark.parametrize("item", ["mpc", "mpc.qp_tol", "mpc.qp_tol=", "nothing.x=1", "=3"])
def test_malformed_items_are_refused(item):
    with pytest.raises(OverrideError, match=r"group\.name=value"):
        loop_params([item])


@pytest.mark.parametrize("item, message", [
    ("mpc.no_such_field=1", "no_such_field"),
    ("mpc.soft_constraints=true,mpc.qp_tol=1", "expected true/false"),
    ("mpc.qp_max_iter=0", "qp_max_iter"),
    # One quoted item holding two: the low level's gains are checked like the rest (they
    # were not, and the run crashed in the simulator's first step).
    ("lowlevel.torque_kp=8 lowlevel.torque_kd=0.2", "torque_kp"),
    ("lowlevel.torque_kp=1000", "torque_kp"),
    ("lowlevel.no_such_gain=1", "no_such_gain"),
])
def test_unknown_names_and_bad_values_are_refused_as_the_nodes_refuse_them(item, message):
    with pytest.raises(ParameterError, match=message):
        loop_params([item])


def test_an_unknown_loop_field_is_refused():
    with pytest.raises(TypeError):
        loop_params(["loop.no_such_field=1"])
