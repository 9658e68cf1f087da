"""The onboard fallback on MuJoCo ground truth: the planner goes silent mid-swing.

The in-process loop walks at 0.2 m/s on the estimate; then no plan comes any more (the
MPC died) while a sole is in the air. The simulator's low level trips its watchdog after
``command_timeout`` and its onboard fallback must end the step and stand: no fall, both
soles loaded, the torso at standing height and, once its rocking has died down, still
(benchmarks/bench_onboard_fallback.py compares every phase and mode).
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.loop.stack_loop import LoopParams, StackLoop
from nao_locomotion.model import SOLE_FRAMES

#: Walk this long (s): 0.5 s standing, then 0.2 m/s; then on to the next swing.
WALK = 2.5
SILENT = 3.0


def test_step_down_fallback_ends_the_step_and_stands():
    loop = StackLoop(LoopParams())

    def profile(t):
        return (0.2 if t >= 0.5 else 0.0, 0.0, 0.0)

    records = loop.run(WALK, profile)
    while min(records[-1].true_sole_force_z) >= 1.0 and records[-1].t < WALK + 1.0:
        records.append(loop.tick(profile))
    assert not records[-1].fallen
    assert min(records[-1].true_sole_force_z) < 1.0  # mid-swing: one sole unloaded
    standing_height = records[0].true_position[2]
    sim = loop.sim
    heights, speeds = [], []
    for _ in range(round(SILENT / 0.01)):
        sim.step(10)
        obs = sim.observation()
        assert not obs.fallen, f"fell {sim.time - records[-1].t:.2f} s after the last plan"
        heights.append(obs.base_pos[2])
        speeds.append(np.linalg.norm(obs.base_lin_vel[:2]))
    assert any("watchdog" in e for e in sim.controller.events)
    assert any("step_down posture reached" in e for e in sim.controller.events)
    obs = sim.observation()
    assert all(obs.true_sole_wrench[s][2] > 5.0 for s in SOLE_FRAMES)
    # It rocks after the step (0.3 m/s at the torso in the first 0.6 s), then settles.
    assert max(speeds[-50:]) < 0.05, max(speeds[-50:])
    assert abs(heights[-1] - standing_height) < 0.015
