"""The two-host table: link cuts of 0.1, 0.5 and 3 s while standing and while walking
0.15 m/s, on the wall clock, judged from the robot-side bag (root only).

Each case is one ``two_hosts`` run (see ``nao_bringup.two_hosts``): the controller takes
over, the robot stands ``WALK_AFTER`` s of sim time, then walks (or keeps standing); the
link goes down ``CUT_AT`` s (wall) after the take-over, for the cut's length, and the
run goes on ``AFTER`` s after the link came back. The bag, read with the independent
``mcap`` reader (``mcap-ros2-support`` decoding), gives:

* outcome: fell or not (``/sim/fallen``, the simulator's ground truth), lowest true
  torso height;
* time to safe state: from the link going down to the simulator's low level reporting
  its onboard fallback on ``/rosout`` (``watchdog: ...``; patterns in ``SAFE``), and to
  its fallback posture reached (``REACHED``);
* time to resume: from the link coming back to the first plan the robot receives, and
  to the low level leaving its fallback (``RESUMED``); walking cases also give the true
  forward speed over the last 3 s;
* bag gaps: the longest interval between consecutive messages (receive time) of each of
  the robot's own topics over the run, and how many sensor samples are missing (stamp
  steps longer than 1.5 publish periods).

Run: ``. scripts/ros_env.sh && nice -n -5 python scripts/link_cuts.py runs/link_cuts``
(``--cases walk:0.5`` for one case). It prints one JSON line per case and the markdown
table; ``OUT/link_cuts.json`` keeps the rows.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import pathlib
import re
import sys

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from nao_bringup.two_hosts import Options, TwoHosts

WALK_AFTER = 2.0  # s of sim time standing after the take-over
CUT_AT = 6.0      # s (wall) after the take-over: walking 4 s, at speed since ~1 s
AFTER = 6.0       # s (wall) after the link came back
SPEED = 0.15      # m/s
CUTS = (0.1, 0.5, 3.0)
#: The robot's own topics (published in the robot namespace) and their period (s).
ROBOT_TOPICS = {"/clock": 0.01, "/joint_states": 0.01, "/imu": 0.01, "/l_foot/wrench": 0.01,
                "/r_foot/wrench": 0.01, "/sim/ground_truth/odom": 0.01,
                "/state_estimate/odom": 0.01, "/state_estimate/contacts": 0.02}
STAMPED = ("/joint_states", "/imu", "/l_foot/wrench", "/r_foot/wrench",
           "/sim/ground_truth/odom")
SAFE = re.compile(r"watchdog|fallback|onboard|safe")
REACHED = re.compile(r"posture reached")
RESUMED = re.compile(r"leaving hold|valid plan again|resum")


def read_bag(bag: pathlib.Path) -> dict[str, list]:
    """Per topic: [(log_time ns, publish_time ns, message)], decoded for the topics the
    analysis reads (None for the others, whose times are all it needs). The recorder runs
    on sim time: log_time is the sim time it received the message; publish_time is the
    DDS source timestamp, the publisher's wall clock."""
    decoded = {"/sim/fallen", "/sim/ground_truth/odom", "/rosout", *STAMPED}
    out: dict[str, list] = {}
    with open(bag / "bag_0.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _s, channel, message in reader.iter_messages(log_time_order=True):
            if channel.topic not in decoded:
                out.setdefault(channel.topic, []).append(
                    (message.log_time, message.publish_time, None))
        f.seek(0)
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _s, channel, message, msg in reader.iter_decoded_messages(
                topics=sorted(decoded), log_time_order=True):
            out.setdefault(channel.topic, []).append(
                (message.log_time, message.publish_time, msg))
    return out


def stamp(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


def wall_to_sim(topics: dict[str, list]):
    """Wall ns -> sim ns on the robot, from /clock (publish wall time, value)."""
    clock = topics["/clock"]
    walls = np.array([w for _, w, _ in clock], dtype=float)
    sims = np.array([t for t, _, _ in clock], dtype=float)
    return lambda wall: int(np.interp(wall, walls, sims))


def analyse(out_dir: pathlib.Path) -> dict:
    """The figures of one run directory (see the module docstring)."""
    run = json.loads((out_dir / "run.json").read_text())
    down, up = run["cuts_ns"][0]
    topics = read_bag(out_dir / "bag")
    to_sim = wall_to_sim(topics)
    start, down_sim, up_sim = to_sim(run["control_start_ns"]), to_sim(down), to_sim(up)
    fell = [t for t, _, m in topics.get("/sim/fallen", []) if m.data and t >= start]
    truth = [m for t, _, m in topics["/sim/ground_truth/odom"] if t >= start]
    sim_logs = [(m.stamp.sec * 10**9 + m.stamp.nanosec, m.msg)
                for _, _, m in topics.get("/rosout", []) if m.name == "mujoco_sim"]
    safe = [t for t, text in sim_logs if t >= down and SAFE.search(text)]
    left = [t for t, text in sim_logs if t >= up and RESUMED.search(text)]
    reached = [t for t, text in sim_logs if t >= down and REACHED.search(text)]
    plans = [t for t, _, _ in topics.get("/mpc/joint_trajectory", []) if t >= up_sim]
    row = {
        "case": out_dir.name, "vx": run["vx"], "cut_s": round((up - down) * 1e-9, 3),
        "fell": bool(fell),
        "fell_after_cut_s": round((fell[0] - down_sim) * 1e-9, 3) if fell else None,
        "min_torso_z_m": round(min(m.pose.pose.position.z for m in truth), 3),
        "safe_state_s": round((safe[0] - down) * 1e-9, 3) if safe else None,
        "fallback_posture_s": round((reached[0] - down) * 1e-9, 3) if reached else None,
        "plans_back_s": round((plans[0] - up_sim) * 1e-9, 3) if plans else None,
        "fallback_left_s": round((left[0] - up) * 1e-9, 3) if left else None,
        "error": run["error"],
    }
    tail = [(stamp(m), m.pose.pose.position) for m in truth[-300:]]
    if len(tail) > 1:
        (t0, p0), (t1, p1) = tail[0], tail[-1]
        row["speed_last_3s_mps"] = round(math.hypot(p1.x - p0.x, p1.y - p0.y) / (t1 - t0), 3)
    end = max(t for rows in topics.values() for t, _, _ in rows)
    gaps = {}
    for topic in ROBOT_TOPICS:
        times = [t for t, _, _ in topics.get(topic, []) if start <= t <= end]
        gaps[topic] = round(max((b - a for a, b in itertools.pairwise(times)),
                                default=math.inf) * 1e-6, 1)
    row["max_gap_ms"] = max(gaps.values())
    row["max_gap_topic"] = max(gaps, key=gaps.get)
    missing = 0
    for topic in STAMPED:
        stamps = [stamp(m) for t, _, m in topics.get(topic, []) if t >= start]
        missing += sum(round((b - a) / ROBOT_TOPICS[topic]) - 1
                       for a, b in itertools.pairwise(stamps)
                       if b - a > 1.5 * ROBOT_TOPICS[topic])
    row["missing_samples"] = missing
    return row


def run_case(out: pathlib.Path, motion: str, cut: float,
             configs: pathlib.Path | None = None) -> dict:
    case = out / f"{motion}_{cut:g}s"
    if case.exists():
        raise SystemExit(f"{case} exists: give a new OUT")
    load = os.getloadavg()[0]
    opts = Options(case, duration=CUT_AT + cut + AFTER, cuts=((CUT_AT, cut),),
                   vx=SPEED if motion == "walk" else 0.0, walk_after=WALK_AFTER,
                   **({"configs": configs} if configs else {}))
    record = TwoHosts(opts).run()
    if record.error or record.control_start_ns is None or not record.cuts_ns:
        return {"case": case.name, "error": record.error or "no cut made"}
    row = analyse(case)
    row["load_avg_1min"] = round(load, 2)
    return row


def table(rows: list[dict]) -> str:
    head = ("| case | cut (s) | fell | lowest torso (m) | safe state after (s) | fallback "
            "posture after (s) | plans back "
            "after (s) | fallback left after (s) | speed last 3 s (m/s) | longest bag gap "
            "(ms, topic) | missing samples | load |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]

    def f(v):
        return "–" if v is None else v

    for r in rows:
        if "fell" not in r:
            lines.append(f"| {r['case']} | error: {r['error']} |")
            continue
        lines.append(
            f"| {r['case']} | {r['cut_s']} | {'yes' if r['fell'] else 'no'} | "
            f"{r['min_torso_z_m']} | {f(r['safe_state_s'])} | {f(r['fallback_posture_s'])} | "
            f"{f(r['plans_back_s'])} | "
            f"{f(r['fallback_left_s'])} | {f(r.get('speed_last_3s_mps'))} | "
            f"{r['max_gap_ms']} ({r['max_gap_topic']}) | {r['missing_samples']} | "
            f"{r['load_avg_1min']} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=pathlib.Path, help="directory for the runs")
    parser.add_argument("--cases", nargs="*", default=None, metavar="MOTION:CUT",
                        help="e.g. stand:0.1 walk:3 (default: stand and walk x 0.1, 0.5, 3)")
    parser.add_argument("--config-dir", type=pathlib.Path, default=None,
                        help="the nodes' YAML directory (default: config/)")
    args = parser.parse_args(argv)
    cases = ([(c.split(":")[0], float(c.split(":")[1])) for c in args.cases] if args.cases
             else [(m, c) for m in ("stand", "walk") for c in CUTS])
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    for motion, cut in cases:
        row = run_case(args.out, motion, cut, args.config_dir)
        print(json.dumps(row), flush=True)
        rows.append(row)
    (args.out / "link_cuts.json").write_text(json.dumps(rows, indent=1))
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
