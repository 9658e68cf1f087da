"""The MPC tick on one core while the machine's other core idles, spins or streams memory.

On the wall clock the MPC's tick takes longer inside the stack than alone. This separates
what the other core's work costs a tick that has its own core: the MPC runs pinned to the
last CPU (``bench_mpc.run``: 200 ticks on the model plant, walking in place) three times,
with the first CPU idle, running a pure Python spin loop (no memory traffic), and
streaming a 64 MB array (memory bandwidth, shared cache). Other jobs on the machine make
the figures meaningless: run it on a quiet machine.

One JSON line: per case the tick's wall and CPU time (median / p95, ms) and the ratio of
its CPU median to the idle case's.

Usage: ``python benchmarks/bench_mpc_contention.py`` (needs two CPUs or more).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import bench_mpc

from nao_locomotion.mpc import MpcConfig

TICKS = 200
LOADS = {"idle": None,
         "spin": "while True: pass",
         "stream_64MB": "import numpy as np\na = np.ones(8_000_000)\nwhile True: a += 1.0"}


def main() -> None:
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) < 2:
        raise SystemExit("needs two CPUs")
    mpc_cpu, other_cpu = cpus[-1], cpus[0]
    os.sched_setaffinity(0, {mpc_cpu})
    bench_mpc.run(MpcConfig(), 20)  # compiled functions and caches warm
    out: dict = {"bench": "mpc_contention", "ticks": TICKS, "mpc_cpu": mpc_cpu,
                 "other_cpu": other_cpu}
    for name, code in LOADS.items():
        load = None if code is None else subprocess.Popen(
            ["taskset", "-c", str(other_cpu), sys.executable, "-c", code])
        try:
            r = bench_mpc.run(MpcConfig(), TICKS)
        finally:
            if load is not None:
                load.kill()
                load.wait()
        out[name] = {k: r[k] for k in ("median_ms", "p95_ms", "cpu_median_ms", "cpu_p95_ms")}
    idle = out["idle"]["cpu_median_ms"]
    out["cpu_ratio_to_idle"] = {name: round(out[name]["cpu_median_ms"] / idle, 3)
                                for name in LOADS}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
