"""The swing sole lands flat: its tilt at touchdown in an in-process walk on the ``nao``
profile (MuJoCo truth).

The tilt is the angle between the sole's normal and the world's z axis, read from the
simulator's sole site at the last control tick before the sole carries load (at most one
control period before contact); touchdown is the true normal force rising above 2 N.
"""

import numpy as np
import pytest

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS
from nao_locomotion.loop.stack_loop import StackLoop
from nao_locomotion.model import SOLE_FRAMES

CONTACT_FORCE = 2.0  #: N of true normal force that make a sole loaded
DURATION = 10.0  #: s of walking at 0.3 m/s (about 30 touchdowns)
#: Measured on this walk (seed 0, stop 17's code): 32 touchdowns, 2.59° median, 90 % below
#: 4.46°, the largest 5.7°; earlier code landed about one touchdown in 30 at 11-17°, so
#: the test bounds the 90th percentile, not the largest. The same walk on ``ideal``: 41
#: touchdowns, 5.2° median, 7.24° at the 90th percentile (docs/mpc.md, "Flat landing").
P90_TILT_DEG, MEDIAN_TILT_DEG = 7.0, 3.5


def touchdown_tilts(loop: StackLoop, scenario) -> tuple[list[float], bool]:
    """(tilt (deg) of each sole at the last tick before each touchdown, fell)."""
    sites = [loop.sim.mj.site_id[s] for s in SOLE_FRAMES]
    tilts, airborne, last = [], np.zeros(2, bool), np.zeros(2)
    for _ in range(round((scenario.duration + scenario.offset) / loop.params.control_period)):
        record = loop.tick(scenario.request)
        zz = np.array([loop.sim.data.site_xmat[i][8] for i in sites])
        tilt = np.degrees(np.arccos(np.clip(zz, -1.0, 1.0)))
        loaded = record.true_sole_force_z > CONTACT_FORCE
        tilts += [float(last[f]) for f in np.flatnonzero(airborne & loaded)]
        airborne, last = ~loaded, tilt
        if record.fallen:
            return tilts, True
    return tilts, False


@pytest.fixture(scope="module")
def walk():
    scenario = SCENARIOS["walk_fwd_0.3"].with_seed(0).shortened(DURATION)
    loop = StackLoop(scenario.loop_params(loop_params([], "nao")))
    return touchdown_tilts(loop, scenario)


def test_swing_soles_land_flat(walk):
    tilts, fell = walk
    assert not fell
    assert len(tilts) >= 10
    assert np.percentile(tilts, 90) < P90_TILT_DEG
    assert np.median(tilts) < MEDIAN_TILT_DEG
