#!/usr/bin/env python3
"""Run walking scenarios in-process (StackLoop) and print one JSON line of figures each.

Examples:
    python scripts/run_scenarios.py --list
    python scripts/run_scenarios.py walk_fwd_0.2 --seeds 0 1 2
    python scripts/run_scenarios.py 'push_stand_*' --markdown /tmp/pushes.md
    python scripts/run_scenarios.py walk_fwd_0.3 --set mpc.w_foothold=2e4 gait.swing_duration=0.25
    python scripts/run_scenarios.py walk_fwd_0.3 random_60s --seeds 5 6 --summary
    python scripts/run_scenarios.py walk_fwd_0.3 --profile nao --set sim.plant_seed=1
    python scripts/run_scenarios.py walk_fwd_0.2 stand_60s --seeds 0 1 2 3 4 \\
        --profile ideal nao --jobs 2    # 20 runs in 2 processes, rows in this order
    python scripts/run_scenarios.py walk_fwd_0.2 --profile nao \\
        --set sim.plant_seed=1 --set sim.plant_seed=2 --set sim.plant_seed=3 --jobs 2
    python scripts/run_scenarios.py --rows runs/a.jsonl runs/b.jsonl --table   # no runs

``--profile`` picks the simulator profile(s) (``ideal``: the simulator without the NAO
models, ``nao``: NAO's drives, delays and sensors, and the estimator integrating yaw
from the gyro; :mod:`nao_locomotion.sim.profiles`). ``--set`` overrides a parameter of
the loop: ``mpc.<MpcConfig field>``, ``gait.<name>``, ``filter.<name>`` (command
filter), ``estimator.<name>``, ``lowlevel.<LowLevelParams field>`` (e.g.
``lowlevel.control_mode=stiffness``: NAO's position/stiffness interface), ``tick.<name>``
(the MPC tick's ``MpcTickParams``, e.g. ``tick.fall_tilt=0.6``), ``sim.<name>`` (any
simulator parameter by its name in ``config/mujoco_sim.yaml``, e.g. ``sim.plant_seed=1``
or ``sim.motor_model=true``), ``loop.<LoopParams field>`` (e.g. ``loop.schedule_delay=1``,
or ``loop.plan_latency=0.02``: plans reach the low level 20 ms of sim time late, as in
real time).
"""

from __future__ import annotations

import argparse
import ctypes
import fnmatch
import json
import math
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nao_locomotion.loop.overrides import loop_params
from nao_locomotion.loop.scenarios import SCENARIOS, run_scenario
from nao_locomotion.sim.profiles import PROFILES

PR_SET_PDEATHSIG = 1  #: prctl option (linux/prctl.h)

COLUMNS = ("scenario", "seed", "fell", "fall_time", "vx_mean", "vx_ratio", "vy_mean", "wz_mean",
           "width_mean_m", "slip_max_mm", "stop_time", "drift_fraction", "vel_rmse",
           "orient_err_max_deg", "yaw_drift_deg", "joint_speed_p99",
           "torque_saturation_share", "solve_ms_median", "mpc_failures",
           "slack_ticks", "slack_max", "violation_max")


def _cell(value) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.3g}"
    return "" if value is None else str(value)


def markdown(rows: list[dict]) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(_cell(r.get(c)) for c in COLUMNS) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def _stats(rows: list[dict], key: str) -> list[float]:
    return [r[key] for r in rows if isinstance(r.get(key), (int, float))
            and not isinstance(r.get(key), bool) and math.isfinite(r[key])]


def _spread(values: list[float], fmt: str = "{:.2f}") -> str:
    """mean [min–max] of ``values`` ('' when none)."""
    if not values:
        return ""
    mean = fmt.format(sum(values) / len(values))
    if len(values) == 1:
        return mean
    return f"{mean} [{fmt.format(min(values))}–{fmt.format(max(values))}]"


def _falls(rows: list[dict]) -> str:
    times = [f"{r['fall_time']:.1f}" for r in rows if r["fell"]]
    return f"{len(times)}" + (f" ({', '.join(times)} s)" if times else "")


def _speed_ratio(rows: list[dict]) -> str:
    for axis in ("vx", "vy", "wz"):
        values = _stats(rows, f"{axis}_ratio")
        if values:
            return f"{axis} {_spread(values)}"
    return ""


