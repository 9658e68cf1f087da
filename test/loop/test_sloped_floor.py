"""Turning on the spot on an erroneous plant whose floor slopes (in-process lockstep on the
``nao`` profile, estimated state, judged by MuJoCo ground truth).

Plant seed 1 draws a 2.7° slope (with friction 0.76, ±10 % link masses and CoM, the 4 mm
uneven floor). With the swing soles sent down to z = 0 (``floor_time`` 0, as before) they
landed early or late by the slope times the step, on their edges, the stance soles then
rolled (loaded sole tilt from the floor p95 17°) and the robot fell at 3.5 s. Landing at
the height of the stance soles' floor plane at the foothold (``floor_time`` 0.2) the loaded
soles stay within 4.9° (p95) and it turns on (docs/walking.md, "The sloped floor").

A double support that waits for the landed sole (``gait.max_double_support_extension``,
0.04 s since stop 15) keeps the soles flat at z = 0 as well (p95 3.2°, no fall; without
the wait 16°, fell): a sole landing on its edge bounces off, and the other one no longer
lifts while it is unloaded (docs/walking.md, "Touchdowns that bounce").

The foothold's capture-point position part (``capture_position_gain``, stop 18) rescues
that turn too: without the wait, at z = 0, it turns on with the loaded soles within 6.9°
(p95). The run without the wait therefore leaves the position part out, to show the
rolling the wait removes.

The runs are without the swing path (``swing_path_weight`` 0), the walk these figures
were measured on: with the path, this 5 s turn at z = 0 kept the loaded soles within 3.4°
(p95) and did not fall (stop 11; not yet measured beyond it).
"""

import numpy as np
import pytest

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS
from nao_locomotion.loop.stack_loop import StackLoop
from nao_locomotion.model import SOLE_FRAMES

pytestmark = pytest.mark.timeout(600)

DURATION = 5.0  #: s of turning at 1 rad/s
LOADED = 20.0  #: N of true normal force from which a sole counts as standing


def turn(settings):
    """(fell, 95th percentile of the loaded soles' tilt from the floor (deg))."""
    scenario = SCENARIOS["turn_spot_left_1.0"].with_seed(0).shortened(DURATION)
    loop = StackLoop(scenario.loop_params(loop_params(["sim.plant_seed=1", *settings],
                                                      "nao")))
    sites = [loop.sim.mj.site_id[s] for s in SOLE_FRAMES]
    tilts: list[float] = []
    for _ in range(round(scenario.duration / loop.params.control_period)):
        record = loop.tick(scenario.request)
        # MuJoCo's world is the floor's (the slope tilts gravity): z_sole · e_z.
        zz = np.array([loop.sim.data.site_xmat[i][8] for i in sites])
        loaded = record.true_sole_force_z > LOADED
        tilts += np.degrees(np.arccos(np.clip(zz[loaded], -1.0, 1.0))).tolist()
        if record.fallen:
            return True, float(np.percentile(tilts, 95))
    return False, float(np.percentile(tilts, 95))


def test_landing_on_the_floor_plane_keeps_the_soles_flat_on_the_slope():
    fell, tilt_p95 = turn(["mpc.floor_time=0.2", "mpc.swing_path_weight=0"])
    assert not fell
    assert tilt_p95 < 8.0


def test_landing_at_z_0_without_the_support_wait_the_soles_roll_and_it_falls():
    fell, tilt_p95 = turn(["mpc.floor_time=0", "mpc.swing_path_weight=0",
                           "gait.max_double_support_extension=0", "mpc.capture_position_gain=0"])
    assert fell and tilt_p95 > 12.0


def test_landing_at_z_0_with_the_support_wait_the_soles_stay_flat():
    fell, tilt_p95 = turn(["mpc.floor_time=0", "mpc.swing_path_weight=0"])
    assert not fell
    assert tilt_p95 < 8.0
