"""Benchmark of the MPC tick split (real-time iteration) against the whole tick, in-process.

The in-process stack (``nao_locomotion.loop``, MuJoCo on the ``nao`` profile, estimated
state, lockstep) walks a scenario twice per round, once with the tick split
(``loop.real_time_iteration=true``: :meth:`CentroidalMPC.prepare` after each plan) and once
whole, rounds alternating so that the load of this shared machine falls on both. Per MPC
tick: the time from the estimate to the plan (wall and thread CPU: what the node's latency
is made of), the preparation's thread CPU (spent before the estimate arrives) and their
sum (what the tick costs a core); the share of ticks that used a preparation and the stages
they redid. Prints ONE JSON line: medians and p95s per variant, the split's ratios to the
whole tick, the walk's figures (fall, speed ratio) and the load average.

Usage: ``python benchmarks/bench_mpc_split.py [--scenario walk_fwd_0.2] [--duration 10]
[--rounds 2]``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS, evaluate
from nao_locomotion.loop.stack_loop import StackLoop

WARM_UP = 10  #: ticks left out of the figures (first solves, first preparations)


def walk(scenario, duration: float, split: bool) -> dict:
    """Times (ms) of the MPC's ticks in one in-process walk, and the walk's figures."""
    settings = [f"loop.real_time_iteration={'true' if split else 'false'}"]
    loop = StackLoop(scenario.loop_params(loop_params(settings, "nao")))
    mpc = loop.mpc_tick.mpc
    step, prepare = mpc.step, mpc.prepare
    ticks: list[tuple] = []
    prepared_cpu = [0.0]

    def timed_step(*args, **kwargs):
        wall, cpu = time.perf_counter(), time.thread_time()
        result = step(*args, **kwargs)
        ticks.append((time.perf_counter() - wall, time.thread_time() - cpu, prepared_cpu[0],
                      bool(result.extras.get("prepared")), result.extras.get("redone_stages", 0)))
        prepared_cpu[0] = 0.0
        return result

    def timed_prepare(t):
        cpu = time.thread_time()
        out = prepare(t)
        prepared_cpu[0] = time.thread_time() - cpu
        return out

    mpc.step, mpc.prepare = timed_step, timed_prepare
    records = loop.run(duration, scenario.request, pushes=scenario.push_times())
    figures = evaluate(scenario, records)
    rows = np.array(ticks[WARM_UP:], dtype=float)
    return {"feedback_wall": 1e3 * rows[:, 0], "feedback_cpu": 1e3 * rows[:, 1],
            "prepare_cpu": 1e3 * rows[:, 2], "tick_cpu": 1e3 * (rows[:, 1] + rows[:, 2]),
            "prepared": rows[:, 3], "redone": rows[:, 4][rows[:, 3] > 0],
            "fell": bool(figures["fell"]), "vx_ratio": figures.get("vx_ratio")}


def stats(values: np.ndarray) -> dict:
    if not len(values):
        return {}
    return {"median": round(float(np.median(values)), 3),
            "p95": round(float(np.percentile(values, 95)), 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="walk_fwd_0.2", choices=sorted(SCENARIOS))
    parser.add_argument("--duration", type=float, default=10.0, help="sim s per walk")
    parser.add_argument("--rounds", type=int, default=2)
    opts = parser.parse_args()
    scenario = SCENARIOS[opts.scenario]
    runs: dict[str, list[dict]] = {"split": [], "whole": []}
    for _ in range(opts.rounds):
        for name in runs:
            runs[name].append(walk(scenario, opts.duration, name == "split"))
    out: dict = {"benchmark": "mpc_split", "scenario": opts.scenario,
                 "duration": opts.duration, "rounds": opts.rounds,
                 "load_average": round(os.getloadavg()[0], 2)}
    keys = ("feedback_wall", "feedback_cpu", "prepare_cpu", "tick_cpu")
    for name, walks in runs.items():
        joined = {k: np.concatenate([w[k] for w in walks]) for k in (*keys, "prepared",
                                                                      "redone")}
        out[name] = {**{k: stats(joined[k]) for k in keys},
                     "prepared_share": round(float(joined["prepared"].mean()), 3),
                     "redone_stages": stats(joined["redone"]),
                     "falls": sum(w["fell"] for w in walks),
                     "vx_ratio": [round(w["vx_ratio"], 3) for w in walks
                                  if w["vx_ratio"] is not None]}
    out["split_vs_whole"] = {k: round(out["split"][k]["median"] / out["whole"][k]["median"], 3)
                             for k in ("feedback_wall", "feedback_cpu", "tick_cpu")}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
