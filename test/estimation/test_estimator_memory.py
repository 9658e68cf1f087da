"""The estimator's memory stays flat per sample, native allocations included (issue 16).

glibc's count of heap bytes in use (``mallinfo2``, :mod:`heap_usage`) around a pass of
samples: eigenpy's ``Quaternion(R)`` of a row-major matrix lost 80 bytes per call.
"""

import numpy as np
from heap_usage import heap_in_use
from scripted_walk import make_walk

from nao_locomotion.estimation import (
    StateEstimator,
    quaternion_from_rotation,
    rotation_from_quaternion,
)

#: B per sample: the heap may move a little between passes; the eigenpy leak was 80.
GROWTH_LIMIT = 8.0


def test_quaternion_from_rotation_reads_either_memory_layout():
    q = np.array([0.1, -0.2, 0.3, 0.9])
    q /= np.linalg.norm(q)
    R = rotation_from_quaternion(q)
    assert R.flags.c_contiguous and not R.flags.f_contiguous
    np.testing.assert_allclose(quaternion_from_rotation(R), q, atol=1e-12)
    np.testing.assert_allclose(quaternion_from_rotation(np.asfortranarray(R)), q, atol=1e-12)
    np.testing.assert_allclose(quaternion_from_rotation(R.T), q * [-1, -1, -1, 1], atol=1e-12)


def test_estimator_steps_do_not_grow_the_heap():
    in_use = heap_in_use()
    walk = make_walk(duration=2.0, speed=0.1)
    samples = [walk.observation(k) for k in range(walk.t.size)]
    period = float(walk.t[-1] - walk.t[0]) + float(walk.t[1] - walk.t[0])
    estimator = StateEstimator()
    growth = []
    for lap in range(3):  # the first lap fills caches and the allocator's free lists
        before = in_use()
        for k, obs in enumerate(samples):
            assert estimator.step(obs, float(walk.t[k]) + lap * period).valid
        growth.append((in_use() - before) / len(samples))
    assert max(growth[1:]) < GROWTH_LIMIT, f"heap growth per sample (B): {growth}"
