"""A standing push that only a recovery step survives (in-process lockstep, ``nao``
profile, estimated state, judged by MuJoCo's fall flag).

30 N for 0.1 s backwards at 2 s: without recovery steps the ankles and hips alone fail
and the robot falls at 2.6 s (docs/walking.md, "Push recovery by stepping"); with them
the capture point leaves the soles' hull at the end of the push, the gait steps back and
closes, and the robot stands.
"""

import pytest

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS, run_scenario

pytestmark = pytest.mark.timeout(240)

PUSH = "push_stand_back_30N"
DURATION = 4.0  #: s of sim time: the push at 2 s, the fall without a step at 2.6 s


def _run(settings):
    scenario = SCENARIOS[PUSH].shortened(DURATION)
    figures, _ = run_scenario(scenario, loop_params(settings, "nao"))
    return figures


def test_a_push_the_ankles_cannot_absorb_is_survived_by_a_recovery_step():
    figures = _run([])
    assert figures["recovery_steps"] >= 1
    assert not figures["fell"]


def test_the_same_push_without_recovery_steps_falls():
    figures = _run(["gait.recovery_steps=false"])
    assert figures["recovery_steps"] == 0
    assert figures["fell"]
