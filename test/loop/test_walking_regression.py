"""Short closed-loop runs of the whole stack in one process (StackLoop), on estimated state.

Each test runs a few seconds of sim time and judges the robot by MuJoCo ground truth
(torso and sole poses, contact forces), never by what the controller believes.
"""

import numpy as np
import pytest

from nao_locomotion.gait import CommandFilterParams
from nao_locomotion.loop import LoopParams, metrics
from nao_locomotion.loop.scenarios import Scenario, run_scenario

pytestmark = pytest.mark.timeout(240)

#: Sole-origin distance (m) above which the soles' inner edges do not touch (7.76 cm)
#: with a millimetre to spare.
SOLES_CLEAR = 0.0786


def _distance(records, t0, t1):
    """True torso displacement (m, world x/y) between two times (s)."""
    pos = {round(r.t, 3): r.true_position[:2] for r in records}
    t = np.array(sorted(pos))
    a, b = t[np.argmin(abs(t - t0))], t[np.argmin(abs(t - t1))]
    return pos[b] - pos[a]


def _commanded(records, t0, t1):
    """Integral of the filtered (clamped, ramped) command vx (m) between two times."""
    return sum(r.command[0] * 0.02 for r in records if t0 < r.t <= t1)


def test_stands_still_on_the_estimate():
    """After the first 2 s (the torso settles ~2 cm forward onto the balanced standing
    pose, CoM over the sole corners' centre) the robot stays put."""
    figures, records = run_scenario(Scenario("stand", 4.0))
    assert not figures["fell"]
    assert np.linalg.norm(_distance(records, 2.0, records[-1].t)) < 0.002
    assert figures["slip_max_mm"] < 2.0
    assert figures["vel_rmse"] < 0.02


def test_steps_in_place_lifting_both_feet():
    figures, records = run_scenario(Scenario("step", 3.5, gait={"step_in_place": True}))
    assert not figures["fell"]
    heights = np.array([r.true_sole_position[:, 2] for r in records])
    assert np.all(heights.max(axis=0) > 0.01), "both soles must leave the floor"
    drift = np.linalg.norm(records[-1].true_position[:2] - records[0].true_position[:2])
    assert drift < 0.03
    assert figures["width_min_m"] > SOLES_CLEAR


def test_walks_forward_at_0_2():
    figures, records = run_scenario(Scenario("walk", 4.5, ((0.0, (0.2, 0.0, 0.0)),)))
    assert not figures["fell"]
    moved = _distance(records, 0.0, records[-1].t)
    asked = _commanded(records, 0.0, records[-1].t)
    assert asked > 0.6
    assert moved[0] >= 0.6 * asked, f"walked {moved[0]:.3f} m of {asked:.3f} m"
    assert abs(moved[1]) < 0.1
    assert figures["width_min_m"] > SOLES_CLEAR
    assert figures["soles_touching_ticks"] == 0


def test_walks_forward_at_0_2_with_40ms_plan_latency():
    """Real-time pipeline: each plan reaches the low level 40 ms (two ticks) after its
    state; the MPC starts from the state predicted with the plans already sent.
    Uncompensated, this walk fell at 3.2-4.4 s (seeds 0-2)."""
    params = LoopParams(plan_latency=0.04)
    figures, records = run_scenario(Scenario("walk_late", 5.0, ((0.0, (0.2, 0.0, 0.0)),)),
                                    params)
    assert not figures["fell"]
    moved = _distance(records, 0.0, records[-1].t)
    asked = _commanded(records, 0.0, records[-1].t)
    assert moved[0] >= 0.6 * asked, f"walked {moved[0]:.3f} m of {asked:.3f} m"
    assert abs(moved[1]) < 0.1


def test_stops_to_standing_and_starts_again():
    stop, restart, end = 2.5, 4.0, 6.0
    scenario = Scenario("stop_start", end, ((0.0, (0.2, 0.0, 0.0)), (stop, (0.0, 0.0, 0.0)),
                                           (restart, (0.15, 0.0, 0.0))))
    figures, records = run_scenario(scenario)
    assert not figures["fell"]
    stopped = [r for r in records if stop <= r.t < restart]
    assert metrics.stop_time(stopped, stop) <= 1.0
    moved = _distance(records, restart, end)[0]
    assert moved >= 0.5 * _commanded(records, restart, end)


def test_over_speed_request_is_clamped_and_walked():
    """teleop_twist_keyboard's default 0.5 m/s becomes the forward limit, no fall."""
    limit = CommandFilterParams().max_forward_speed
    figures, records = run_scenario(Scenario("fast", 3.5, ((0.0, (0.5, 0.0, 0.0)),)))
    assert not figures["fell"]
    assert max(r.command[0] for r in records) <= limit + 1e-9
    moved = _distance(records, 0.0, records[-1].t)[0]
    assert 0.5 * _commanded(records, 0.0, records[-1].t) <= moved <= limit * records[-1].t