def _largest(rows: list[dict], key: str, fmt: str = "{:.2f}", absolute: bool = False) -> str:
    values = [abs(v) if absolute else v for v in _stats(rows, key)]
    return fmt.format(max(values)) if values else ""


#: The columns of the table over seeds (``--table``): header and cell of a group's rows.
#: A new figure is one more entry.
TABLE: tuple[tuple[str, Callable[[list[dict]], str]], ...] = (
    ("runs", lambda rows: str(len(rows))),
    ("falls (at)", _falls),
    ("speed ratio mean [min–max]", _speed_ratio),
    ("leg speed p99 (rad/s), largest", lambda rows: _largest(rows, "joint_speed_p99")),
    ("ticks > 6.4 rad/s", lambda rows: _spread(_stats(rows, "ticks_over_6_4"), "{:.1%}")),
    ("max leg speed / its no-load", lambda rows: _largest(rows, "leg_speed_over_no_load_max")),
    ("torque-saturated", lambda rows: _spread(_stats(rows, "torque_saturation_share"),
                                              "{:.1%}")),
    ("drift (of path)", lambda rows: _spread(_stats(rows, "drift_fraction"), "{:.1%}")),
    ("yaw drift, largest (°)", lambda rows: _largest(rows, "yaw_drift_deg", absolute=True)),
    ("MPC failures / 10k ticks", lambda rows: _spread(_stats(rows, "failures_per_10k"),
                                                      "{:.0f}")),
    ("hottest motor (°C)", lambda rows: _largest(rows, "motor_temperature_max", "{:.1f}")),
)


