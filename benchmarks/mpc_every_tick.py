#!/usr/bin/env python3
"""Issue 14/13 figures of in-process scenario runs: failed MPC ticks and the landing tilt.

Runs the scenarios of :mod:`nao_locomotion.loop.scenarios` like ``scripts/run_scenarios.py``
and adds, from MuJoCo's ground truth at each tick, the tilt of each sole (angle between its
normal and the world's z, deg) at touchdown: the last tick a sole carries less than
``--contact-force`` before it carries more (at most one control period before contact),
and at the first tick it carries more. One JSON line per run, then one of totals.

Examples:
    python benchmarks/mpc_every_tick.py walk_fwd_0.3 --seeds 5 6
    python benchmarks/mpc_every_tick.py walk_fwd_0.3 --seeds 5 --set mpc.swing_tilt_gain=0
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import math

import numpy as np

from nao_locomotion.loop import LoopParams
from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS, evaluate
from nao_locomotion.loop.stack_loop import StackLoop
from nao_locomotion.model import SOLE_FRAMES
from nao_locomotion.sim.profiles import PROFILES


def sole_tilts(loop: StackLoop, sites) -> np.ndarray:
    """(2,) angle (deg) between each sole's normal and the world z axis (ground truth)."""
    zz = np.array([loop.sim.data.site_xmat[i][8] for i in sites])
    return np.degrees(np.arccos(np.clip(zz, -1.0, 1.0)))


def run(scenario, params: LoopParams, contact_force: float):
    """(records, touchdown tilts before contact (deg), tilts at first contact (deg))."""
    loop = StackLoop(scenario.loop_params(params))
    sites = [loop.sim.mj.site_id[s] for s in SOLE_FRAMES]
    pushes = dict(scenario.push_times())
    records, before, after = [], [], []
    airborne = np.zeros(2, bool)
    last_tilt = np.zeros(2)
    for _ in range(round((scenario.duration + scenario.offset) / params.control_period)):
        for t_push in [t for t in pushes if t <= loop.sim.time + 1e-9]:
            loop.push(pushes.pop(t_push))
        record = loop.tick(lambda t: scenario.request(t))
        records.append(record)
        tilt = sole_tilts(loop, sites)
        loaded = record.true_sole_force_z > contact_force
        for foot in np.flatnonzero(airborne & loaded):
            before.append(float(last_tilt[foot]))
            after.append(float(tilt[foot]))
        airborne, last_tilt = ~loaded, tilt
        if record.fallen:
            break
    return records, before, after


def _jsonable(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        value = value.item()
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _stats(values) -> list[float | None]:
    if not len(values):
        return [None, None, None]
    return [round(float(f(values)), 3) for f in
            (np.median, lambda v: np.percentile(v, 95), np.max)]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("names", nargs="+", help="scenario names or glob patterns")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--set", nargs="+", default=[], metavar="GROUP.NAME=VALUE",
                        help="overrides as run_scenarios.py (nao_locomotion.loop.overrides)")
    parser.add_argument("--profile", choices=PROFILES, default="ideal",
                        help="simulator profile (default ideal, as run_scenarios.py)")
    parser.add_argument("--duration", type=float, help="cut every scenario to this (s)")
    parser.add_argument("--contact-force", type=float, default=2.0,
                        help="true normal force (N) above which a sole is in contact")
    args = parser.parse_args(argv)
    try:
        params = loop_params(args.set, args.profile)
    except (ValueError, TypeError) as exc:  # OverrideError, ParameterError, unknown field
        parser.error(str(exc))
    names = [n for p in args.names for n in SCENARIOS if fnmatch.fnmatch(n, p)]
    totals = {"ticks": 0, "failures": 0, "falls": 0, "slack_ticks": 0, "causes": {}}
    tilts_before, tilts_after, solve, slack = [], [], [], []
    for name in names:
        for seed in args.seeds:
            scenario = SCENARIOS[name].with_seed(seed)
            if args.duration:
                scenario = scenario.shortened(args.duration)
            records, before, after = run(scenario, params, args.contact_force)
            figures = evaluate(scenario, records)
            ok = np.array([r.mpc_ok for r in records])
            times = np.array([r.solve_time for r in records])
            slacks = np.array([r.mpc_slack for r in records])[ok]
            row = {"profile": args.profile, "set": " ".join(args.set),
                   **{k: _jsonable(v) for k, v in figures.items()},
                   "touchdowns": len(before), "tilt_before_contact_deg": _stats(before),
                   "tilt_at_contact_deg": _stats(after),
                   "solve_ms_median_p95": _stats(1e3 * times)[:2],
                   "active_slack_median_max": _stats(slacks[slacks > 1e-5])[::2]}
            print(json.dumps(row), flush=True)
            totals["ticks"] += len(records)
            totals["failures"] += int((~ok).sum())
            totals["falls"] += bool(figures["fell"])
            totals["slack_ticks"] += int(figures["slack_ticks"])
            for cause, n in figures["mpc_failure_causes"].items():
                totals["causes"][cause] = totals["causes"].get(cause, 0) + n
            tilts_before += before
            tilts_after += after
            solve.append(times)
            slack.append(slacks[slacks > 1e-5])
    times, slacks = np.concatenate(solve), np.concatenate(slack)
    totals.update(failures_per_10k=round(1e4 * totals["failures"] / max(totals["ticks"], 1), 2),
                  tilt_before_contact_deg=_stats(tilts_before),
                  tilt_at_contact_deg=_stats(tilts_after),
                  solve_ms_median_p95=_stats(1e3 * times)[:2],
                  active_slack_median_p95_max=_stats(slacks), summary=True)
    print(json.dumps(totals), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
