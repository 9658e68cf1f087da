"""Benchmark of the ``centroidal_mpc`` node's CPU per tick, split into the MPC and the rest.

A recorded lockstep walk (a bag of ``bringup --lockstep --profile walk``) is replayed into
a real :class:`~nao_mpc_ros.centroidal_mpc_node.CentroidalMpcNode` in this process: its
``/clock``, ``/state_estimate/odom``, ``/gait/contact_schedule``,
``/gait/cmd_vel_filtered`` and ``/joint_states`` messages, deserialised, are handed to the
node's callbacks in the bag's order, without an executor (``/joint_states`` through the
node's polled reader, ``/clock`` to its time source, the input watchdog once per control
period of sim time). The node publishes on DDS with no subscriber, so publishing here is
a lower bound of what a subscribed topic costs. Per tick, thread CPU (µs):

* ``tick``: the node's whole tick (``_run_tick``: inputs, ``MpcTick.step``, publishing,
  the next tick's preparation);
* ``mpc_step`` (``CentroidalMPC.step``) and ``mpc_prepare`` (``CentroidalMPC.prepare``):
  the controller's work (every tick prepares the next, whatever the wall time left);
* ``node_rest`` = ``tick`` - ``mpc_step`` - ``mpc_prepare``: the tick's message handling
  and glue; ``publish``: the publishers' calls within it;
* ``other_callbacks``: the callbacks between ticks (estimates that start no tick,
  schedules, commands, the watchdog), summed per tick.

The same-process baseline is rclpy's deserialisation of one tick's inputs (estimate,
schedule, joint states), the ratios compare runs under different machine load.
``--digest`` also hashes every plan and sole wrench message (deserialised; this costs CPU,
so its tick figures are not the node's): two versions of the node that plan the same
print the same digest. Prints ONE JSON line.

Usage: ``python benchmarks/bench_mpc_node.py BAG [--ticks 1000] [--digest]
[--set name=value ...]`` (node parameters on top of config/centroidal_mpc.yaml and
config/stack_timing.yaml; the defaults ``compensate_latency=false`` and
``real_time_iteration=true``: lockstep input with the wall clock's split tick).
"""

from __future__ import annotations

import argparse
import gc
import hashlib
import json
import os
import pathlib
import time

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory

from nao_locomotion.bag.reader import BagReader
from nao_mpc_ros.centroidal_mpc_node import JOINTS_TOPIC, CentroidalMpcNode
from nao_ros_common.conversions import stamp_to_seconds

CONFIG = pathlib.Path(__file__).resolve().parents[1] / "config"
TYPES = {"/clock": Clock, "/state_estimate/odom": Odometry,
         "/gait/contact_schedule": JointTrajectory, "/gait/cmd_vel_filtered": TwistStamped,
         JOINTS_TOPIC: JointState}
DEFAULTS = ("compensate_latency:=false", "real_time_iteration:=true")
WARM_UP = 20  #: ticks left out of the figures


def stats(us: list[float]) -> dict:
    a = np.asarray(us)
    return {"median": round(float(np.median(a)), 1), "p95": round(float(np.percentile(a, 95)), 1),
            "mean": round(float(np.mean(a)), 1)}


class Timed:
    """Wraps a callable, summing its thread CPU into ``self.total`` (s) over ``calls``."""

    def __init__(self, call):
        self.call, self.total, self.calls = call, 0.0, 0

    def __call__(self, *args, **kwargs):
        start = time.thread_time()
        try:
            return self.call(*args, **kwargs)
        finally:
            self.total += time.thread_time() - start
            self.calls += 1


