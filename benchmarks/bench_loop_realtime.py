"""Benchmark of the closed loop over the real nodes: the wall clock against lockstep.

Each *mode* starts the stack, recorder on, drives one walking scenario's ``/cmd_vel``
(from ``nao_locomotion.loop.scenarios``, timed from the controller's take-over: its
first ``/mpc/diagnostics``) and reads the bag (``run_figures.py``):

* ``nodes``: every node started by hand as the README shows (``install/`` executables,
  shipped YAMLs, ``use_sim_time`` for all but the simulator): what a user gets;
* ``nodes_before``: the same with the previous defaults that cost the CPU — sensors at
  500 Hz, rclpy's SingleThreadedExecutor, the MPC's tick without its real-time iteration
  split, every node at the same niceness — for a before/after in one run;
* ``nodes_full_tick``: ``nodes`` with the MPC solving each tick whole after its estimate
  (``real_time_iteration:=false``);
* ``wall``, ``bounded``, ``one_period``, ``lockstep``: through ``bringup`` with
  ``--max-controller-lag -1 / 0 / 0.02`` or ``--lockstep``.

One JSON line: per mode the figures of ``run_figures`` plus each node's CPU (% of one
core, from /proc, from a third into the run) and their total; the RTF ratio of each
mode to lockstep when it ran; and the host's speed before and after the runs
(``host_speed.py``: a standing MPC tick in this process, ms), without which a wall-clock
figure of this shared machine cannot be compared with another day's.

Usage: ``python benchmarks/bench_loop_realtime.py [--scenario NAME] [--duration S]
[--modes nodes wall lockstep ...]``; e.g. ``--scenario stand_60s``,
``--scenario walk_fwd_0.2 --duration 60``, ``--scenario random_60s``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pathlib
import subprocess
import tempfile
import threading
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from host_speed import mpc_tick_ms
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from run_figures import run_figures

from nao_bringup.stack_layout import STACK, TIMING_CONFIG
from nao_locomotion.loop.scenarios import SCENARIOS
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_ros_common import qos

WORKSPACE = pathlib.Path(__file__).resolve().parent.parent
INSTALL = WORKSPACE / "install"
CONFIG = WORKSPACE / "config"
BRINGUP_MODES = {"wall": ["--max-controller-lag", "-1"],
                 "bounded": ["--max-controller-lag", "0"],
                 "one_period": ["--max-controller-lag", "0.02"], "lockstep": ["--lockstep"]}
FULL_TICK = ["-p", "real_time_iteration:=false"]
EQUAL = ["-p", "nice_adjustment:=0"]  #: every node at the niceness it inherits
#: (environment, extra arguments per node) of each node-by-node mode
NODE_MODES: dict[str, tuple[dict, dict]] = {
    "nodes": ({}, {}),
    "nodes_before": ({"NAO_ROS_EXECUTOR": "single"},
                     {"mujoco_sim": ["-p", "publish_rate:=500.0"],
                      "centroidal_mpc": [*FULL_TICK, *EQUAL], "state_estimator": EQUAL,
                      "gait_scheduler": EQUAL, "recorder": EQUAL}),
    "nodes_full_tick": ({}, {"centroidal_mpc": FULL_TICK}),
}
TICKS_PER_SECOND = os.sysconf("SC_CLK_TCK")


def _exe(package: str, name: str) -> str:
    return str(INSTALL / package / "lib" / package / name)


def readme_commands(bag: pathlib.Path, extra: dict[str, list[str]]) -> dict[str, list[str]]:
    """The README's node-by-node lines (recorder first, as a user records a run)."""
    out = {"recorder": [_exe("nao_recording", "recorder"), "--ros-args", "--params-file",
                        str(CONFIG / "recorder.yaml"), "-p", "use_sim_time:=true",
                        "-p", f"output_dir:={bag}"]}
    for package, name in STACK:
        args = ["--ros-args", "--params-file", str(CONFIG / f"{name}.yaml"),
                "--params-file", str(CONFIG / TIMING_CONFIG)]
        args += [] if name == "mujoco_sim" else ["-p", "use_sim_time:=true"]
        out[name] = [_exe(package, name), *args, *extra.get(name, [])]
    return out


def _cpu_seconds(pid: int) -> float:
    fields = pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS_PER_SECOND


def _children(parent: int) -> dict[str, int]:
    found = {}
    for entry in pathlib.Path("/proc").iterdir():
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            if entry.name.isdigit() and int(fields[1]) == parent:
                argv = (entry / "cmdline").read_bytes().split(b"\0")
                found[pathlib.Path(argv[1].decode()).name] = int(entry.name)
        except (OSError, IndexError, ValueError):
            continue
    return found


