"""Stiffness mode under a controller that plans from the measured joint angles (as the MPC
does): targets equal to the plan hold no load and the robot sinks; offset by the
posture's holding torques over the servo stiffness it stands."""

from dataclasses import replace

import numpy as np
import pytest

from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.sim import SimParams, Simulator

PERIOD = 0.02  #: s, the MPC's control period


def _replanning_stand(offset: str, seconds: float) -> tuple[float, float]:
    """(torso height drop in m, largest joint change from the start in rad) after
    ``seconds`` of plans that hold the measured posture, sent every control period."""
    base = SimParams()
    sim = Simulator(replace(base, low_level=replace(
        base.low_level, control_mode="stiffness", stiffness_offset=offset)))
    start = sim.observation()
    while sim.time < seconds - 1e-9:
        obs = sim.observation()
        q = np.tile(obs.q, (2, 1))
        sim.controller.accept_plan(obs.time, MOTOR_JOINTS, [0.0, 0.1], q,
                                   np.zeros_like(q), [[], []], obs.time)
        sim.step(round(PERIOD / sim.params.model.timestep))
    end = sim.observation()
    return (float(start.base_pos[2] - end.base_pos[2]),
            float(np.max(np.abs(end.q - start.q))))


def test_targets_at_the_measured_posture_give_way_and_the_robot_sinks():
    drop, _ = _replanning_stand("none", 1.0)
    # Each plan starts where gravity pushed the joints: no holding torque remains.
    assert drop > 0.05  # 4 mm after 0.2 s, 11 mm after 0.4 s, 106 mm after 1 s


@pytest.mark.parametrize("offset", ["static", "planned"])
def test_holding_torque_offsets_make_the_replanned_stand_hold(offset):
    drop, moved = _replanning_stand(offset, 1.0)
    assert abs(drop) < 1e-3
    assert moved < 5e-3
