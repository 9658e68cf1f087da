"""glibc's count of heap bytes in use, for tests that a loop does not grow the C heap.

tracemalloc sees only Python's allocations; a C++ extension that leaks (eigenpy's
``Quaternion(R)`` of a row-major matrix lost 80 bytes per call) shows in the C heap, so
the memory tests read ``mallinfo2`` around a pass of steps.
"""

import ctypes
import ctypes.util
import gc
from collections.abc import Callable

import pytest


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in (
        "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks",
        "uordblks", "fordblks", "keepcost")]


def heap_in_use() -> Callable[[], int]:
    """A function returning the bytes malloc has handed out and not had back (small
    blocks + mmapped ones), after a garbage collection; skips the test without glibc's
    ``mallinfo2``."""
    libc = ctypes.CDLL(ctypes.util.find_library("c"))
    if not hasattr(libc, "mallinfo2"):
        pytest.skip("needs glibc >= 2.33 (mallinfo2)")
    libc.mallinfo2.restype = _MallInfo2

    def in_use() -> int:
        gc.collect()
        info = libc.mallinfo2()
        return info.uordblks + info.hblkhd
    return in_use
