"""Forward 0.35 m/s on the ``nao`` profile: the swing soles land near their footholds
(in-process lockstep, estimated state, judged by MuJoCo ground truth).

Without the swing path (``swing_path_weight`` 0) the plan left the sole behind early in
the swing and asked for the rest of its travel in the last ticks, which the motors did
not give: on this 12 s walk the soles landed 15 mm short of their footholds on average
and the walk made 0.90 of the command. With the path they land 6.5 mm short (2 mm
without its lift, which costs some reach but keeps the toe off the floor) and it makes
0.94 (docs/walking.md, "The swing sole's path").

Both walks leave out the foothold's capture-point position part
(``capture_position_gain`` 0), so that the landing measures the path. With it (the default
since stop 18) the foothold itself moves in the last ticks of a swing, with the CoM's
offset from its reference, and the soles land 13 mm short of the foothold planned two
ticks before touchdown (15 mm without the path); the walk makes 0.94 of the command as
before.

The shortfall of a touchdown is measured along the true heading: the foothold the MPC
planned two ticks before it (in the estimate's world, moved by the estimate's base
offset from the truth) less where the sole stands, true, three ticks after it.
"""

import numpy as np
import pytest

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS, run_scenario

pytestmark = pytest.mark.timeout(600)

DURATION = 12.0  #: s of sim time
SETTLED = 4.0  #: s: touchdowns before this (the start) are not counted


def landing_shortfall(records) -> float:
    """Mean shortfall (m, + = short) of the touchdowns after SETTLED."""
    shortfalls = []
    for i in range(3, len(records) - 3):
        before, now, after = records[i - 2], records[i], records[i + 3]
        if now.t < SETTLED:
            continue
        for foot in range(2):
            if records[i - 1].schedule_contact[foot] < 0.5 <= now.schedule_contact[foot]:
                offset = (before.true_position - before.estimated_position)[:2]
                planned = before.footholds[foot, :2] + offset
                heading = np.array([np.cos(now.true_yaw), np.sin(now.true_yaw)])
                shortfalls.append(float((planned - after.true_sole_position[foot, :2])
                                        @ heading))
    assert len(shortfalls) >= 10
    return float(np.mean(shortfalls))


@pytest.fixture(scope="module")
def walks():
    scenario = SCENARIOS["walk_fwd_0.35"].shortened(DURATION)
    return {name: run_scenario(scenario, loop_params(settings, "nao"))
            for name, settings in (("path", ["mpc.capture_position_gain=0"]),
                                   ("no path", ["mpc.capture_position_gain=0",
                                                "mpc.swing_path_weight=0"]))}


def test_with_the_path_the_soles_land_near_their_footholds(walks):
    figures, records = walks["path"]
    assert not figures["fell"]
    assert abs(landing_shortfall(records)) <= 0.009
    assert figures["vx_ratio"] >= 0.92


def test_without_it_they_land_short(walks):
    figures, records = walks["no path"]
    path_figures, path_records = walks["path"]
    assert landing_shortfall(records) >= landing_shortfall(path_records) + 0.005
    assert figures["vx_ratio"] <= path_figures["vx_ratio"] - 0.02