def table(rows: list[dict]) -> str:
    """A markdown table of ``rows`` grouped by scenario, profile and ``--set`` (in order of
    first appearance): the :data:`TABLE` columns over each group's seeds."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["profile"], r.get("set", "")), []).append(r)
    head = ["scenario", "profile", "set", *(h for h, _ in TABLE)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for (name, profile, settings), group in groups.items():
        cells = [name, profile, settings, *(cell(group) for _, cell in TABLE)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _jsonable(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return _jsonable(value.item())
    return value


def summary(rows: list[dict]) -> dict:
    """Totals over runs: MPC ticks, failed ticks (per 10,000, by cause), slacks, falls."""
    ticks = sum(r["ticks"] for r in rows)
    failures = sum(r["mpc_failures"] for r in rows)
    causes: dict[str, int] = {}
    for r in rows:
        for cause, n in r["mpc_failure_causes"].items():
            causes[cause] = causes.get(cause, 0) + n
    slack = [r["slack_max"] for r in rows if r["slack_max"] is not None]
    violation = [r["violation_max"] for r in rows if r["violation_max"] is not None]
    return {"summary": True, "runs": len(rows), "ticks": ticks, "mpc_failures": failures,
            "failures_per_10k": 1e4 * failures / max(ticks, 1),
            "mpc_failure_causes": dict(sorted(causes.items())),
            "slack_ticks": sum(r["slack_ticks"] for r in rows),
            "accepted_iterates": sum(r["accepted_iterates"] for r in rows),
            "slack_max": max(slack, default=None),
            "violation_max": max(violation, default=None),
            "falls": sum(bool(r["fell"]) for r in rows),
            "slip_max_mm": max((r["slip_max_mm"] for r in rows
                                if r["slip_max_mm"] is not None), default=None)}


@dataclass(frozen=True)
class Run:
    """One run of a sweep: a scenario at a seed on a profile with ``--set`` overrides."""

    name: str
    seed: int
    profile: str
    settings: tuple[str, ...] = ()
    duration: float | None = None


def run_one(run: Run, dump: Path | None = None) -> dict:
    """The figures (one JSON-able row) of ``run``; its records saved to ``dump`` (npz).
    A run depends on nothing but ``run``, so it gives the same row in any process."""
    params = loop_params(list(run.settings), run.profile)
    scenario = SCENARIOS[run.name].with_seed(run.seed, params.command_filter)
    if run.duration:
        scenario = scenario.shortened(run.duration)
    figures, records = run_scenario(scenario, params)
    if dump is not None:
        dump.mkdir(parents=True, exist_ok=True)
        fields = records[0].__dataclass_fields__
        np.savez(dump / f"{run.name}_{run.profile}_s{run.seed}.npz", **{
            f: np.array([getattr(r, f) for r in records]) for f in fields})
    return {"profile": run.profile, "set": " ".join(run.settings),
            **{k: _jsonable(v) for k, v in figures.items()}}


def _die_with_the_sweep() -> None:
    """Pool initializer: the worker gets SIGTERM when the sweep's process dies (Linux's
    PR_SET_PDEATHSIG), so a sweep killed with ``kill`` leaves no runs computing on."""
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() == 1:  # the sweep died before the line above took effect
        os._exit(1)


def sweep(runs: list[Run], jobs: int = 1, dump: Path | None = None) -> Iterator[dict]:
    """The rows of ``runs`` in their order, computed in ``jobs`` processes (spawned: a
    worker shares no state with this one)."""
    if jobs <= 1:
        yield from (run_one(r, dump) for r in runs)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context,
                             initializer=_die_with_the_sweep) as pool:
        yield from pool.map(run_one, runs, [dump] * len(runs))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("names", nargs="*", help="scenario names or glob patterns")
    parser.add_argument("--all", action="store_true", help="run every scenario")
    parser.add_argument("--list", action="store_true", help="list the scenarios and exit")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0],
                        help="seeds (0 = nominal start phase and noise seed 0)")
    parser.add_argument("--duration", type=float, help="cut every scenario to this (s)")
    parser.add_argument("--set", nargs="+", action="append", metavar="GROUP.NAME=VALUE",
                        help="overrides; repeat --set for variants, each run with every one")
    parser.add_argument("--profile", choices=PROFILES, nargs="+", default=["ideal"],
                        help="simulator profile(s) (default ideal)")
    parser.add_argument("--jobs", type=int, default=1,
                        help="parallel processes (the rows and their order do not change)")
    parser.add_argument("--markdown", type=Path, help="append a markdown table to this file")
    parser.add_argument("--dump", type=Path, help="save each run's records (npz) here")
    parser.add_argument("--summary", action="store_true",
                        help="print a last line of totals (failed MPC ticks per 10,000, ...)")
    parser.add_argument("--table", action="store_true",
                        help="print a markdown table over the seeds of each scenario/profile")
    parser.add_argument("--rows", type=Path, nargs="+",
                        help="take the rows from these files (this script's output) instead "
                             "of running; with --table, --markdown, --summary")
    args = parser.parse_args(argv)
    if args.list:
        for name, s in SCENARIOS.items():
            print(f"{name:24s} {s.duration:5.1f} s  segments={list(s.segments)} "
                  f"pushes={list(s.pushes)}")
        return 0
    if args.rows:
        rows = [json.loads(line) for path in args.rows for line in path.read_text().splitlines()
                if line.strip() and "summary" not in json.loads(line)]
        report(rows, args)
        return 0
    names = list(SCENARIOS) if args.all else [
        n for pattern in args.names for n in SCENARIOS if fnmatch.fnmatch(n, pattern)]
    if not names:
        parser.error("no scenario selected (see --list)")
    variants = [tuple(v) for v in args.set or [[]]]
    for profile in args.profile:
        for settings in variants:
            try:  # a bad --set fails here, before any run
                loop_params(list(settings), profile)
            except (ValueError, TypeError) as exc:  # OverrideError, ParameterError, unknown field
                parser.error(str(exc))
    runs = [Run(name, seed, profile, settings, args.duration) for name in names
            for profile in args.profile for settings in variants for seed in args.seeds]
    rows = []
    for row in sweep(runs, args.jobs, args.dump):
        rows.append(row)
        print(json.dumps(row), flush=True)
    report(rows, args)
    return 0


def report(rows: list[dict], args: argparse.Namespace) -> None:
    """What the options ask for after the rows: totals, the table, the markdown file."""
    if args.summary:
        print(json.dumps(summary(rows)), flush=True)
    if args.table:
        print(table(rows), end="", flush=True)
    if args.markdown:
        with args.markdown.open("a") as out:
            out.write(markdown(rows))


if __name__ == "__main__":
    sys.exit(main())
