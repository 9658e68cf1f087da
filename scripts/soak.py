"""Soak: the real nodes over a long seeded random command profile with pushes, in
lockstep; resources, latencies and the bag over the run. Not a CI test.

* ``bringup --lockstep --record OUT/bag`` runs the stack; this script drives it as
  ``scenario_driver`` does (the seeded ``random_profile`` of
  ``nao_locomotion.loop.scenarios`` plus a 10 N, 0.1 s torso push in a random horizontal
  direction every ``PUSH_EVERY`` s of sim time) and reports the scenario's figures
  (fall, tracking) from ground truth;
* every 10 s (wall) it samples each node process's resident memory (VmRSS) and CPU
  time (utime + stime) from /proc, and reports per node the first and last RSS after
  the first minute, its growth (MB per hour of wall time, least squares) and the mean
  CPU (cores);
* from the bag, read with the independent ``mcap`` reader: the state→plan latency the
  simulator reports on ``/sim/diagnostics`` (median per 5 s window, wall) and the MPC's
  ``latency_ms`` (age of its inputs at publication) and ``clock_lag_ms`` on
  ``/mpc/diagnostics``, each as the median of the first and the last fifth of the run;
  the bag's completeness (every message decodes; ``/clock`` messages against the sim
  time covered; sensor stamps without gaps) and its size per minute of sim time.

Run: ``. scripts/ros_env.sh && nice -n 19 python scripts/soak.py runs/soak --minutes 30``
(lockstep: niceness costs time, not results).
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import rclpy
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from nao_bringup.scenario_driver import ScenarioDriver
from nao_locomotion.loop.scenarios import evaluate, random_profile

SAMPLE_PERIOD = 10.0  # s (wall)
PUSH_EVERY = 20.0     # s (sim)
PUSH_FORCE = 10.0     # N
SEED = 0
CLK_TCK = os.sysconf("SC_CLK_TCK")


def soak_scenario(minutes: float, seed: int):
    duration = 60.0 * minutes
    rng = np.random.default_rng(2000 + seed)
    pushes = []
    for k in range(1, int(duration / PUSH_EVERY)):
        angle = rng.uniform(0.0, 2.0 * math.pi)
        pushes.append((k * PUSH_EVERY, (round(PUSH_FORCE * math.cos(angle), 2),
                                        round(PUSH_FORCE * math.sin(angle), 2), 0.0)))
    return dataclasses.replace(random_profile(seed, duration), pushes=tuple(pushes),
                               name=f"soak_{minutes:g}min")


def children(pid: int) -> dict[str, int]:
    """Node name -> pid of the processes whose parent is ``pid``."""
    out = {}
    for entry in pathlib.Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            if int(stat.rsplit(")", 1)[1].split()[1]) != pid:
                continue
            argv = (entry / "cmdline").read_bytes().split(b"\0")
        except (OSError, IndexError, ValueError):
            continue
        script = next((a for a in argv[1:] if b"/lib/" in a), argv[0])
        out[pathlib.Path(script.decode()).name] = int(entry.name)
    return out


def sample(pids: dict[str, int]) -> dict[str, tuple[float, float]]:
    """Node -> (RSS MB, CPU s) now."""
    out = {}
    for name, pid in pids.items():
        try:
            status = pathlib.Path(f"/proc/{pid}/status").read_text()
            fields = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        rss = next(int(line.split()[1]) for line in status.splitlines()
                   if line.startswith("VmRSS:")) / 1024.0
        out[name] = (rss, (int(fields[11]) + int(fields[12])) / CLK_TCK)
    return out


class Sampler(threading.Thread):
    def __init__(self, parent: int):
        super().__init__(daemon=True)
        self.parent = parent
        self.rows: list[tuple[float, dict]] = []
        self.stop = threading.Event()

    def run(self) -> None:
        start = time.monotonic()
        while not self.stop.wait(SAMPLE_PERIOD if self.rows else 1.0):
            self.rows.append((time.monotonic() - start, sample(children(self.parent))))


def resource_figures(rows) -> dict:
    out = {}
    names = sorted({n for _, r in rows for n in r})
    for name in names:
        pts = [(t, r[name]) for t, r in rows if name in r]
        settled = [(t, rss) for t, (rss, _) in pts if t >= 60.0] or [(t, rss) for t, (rss, _)
                                                                      in pts]
        t, rss = np.array(settled).T
        slope = float(np.polyfit(t, rss, 1)[0]) * 3600.0 if len(t) > 2 else float("nan")
        cpu = (pts[-1][1][1] - pts[0][1][1]) / max(pts[-1][0] - pts[0][0], 1e-9)
        out[name] = {"rss_first_mb": round(rss[0], 1), "rss_last_mb": round(rss[-1], 1),
                     "rss_growth_mb_per_hour": round(slope, 1), "cpu_cores": round(cpu, 3)}
    return out


def diag_values(topics, topic: str, key: str) -> list[tuple[float, float]]:
    out = []
    for stamp, msg in topics.get(topic, []):
        for status in msg.status:
            for kv in status.values:
                if kv.key == key:
                    with_value = float(kv.value)
                    if math.isfinite(with_value):
                        out.append((stamp, with_value))
    return out


def first_last(values: list[tuple[float, float]]) -> dict:
    if len(values) < 5:
        return {"n": len(values)}
    v = np.array([x for _, x in values])
    fifth = max(1, len(v) // 5)
    return {"n": len(v), "first_fifth_median": round(float(np.median(v[:fifth])), 2),
            "last_fifth_median": round(float(np.median(v[-fifth:])), 2),
            "max": round(float(np.max(v)), 2)}


def bag_figures(bag: pathlib.Path) -> dict:
    path = bag / "bag_0.mcap"
    topics: dict[str, list] = {}
    counts: dict[str, int] = {}
    stamps: list[float] = []
    decoded = {"/sim/diagnostics", "/mpc/diagnostics", "/joint_states", "/sim/fallen"}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _s, channel, message, msg in reader.iter_decoded_messages(log_time_order=False):
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            if channel.topic == "/joint_states":
                stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
            elif channel.topic in decoded:
                topics.setdefault(channel.topic, []).append((message.log_time * 1e-9, msg))
    stamps.sort()
    span = stamps[-1] - stamps[0] if stamps else 0.0
    gaps = [b - a for a, b in itertools.pairwise(stamps)]
    return {
        "messages": sum(counts.values()), "topics": len(counts),
        "sim_time_covered_s": round(span, 2),
        "clock_messages": counts.get("/clock", 0),
        "joint_states_expected": round(span * 100) + 1,
        "joint_states": counts.get("/joint_states", 0),
        "largest_joint_state_gap_ms": round(1e3 * max(gaps, default=math.nan), 1),
        "size_mb": round(path.stat().st_size / 1e6, 2),
        "mb_per_sim_minute": round(path.stat().st_size / 1e6 / max(span / 60.0, 1e-9), 2),
        "fell": any(m.data for _, m in topics.get("/sim/fallen", [])),
        "sim_state_to_plan_ms": first_last(diag_values(topics, "/sim/diagnostics",
                                                       "latency_median_ms")),
        "mpc_input_age_ms": first_last(diag_values(topics, "/mpc/diagnostics", "latency_ms")),
        "mpc_clock_lag_ms": first_last(diag_values(topics, "/mpc/diagnostics",
                                                   "clock_lag_ms")),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--minutes", type=float, default=30.0, help="sim time")
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=False)
    scenario = soak_scenario(args.minutes, args.seed)
    log = open(args.out / "bringup.log", "wb")  # noqa: SIM115
    wall0 = time.monotonic()
    stack = subprocess.Popen(
        ["bringup", "--lockstep", "--record", str(args.out / "bag"),
         "--duration", str(scenario.duration + 60.0)],
        stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    sampler = Sampler(stack.pid)
    sampler.start()
    rclpy.init()
    driver = ScenarioDriver(scenario)
    try:
        while rclpy.ok() and not driver.done and stack.poll() is None:
            rclpy.spin_once(driver, timeout_sec=0.1)
    finally:
        records = driver.records
        driver.destroy_node()
        rclpy.try_shutdown()
        sampler.stop.set()
        if stack.poll() is None:
            os.killpg(stack.pid, signal.SIGINT)
        stack.wait(120)
        log.close()
    figures = {"scenario": scenario.name, "seed": args.seed,
               "wall_minutes": round((time.monotonic() - wall0) / 60.0, 1),
               "load_avg": os.getloadavg(),
               "walk": evaluate(scenario, records) if len(records) > 1 else {},
               "resources": resource_figures(sampler.rows),
               "bag": bag_figures(args.out / "bag")}
    (args.out / "soak.json").write_text(json.dumps(figures, indent=1, default=str))
    print(json.dumps(figures, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
