"""Build the MPC's fast paths ahead of time: ``python -m nao_locomotion.mpc.build_cache``.

1. the AVX2 HPIPM/BLASFEO build (:func:`~nao_locomotion.mpc.hpipm_library.install`),
2. the linearisation and plan evaluation of the default ``MpcConfig`` compiled at -O2
   (gcc takes minutes on the linearisation, about 1.7× faster to evaluate than the -O1 build
   a first start compiles in ~25 s).

Both land in ``~/.cache/nao_mpc`` and are used from then on; a changed OCP falls back to the
-O1 first-use build until this is run again. ``--if-missing`` compiles only what the cache
lacks (``make setup`` runs it: a no-op once built).
"""

from __future__ import annotations

import sys
import time

from nao_locomotion.mpc.compiled import OPTIMIZED_CFLAGS, compile_function, optimization_level
from nao_locomotion.mpc.config import MpcConfig
from nao_locomotion.mpc.hpipm_library import install


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if "--no-hpipm" not in args:
        print("HPIPM (AVX2):", install(), flush=True)
    from nao_locomotion.mpc.controller import CentroidalMPC

    mpc = CentroidalMPC(MpcConfig())
    for function in mpc.compiled_functions():
        if "--if-missing" in args and optimization_level(function) == OPTIMIZED_CFLAGS[0]:
            continue
        print(f"{function.name()}: compiling at -O2", flush=True)
        start = time.perf_counter()
        compile_function(function, OPTIMIZED_CFLAGS)
        print(f"{function.name()}: -O2 in {time.perf_counter() - start:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
