"""Seeded scenarios: the random push profiles are reproducible, differ per seed and keep
within the command filter's limits and 15 N."""

import numpy as np

from nao_locomotion.gait import CommandFilterParams
from nao_locomotion.loop.scenarios import SCENARIOS


def test_each_seed_draws_its_own_reproducible_random_push_profile():
    base = SCENARIOS["random_push_60s"]
    limits = CommandFilterParams()
    profiles = [base.with_seed(seed) for seed in range(20)]
    assert profiles[7] == base.with_seed(7)
    assert len({p.segments for p in profiles}) == 20
    assert len({p.pushes for p in profiles}) == 20
    for p in profiles:
        starts = np.array([t for t, _ in p.segments])
        assert starts[0] == 0.0 and np.all(np.diff(starts) >= 2.0 - 1e-3)
        assert np.all(np.diff(starts) <= 4.0 + 1e-3) and starts[-1] < p.duration
        vx, vy, wz = np.array([c for _, c in p.segments]).T
        assert vx.max() <= limits.max_forward_speed and -vx.min() <= limits.max_backward_speed
        assert np.abs(vy).max() <= limits.max_lateral_speed
        assert np.abs(wz).max() <= limits.max_yaw_rate
        forces = np.array([np.hypot(fx, fy) for _, (fx, fy, _) in p.pushes])
        assert len(forces) >= 9 and forces.max() <= 15.0 + 0.01
    # The same requests without the pushes.
    alone = SCENARIOS["random_requests_60s"].with_seed(7)
    assert alone.segments == profiles[7].segments and alone.pushes == ()
    # Other scenarios keep their profile and shift its start phase.
    walk = SCENARIOS["walk_fwd_0.2"].with_seed(3)
    assert walk.segments == SCENARIOS["walk_fwd_0.2"].segments and walk.offset > 0.0
