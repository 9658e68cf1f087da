"""The onboard fallback on MuJoCo ground truth: the planner goes silent mid-swing.

The in-process loop walks at 0.2 m/s on the estimate; then no plan comes any more (the
MPC died) while a sole is in the air. The simulator's low level trips its watchdog after
``command_timeout`` and its onboard fallback must end the step and stand: no fall, both
soles loaded, the torso still and at standing height. The freeze it replaced is the
comparison (benchmarks/bench_onboard_fallback.py has every phase and mode).
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.loop.stack_loop import LoopParams, StackLoop
from nao_locomotion.model import SOLE_FRAMES

#: Walk this long (s): 0.5 s standing, then 0.2 m/s; a sole is in the air at the end.
WALK = 2.9
SILENT = 1.5


def test_step_down_fallback_ends_the_step_and_stands():
    loop = StackLoop(LoopParams())
    records = loop.run(WALK, lambda t: (0.2 if t >= 0.5 else 0.0, 0.0, 0.0))
    assert not records[-1].fallen
    assert min(records[-1].true_sole_force_z) < 1.0  # mid-swing: one sole unloaded
    standing_height = records[0].true_position[2]
    sim = loop.sim
    heights = []
    for _ in range(round(SILENT / 0.01)):
        sim.step(10)
        obs = sim.observation()
        assert not obs.fallen, f"fell {sim.time - records[-1].t:.2f} s after the last plan"
        heights.append(obs.base_pos[2])
    assert any("watchdog" in e for e in sim.controller.events)
    assert any("step_down posture reached" in e for e in sim.controller.events)
    obs = sim.observation()
    assert all(obs.true_sole_wrench[s][2] > 5.0 for s in SOLE_FRAMES)
    assert np.linalg.norm(obs.base_lin_vel[:2]) < 0.05
    assert abs(heights[-1] - standing_height) < 0.015