def replay(bag: pathlib.Path, ticks: int, overrides: list[str], digest: bool) -> dict:
    args = ["--ros-args", "--params-file", str(CONFIG / "centroidal_mpc.yaml"),
            "--params-file", str(CONFIG / "stack_timing.yaml"), "-p", "use_sim_time:=true"]
    for o in (*DEFAULTS, *overrides):
        args += ["-p", o.replace("=", ":=", 1) if ":=" not in o else o]
    rclpy.init(args=args)
    node = CentroidalMpcNode()
    try:
        return _run(node, bag, ticks, digest)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _run(node: CentroidalMpcNode, bag: pathlib.Path, ticks: int, digest: bool) -> dict:
    mpc = node.mpc
    step, prepare = Timed(mpc.step), Timed(mpc.prepare)
    mpc.step, mpc.prepare = step, prepare
    publishers = [node.pub_plan, *node.pub_wrench, node.pub_path, node.pub_markers,
                  node.pub_diag]
    timed_pubs = [Timed(p.publish) for p in publishers]
    for p, t in zip(publishers, timed_pubs, strict=True):
        p.publish = t
    hashed = hashlib.sha256()
    if digest:
        for p in (node.pub_plan, *node.pub_wrench):
            publish = p.publish

            def hashing(msg, publish=publish, kind=p.msg_type):
                # Through the wire both ways: objects and raw bytes hash alike.
                wire = msg if isinstance(msg, bytes) else serialize_message(msg)
                hashed.update(repr(deserialize_message(wire, kind)).encode())
                publish(msg)
            p.publish = hashing
    pending_joints: list[tuple[bytes, dict]] = []

    def take(topic):
        out = list(pending_joints) if topic == JOINTS_TOPIC else []
        pending_joints.clear()
        return out

    node._joint_reader.take = take
    run_tick = node._run_tick
    rows: list[tuple[float, ...]] = []
    last = {"step": 0.0, "prepare": 0.0, "publish": 0.0}

    def timed_tick(t, seen):
        start = time.thread_time()
        run_tick(t, seen)
        tick = time.thread_time() - start
        published = sum(p.total for p in timed_pubs)
        rows.append((tick, step.total - last["step"], prepare.total - last["prepare"],
                     published - last["publish"]))
        last.update(step=step.total, prepare=prepare.total, publish=published)

    node._run_tick = timed_tick
    # Every tick prepares the next: whether one would end in time is a wall-clock matter
    # (this machine's load), not the CPU a tick costs.
    prepare_next = node.tick.prepare_next
    node.tick.prepare_next = lambda time_left=None: prepare_next(None)
    callbacks = {"/state_estimate/odom": node._on_estimate,
                 "/gait/contact_schedule": node._on_schedule,
                 "/gait/cmd_vel_filtered": node._on_command}
    gc.collect()
    gc.freeze()
    period = node.params["control_period"]
    next_watch = -np.inf
    callback_cpu, baseline = 0.0, []
    inputs: list[float] = []
    for raw in BagReader(bag).messages(list(TYPES)):
        start = time.perf_counter()
        msg = deserialize_message(raw.data, TYPES[raw.topic])
        if raw.topic != "/clock":
            inputs.append(time.perf_counter() - start)
        if raw.topic == "/clock":
            node._time_source.clock_callback(msg)
            now = stamp_to_seconds(msg.clock)
            if now >= next_watch:
                next_watch = (np.floor(now / period) + 1.0) * period
                callback_start = time.thread_time()
                node._watch_inputs()
                callback_cpu += time.thread_time() - callback_start
            continue
        if raw.topic == JOINTS_TOPIC:
            pending_joints.append((raw.data, {}))
            continue
        callback_start = time.thread_time()
        callbacks[raw.topic](msg)
        callback_cpu += time.thread_time() - callback_start
        if raw.topic == "/state_estimate/odom":
            baseline.append(sum(inputs))
            inputs = []
        if len(rows) >= ticks + WARM_UP:
            break
    table = 1e6 * np.array(rows[WARM_UP:])
    if not len(table):
        raise SystemExit(f"{bag}: no tick after the first {WARM_UP}")
    tick, mpc_step, mpc_prepare, publish = table.T
    rest = tick - mpc_step - mpc_prepare
    other = (callback_cpu - sum(r[0] for r in rows)) / len(rows)
    base = stats(1e6 * np.array(baseline[WARM_UP:]))
    out = {"ticks": len(table), "tick_us": stats(tick), "mpc_step_us": stats(mpc_step),
           "mpc_prepare_us": stats(mpc_prepare), "node_rest_us": stats(rest),
           "publish_us": stats(publish),
           "publish_us_per_call": {p.topic_name: round(1e6 * t.total / max(t.calls, 1), 1)
                                   for p, t in zip(publishers, timed_pubs, strict=True)},
           "other_callbacks_us_per_tick": round(1e6 * other, 1),
           "baseline_deserialize_inputs_us": base,
           "node_rest_to_baseline_ratio": round(float(np.median(rest)) / base["median"], 2),
           "stats": dict(node.tick.stats)}
    if digest:
        out["plan_digest"] = hashed.hexdigest()[:16]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("bag", type=pathlib.Path)
    parser.add_argument("--ticks", type=int, default=1000)
    parser.add_argument("--digest", action="store_true", help="hash the plans sent")
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE")
    opts = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    figures = replay(opts.bag, opts.ticks, opts.set, opts.digest)
    print(json.dumps({"benchmark": "mpc_node", "bag": str(opts.bag),
                      "load_average_1min": round(os.getloadavg()[0], 2),
                      "settings": [*DEFAULTS, *opts.set], **figures}))


if __name__ == "__main__":
    main()