class CpuSampler(threading.Thread):
    """Samples the CPU seconds of named processes once a second."""

    def __init__(self, pids):
        super().__init__(daemon=True)
        self.pids, self.samples, self.running = pids, [], True

    def run(self) -> None:
        while self.running:
            found = {}
            for name, pid in self.pids().items():
                try:
                    found[name] = _cpu_seconds(pid)
                except OSError:
                    continue
            self.samples.append((time.monotonic(), found))
            time.sleep(1.0)

    def shares(self) -> dict[str, float]:
        """% of one core per process from a third into the run to the last sample in
        which all of them still ran; ``total`` leaves bringup out."""
        if len(self.samples) < 4:
            return {}
        w0, c0 = self.samples[len(self.samples) // 3]
        w1, c1 = next(((w, c) for w, c in reversed(self.samples) if set(c0) <= set(c)),
                      (w0, c0))
        if w1 <= w0:
            return {}
        out = {n: round(100.0 * (c1[n] - c0[n]) / (w1 - w0), 1) for n in c0}
        out["total"] = round(sum(v for n, v in out.items() if n != "bringup"), 1)
        return out


class CommandDriver(Node):
    """Publishes the scenario's request at 20 Hz of sim time from the take-over."""

    def __init__(self, scenario, context):
        super().__init__("bench_command", context=context, parameter_overrides=[
            Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self.scenario, self.start, self.sim_time = scenario, None, 0.0
        self.pub = self.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
        self.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        self.create_subscription(DiagnosticArray, "/mpc/diagnostics", self._on_diag,
                                 qos.COMMAND)
        self.create_timer(0.05, self._publish)

    def _on_clock(self, msg) -> None:
        self.sim_time = msg.clock.sec + 1e-9 * msg.clock.nanosec

    def _on_diag(self, msg) -> None:
        if self.start is None:
            self.start = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec

    @property
    def elapsed(self) -> float:
        return -1.0 if self.start is None else self.sim_time - self.start

    def _publish(self) -> None:
        if self.start is None:
            return
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = self.scenario.request(self.elapsed)
        self.pub.publish(msg)


def run(mode: str, scenario, bag: pathlib.Path, domain: int, timeout: float) -> dict:
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
    procs: dict[str, subprocess.Popen] = {}
    log = open(bag.parent / f"{mode}.log", "w")  # noqa: SIM115 (closed below)
    if mode in NODE_MODES:
        extra_env, extra = NODE_MODES[mode]
        for name, cmd in readme_commands(bag, extra).items():
            procs[name] = subprocess.Popen(cmd, env={**env, **extra_env}, stdout=log,
                                           stderr=subprocess.STDOUT)
            if name == "recorder":
                time.sleep(1.0)  # subscribed before the simulator's first messages
        sampler = CpuSampler(lambda: {n: p.pid for n, p in procs.items()})
    else:
        procs["bringup"] = subprocess.Popen(
            [_exe("nao_bringup", "bringup"), "--record", str(bag), *BRINGUP_MODES[mode]],
            env=env, stdout=log, stderr=subprocess.STDOUT)
        sampler = CpuSampler(lambda: {**_children(procs["bringup"].pid),
                                      "bringup": procs["bringup"].pid})
    sampler.start()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    context = rclpy.Context()
    rclpy.init(context=context)
    driver = CommandDriver(scenario, context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(driver)
    end = time.monotonic() + timeout
    try:
        while driver.elapsed < scenario.duration and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
            if any(p.poll() is not None for p in procs.values()):
                break
    finally:
        sampler.running = False
        order = ["bringup", "mujoco_sim", "centroidal_mpc", "gait_scheduler",
                 "state_estimator", "recorder"]
        for name in sorted(procs, key=order.index):
            procs[name].send_signal(2)
            procs[name].wait(30)
        executor.shutdown()
        driver.destroy_node()
        rclpy.shutdown(context=context)
        log.close()
    return {**run_figures(bag), "cpu_percent": sampler.shares()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default="walk_fwd_0.2", choices=sorted(SCENARIOS))
    parser.add_argument("--duration", type=float, help="scenario length (s of sim time)")
    parser.add_argument("--modes", nargs="+", default=["nodes", "nodes_before", "lockstep"],
                        choices=[*NODE_MODES, *BRINGUP_MODES])
    parser.add_argument("--timeout", type=float, default=900.0, help="wall s per mode")
    parser.add_argument("--keep", type=pathlib.Path, help="keep the bags and logs here")
    opts = parser.parse_args()
    scenario = SCENARIOS[opts.scenario]
    if opts.duration:
        scenario = dataclasses.replace(scenario, duration=opts.duration)
    reference = CentroidalMPC(MpcConfig())  # built once: a start-up takes seconds
    host = {"before": mpc_tick_ms(mpc=reference)}
    with tempfile.TemporaryDirectory() as tmp:
        root = opts.keep or pathlib.Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        results = {mode: run(mode, scenario, root / mode, 120 + os.getpid() % 50 + i,
                             opts.timeout) for i, mode in enumerate(opts.modes)}
    host["after"] = mpc_tick_ms(mpc=reference)
    base = results.get("lockstep", {}).get("rtf")
    print(json.dumps({
        "benchmark": "loop_realtime", "scenario": scenario.name,
        "duration_s": scenario.duration, "load_average_1min": round(os.getloadavg()[0], 2),
        "host_mpc_standing_tick_ms": host,
        **results, "rtf_ratio_to_lockstep": {m: round(r["rtf"] / base, 3)
                                             for m, r in results.items()
                                             if base and m != "lockstep" and "rtf" in r}}))


if __name__ == "__main__":
    main()
