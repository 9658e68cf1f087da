"""The estimator's memory stays flat per sample, native allocations included (issue 16).

tracemalloc sees only Python's allocations; a C++ extension that leaks (eigenpy's
``Quaternion(R)`` of a row-major matrix lost 80 bytes per call) shows in the C heap, so
this reads glibc's count of bytes in use (``mallinfo2``) around a pass of samples.
"""

import ctypes
import ctypes.util
import gc

import numpy as np
import pytest
from scripted_walk import make_walk

from nao_locomotion.estimation import (
    StateEstimator,
    quaternion_from_rotation,
    rotation_from_quaternion,
)

#: B per sample: the heap may move a little between passes; the eigenpy leak was 80.
GROWTH_LIMIT = 8.0


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in (
        "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks",
        "uordblks", "fordblks", "keepcost")]


def _heap_in_use():
    """Bytes malloc has handed out and not had back (small blocks + mmapped ones)."""
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    if not hasattr(libc, "mallinfo2"):
        pytest.skip("needs glibc >= 2.33 (mallinfo2)")
    libc.mallinfo2.restype = _MallInfo2

    def in_use() -> int:
        gc.collect()
        info = libc.mallinfo2()
        return info.uordblks + info.hblkhd
    return in_use


def test_quaternion_from_rotation_reads_either_memory_layout():
    q = np.array([0.1, -0.2, 0.3, 0.9])
    q /= np.linalg.norm(q)
    R = rotation_from_quaternion(q)
    assert R.flags.c_contiguous and not R.flags.f_contiguous
    np.testing.assert_allclose(quaternion_from_rotation(R), q, atol=1e-12)
    np.testing.assert_allclose(quaternion_from_rotation(np.asfortranarray(R)), q, atol=1e-12)
    np.testing.assert_allclose(quaternion_from_rotation(R.T), q * [-1, -1, -1, 1], atol=1e-12)


def test_estimator_steps_do_not_grow_the_heap():
    in_use = _heap_in_use()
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
