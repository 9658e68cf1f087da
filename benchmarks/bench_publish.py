"""Benchmark of one publish to other processes: what a 100 Hz sensor topic costs its
publisher, by reliability, Fast DDS publication mode and number of subscribers.

A publisher (a child process per variant, the stack's DDS defaults:
``localhost_by_default``) sends the simulator's 25-joint JointState at 100 Hz for
``--seconds`` to ``k`` subscriber processes (a Python callback that drops the message,
spun as the nodes are: ``nao_ros_common.runner.spin``). Per variant: wall µs of
``publish()`` (median, p95), the publisher's CPU µs per message
(``time.process_time``), and the subscribers' CPU (% of a core, summed, from /proc).
The baseline, in the same process, is ``serialize_message`` of the same message: the
part of a publish that is Python to CDR, whatever the transport.

Variants: ``reliable`` / ``best_effort`` reader and writer QoS; ``sync`` / ``async``
(``RMW_FASTRTPS_PUBLICATION_MODE``); ``--subscribers`` counts.

Usage: ``python benchmarks/bench_publish.py [--seconds 5] [--subscribers 0 1 4]``;
one JSON line.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import subprocess
import sys
import time

import numpy as np

RATE = 100.0  # Hz
DOMAIN = 91
SETTLE = 3.0  # s: subscribers discovered and matched before timing


def _qos(reliability: str):
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=500, history=HistoryPolicy.KEEP_LAST,
                      reliability=(ReliabilityPolicy.RELIABLE if reliability == "reliable"
                                   else ReliabilityPolicy.BEST_EFFORT))


def _message():
    from sensor_msgs.msg import JointState

    from nao_locomotion.model import MOTOR_JOINTS

    msg = JointState()
    msg.name = list(MOTOR_JOINTS)
    msg.position = [0.1] * len(MOTOR_JOINTS)
    msg.velocity = [0.0] * len(MOTOR_JOINTS)
    msg.effort = [0.0] * len(MOTOR_JOINTS)
    return msg


def _subscriber(reliability: str) -> None:
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import JointState

    from nao_ros_common.discovery import localhost_by_default
    from nao_ros_common.runner import spin

    localhost_by_default()
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(f"bench_sub_{os.getpid()}")
    node.create_subscription(JointState, "/bench/joint_states", lambda _m: None,
                             _qos(reliability))
    spin(node)


def _cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _publisher(reliability: str, subscribers: int, seconds: float) -> dict:
    import rclpy
    from rclpy.serialization import serialize_message

    from nao_ros_common.discovery import localhost_by_default

    localhost_by_default()
    subs = [subprocess.Popen([sys.executable, __file__, "--subscriber", reliability])
            for _ in range(subscribers)]
    rclpy.init()
    node = rclpy.create_node("bench_pub")
    msg = _message()
    pub = node.create_publisher(type(msg), "/bench/joint_states", _qos(reliability))
    deadline = time.monotonic() + 30.0
    while pub.get_subscription_count() < subscribers and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(SETTLE)
    cpu0 = {p.pid: _cpu_seconds(p.pid) for p in subs}
    walls, cpu_start, start = [], time.process_time(), time.monotonic()
    n = int(seconds * RATE)
    for k in range(n):
        t = time.perf_counter()
        pub.publish(msg)
        walls.append(time.perf_counter() - t)
        time.sleep(max(0.0, start + (k + 1) / RATE - time.monotonic()))
    cpu = time.process_time() - cpu_start
    elapsed = time.monotonic() - start
    sub_cpu = sum(_cpu_seconds(p.pid) - cpu0[p.pid] for p in subs)
    matched = pub.get_subscription_count()
    for p in subs:
        p.terminate()
    serial = []
    for _ in range(200):
        t = time.perf_counter()
        serialize_message(msg)
        serial.append(time.perf_counter() - t)
    for p in subs:
        p.wait(timeout=10)
    return {"publish_us": [round(1e6 * float(np.median(walls)), 1),
                           round(1e6 * float(np.percentile(walls, 95)), 1)],
            "publisher_cpu_us_per_message": round(1e6 * cpu / n, 1),
            "serialize_us": round(1e6 * float(np.median(serial)), 1),
            "subscribers_cpu_percent": round(100.0 * sub_cpu / elapsed, 1),
            "matched": matched}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--subscribers", type=int, nargs="+", default=[0, 1, 4])
    parser.add_argument("--subscriber", help=argparse.SUPPRESS)
    parser.add_argument("--variant", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.subscriber:
        _subscriber(args.subscriber)
        return 0
    if args.variant:
        print(json.dumps(_publisher(args.variant[0], int(args.variant[1]), args.seconds)))
        return 0
    out: dict = {"benchmark": "publish", "rate_hz": RATE, "seconds": args.seconds,
                 "load_average_1min": round(os.getloadavg()[0], 2)}
    for mode, reliability, k in itertools.product(
            ("sync", "async"), ("reliable", "best_effort"), args.subscribers):
        env = {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN),
               "RMW_FASTRTPS_PUBLICATION_MODE": mode.upper() + "HRONOUS"}
        result = subprocess.run(
            [sys.executable, __file__, "--seconds", str(args.seconds), "--variant",
             reliability, str(k)], env=env, capture_output=True, text=True, timeout=300)
        lines = result.stdout.strip().splitlines()
        out[f"{mode}/{reliability}/{k}"] = (json.loads(lines[-1]) if lines
                                            else result.stderr[-500:])
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
