"""The MPC's tick keeps no memory per tick, native allocations included (issue 16).

Open loop: the tick is handed the standing estimate while the gait scheduler walks at
0.2 m/s, with latency compensation and the split tick (the wall clock's settings), so
references, swings, the preparation, the compensator's plans and every pinocchio call of
the tick's path run. glibc's heap bytes in use (:mod:`heap_usage`) are read around a
pass of ticks. The stage bounds' lookup (``StageBounds``, at most ``CACHE_LIMIT``
entries of about 1 kB: the walk keeps adding (flags, swing velocity) pairs) is emptied
before each reading: it is the growth a walking node shows until the limit clears it.
"""

import numpy as np
import pytest
from heap_usage import heap_in_use

from nao_locomotion.gait import GaitObservation, GaitScheduler, VelocityCommandFilter
from nao_locomotion.loop.mpc_tick import MpcTick, MpcTickParams
from nao_locomotion.loop.tick_io import BaseEstimate, JointSample, TickInputs
from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.mpc import CentroidalMPC
from nao_locomotion.mpc.stage_bounds import CACHE_LIMIT

#: B per tick: the heap moves a little between passes (a leak of one pinocchio argument
#: copy per tick would be 48-80).
GROWTH_LIMIT = 16.0
SPEED = 0.2  # m/s
PERIOD = 0.02  # s


@pytest.fixture(scope="module")
def tick():
    return MpcTick(CentroidalMPC(), MpcTickParams(compensate_latency=True,
                                                  real_time_iteration=True))


def _walk(tick: MpcTick, gait, command_filter, first: int, count: int) -> None:
    q = tick.mpc.standing_configuration()
    robot = tick.robot
    joints = JointSample(0.0, {n: float(q[robot.q_index[n]]) for n in MOTOR_JOINTS},
                         dict.fromkeys(MOTOR_JOINTS, 0.0))
    for k in range(first, first + count):
        t = PERIOD * k
        command_filter.request(SPEED, 0.0, 0.0, t)
        schedule = gait.step(GaitObservation(command_filter.step(t)), t)
        estimate = BaseEstimate(t, q[:3].copy(), q[3:7].copy(), np.zeros(3), np.zeros(3))
        inputs = TickInputs(estimate, JointSample(t, joints.positions, joints.velocities),
                            schedule, (SPEED, 0.0, 0.0), t, 0.0)
        assert tick.step(inputs, t).result.ok
        tick.record_latency(0.006)
        tick.prepare_next(None)


def test_walking_ticks_do_not_grow_the_heap(tick):
    in_use = heap_in_use()
    gait, command_filter = GaitScheduler(), VelocityCommandFilter()
    laps, ticks = 3, 200
    _walk(tick, gait, command_filter, 0, 100)  # the first solves fill caches
    assert tick.compensator.plans_kept > 1 and tick.stats["preparations_skipped"] == 0
    growth, cached = [], []
    for lap in range(laps):
        tick.mpc.bounds._cache.clear()
        before = in_use()
        _walk(tick, gait, command_filter, 100 + lap * ticks, ticks)
        cached.append(len(tick.mpc.bounds._cache))
        tick.mpc.bounds._cache.clear()
        growth.append((in_use() - before) / ticks)
    assert max(growth[1:]) < GROWTH_LIMIT, f"heap growth per tick (B): {growth}"
    # What the emptied lookup held: bounded by its limit, not by the walk's length.
    assert 0 < max(cached) <= CACHE_LIMIT + 1
