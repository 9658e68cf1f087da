"""The host's speed as the MPC sees it: wall ms of one standing MPC tick, in this process.

This shared 2-core machine runs the same code two to four times slower on some days, or
minutes, than on others (docs/realtime.md), so a wall-clock figure means little without
one of the host's taken beside it. The reference here is the whole MPC tick
(``CentroidalMPC.step``, shipped configuration, warm-started from the last plan) on a
standing schedule from the standing pose: the same QP sizes as a walking tick.

Usage: ``python benchmarks/host_speed.py [--ticks 50]`` prints one JSON line;
``bench_loop_realtime.py`` takes it before and after its runs.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc import CentroidalMPC, MpcConfig, Observation

WARM_UP = 5  #: first solves left out (a process's first ticks are slower)


def mpc_tick_ms(ticks: int = 50, mpc: CentroidalMPC | None = None) -> dict[str, float]:
    """Median and p95 wall time (ms) of ``ticks`` standing MPC ticks, one period apart
    (on ``mpc``, reset first, or a new one of the shipped configuration)."""
    mpc = mpc or CentroidalMPC(MpcConfig())
    mpc.reset()
    cfg = mpc.config
    q, v = mpc.standing_configuration(), np.zeros(mpc.robot.nv)
    times = []
    for k in range(WARM_UP + ticks):
        t = k * cfg.horizon_dt
        start = time.perf_counter()
        mpc.step(Observation(q, v), t, ContactSchedule.standing(t, cfg.horizon_dt,
                                                                 cfg.horizon_nodes))
        times.append(time.perf_counter() - start)
    wall = 1e3 * np.array(times[WARM_UP:])
    return {"median": round(float(np.median(wall)), 2),
            "p95": round(float(np.percentile(wall, 95)), 2)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ticks", type=int, default=50)
    opts = parser.parse_args()
    print(json.dumps({"benchmark": "host_speed", "mpc_standing_tick_ms":
                      mpc_tick_ms(opts.ticks)}))


if __name__ == "__main__":
    main()
