"""Side-stepping at the filter's 0.15 m/s limit on the ``nao`` profile (in-process lockstep,
estimated state, judged by MuJoCo ground truth).

A stepping robot's lateral CoM velocity swings about the command every step (it falls
away from the stance sole). Tracked at the forward momentum weight, that sway cost the
plan more than the footholds: it landed both soles 1.5-4 cm towards the stance sole and
the walk reached 0.84 of the command over these 5 s (right: 0.79; 0.72-0.82 in 20 s
walks); with the sideways momentum weight of its own (``w_lateral_momentum``) it sways
and reaches 0.96 (right: 1.03) (docs/walking.md, "Faster walking on nao").
"""

import pytest

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS, run_scenario

pytestmark = pytest.mark.timeout(300)

DURATION = 5.0  #: s of sim time: the steady-speed window is 1.25-5 s


def _ratio(settings):
    figures, _ = run_scenario(SCENARIOS["walk_left_0.15"].shortened(DURATION),
                              loop_params(settings, "nao"))
    assert not figures["fell"]
    return figures["vy_ratio"]


def test_side_steps_reach_the_command():
    assert _ratio([]) >= 0.9


def test_with_the_forward_momentum_weight_sideways_they_fall_short():
    assert _ratio(["mpc.w_lateral_momentum=10"]) < 0.88
