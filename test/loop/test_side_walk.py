"""Side-stepping at the filter's 0.15 m/s limit on the ``nao`` profile (in-process lockstep,
estimated state, judged by MuJoCo ground truth).

A stepping robot's lateral CoM velocity swings about the command every step (it falls
away from the stance sole). Tracked at the forward momentum weight, that sway cost the
plan more than the footholds: it landed both soles 1.5-4 cm towards the stance sole. Over
these 8 s (steady window 2-8 s) left and right reached 0.77 / 0.85 of the command with
that weight and 0.93 / 0.89 with the sideways weight of its own (``w_lateral_momentum``;
docs/walking.md, "Faster walking on nao"). One 8 s run varies by a few hundredths with
the build of the MPC's functions, so the test judges the mean of both directions.
"""

import numpy as np
import pytest

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS, run_scenario

pytestmark = pytest.mark.timeout(600)

DURATION = 8.0  #: s of sim time


def _mean_ratio(settings):
    """Mean over walking left and right of the steady lateral speed over the command."""
    ratios = []
    for name in ("walk_left_0.15", "walk_right_0.15"):
        figures, _ = run_scenario(SCENARIOS[name].shortened(DURATION),
                                  loop_params(settings, "nao"))
        assert not figures["fell"]
        ratios.append(figures["vy_ratio"])
    return float(np.mean(ratios))


@pytest.fixture(scope="module")
def ratios():
    return _mean_ratio([]), _mean_ratio(["mpc.w_lateral_momentum=10"])


def test_side_steps_reach_the_command(ratios):
    assert ratios[0] >= 0.86


def test_with_the_forward_momentum_weight_sideways_they_fall_short(ratios):
    default, forward_weight = ratios
    assert forward_weight <= default - 0.05
