"""The node-death rows of the fault table: SIGKILL each node of a walking stack in turn.

Runs ``bringup --lockstep`` (``--pacing wall`` / ``bounded``: real time; recorded) and, from
its own rclpy node, drives it at ``--speed`` m/s on sim time. Once walking, it first
calls ``/stop`` (the time until the robot stands still, what it walked meanwhile,
whether ``/cmd_vel`` was ignored) and ``/resume`` (the distance walked in the ``--walk``
s after). Then it SIGKILLs each node of ``--nodes`` in turn, mid-swing (a sole
unloaded), waits for bringup to respawn it and for the walk to go on ``--walk`` s, and
records what happened; the simulator, killed last, must end the run
with every bag closed. Then it reads every bag part with the independent ``mcap``
reader. Prints one JSON document (also written to ``OUT/node_deaths.json``):

* per node: the kill's sim time, whether the robot fell, the time to a safe state (sim
  time from the kill until the torso's horizontal speed is under 0.02 m/s with both
  soles loaded, when the death stops the walk), the time to resume (wall and sim time
  from the kill until the respawned node's output is back — for the gait scheduler, its
  filtered command moving again — and the MPC plans again), the distance walked in the
  ``--walk`` s after it, and the lines the other nodes logged;
* the bags: per part readable or not, messages, closed (``metadata.yaml``) or repaired,
  and the first, last and largest gap of the ``/joint_states`` header stamps (decoded
  with ``mcap-ros2-support``; sim time).

    python scripts/node_deaths.py --out runs/node_deaths
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
from ament_index_python.packages import get_package_prefix, get_package_share_directory
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from nao_bringup.fault_observer import Observer, wait
from nao_ros_common.conversions import stamp_to_seconds

NODES = ("state_estimator", "gait_scheduler", "recorder", "centroidal_mpc", "mujoco_sim")
PACKAGE = {"state_estimator": "nao_mpc_ros", "gait_scheduler": "nao_mpc_ros",
           "centroidal_mpc": "nao_mpc_ros", "recorder": "nao_recording",
           "mujoco_sim": "nao_sim_bridge"}
#: The topic that shows a node is back.
OUTPUT = {"state_estimator": "/state_estimate/odom", "gait_scheduler": "/gait/cmd_vel_filtered",
          "centroidal_mpc": "/mpc/diagnostics"}


def child_pid(parent: int, name: str) -> int | None:
    """The pid of bringup's child running ``name``'s executable."""
    needle = f"/lib/{PACKAGE[name]}/{name}".encode()
    for entry in pathlib.Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            cmdline = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == parent and needle in cmdline and b"--repair" not in cmdline:
            return int(entry.name)
    return None


def walk_for(obs: Observer, seconds: float, timeout: float) -> float | None:
    """Sim time walked ``seconds`` from now; distance (m) or None if sim time stuck."""
    t0, x0 = obs.sim_time, obs.position[0]
    if not wait(lambda: obs.sim_time >= t0 + seconds or obs.fallen, timeout):
        return None
    return float(obs.position[0] - x0)


def kill_row(obs: Observer, bringup: subprocess.Popen, name: str, args) -> dict:
    if not wait(obs.swinging, 60.0, period=0.002):
        return {"node": name, "error": "no swing seen"}
    pid = child_pid(bringup.pid, name)
    if pid is None:
        return {"node": name, "error": "process not found"}
    wall0, sim0 = time.monotonic(), obs.sim_time
    plans_before = len(obs.plans)
    os.kill(pid, signal.SIGKILL)
    row: dict = {"node": name, "killed_at_sim": round(sim0, 3)}
    if name == "mujoco_sim":
        try:
            row["bringup_status"] = bringup.wait(timeout=120.0)
        except subprocess.TimeoutExpired:
            row["bringup_status"] = None
        row["run_ended_after_wall"] = round(time.monotonic() - wall0, 2)
        return row
    topic = OUTPUT.get(name)

    def back() -> bool:
        if name == "recorder":
            return child_pid(bringup.pid, name) not in (None, pid)
        seen = obs.seen.get(topic, (0.0, 0.0))[0] > wall0 + 0.3
        replanned = any(w > wall0 + 0.3 for w, _ in obs.plans[plans_before:])
        return seen and replanned and child_pid(bringup.pid, name) not in (None, pid)

    still_at = None
    end = time.monotonic() + args.resume_timeout
    while time.monotonic() < end and not back() and not obs.fallen:
        if still_at is None and obs.standing_still():
            still_at = obs.sim_time
        time.sleep(0.005)
    resumed = back()
    row.update({
        "fell": obs.fallen,
        "safe_after_sim": None if still_at is None else round(still_at - sim0, 3),
        "resumed": resumed,
        "resume_after_wall": round(time.monotonic() - wall0, 2) if resumed else None,
        "resume_after_sim": round(obs.sim_time - sim0, 3) if resumed else None,
    })
    if resumed and not obs.fallen:
        walked = walk_for(obs, args.walk, args.walk * 60.0)
        row["walked_after_m"] = None if walked is None else round(walked, 3)
        row["fell"] = obs.fallen
    return row


def stop_row(obs: Observer, args) -> dict:
    """``/stop`` mid-walk, then ``/resume``."""
    wait(obs.swinging, 60.0, period=0.002)
    sim0, x0 = obs.sim_time, obs.position[0]
    row = {"node": "/stop", "called_at_sim": round(sim0, 3), "stop": obs.call("stop")}
    still = wait(obs.standing_still, args.resume_timeout, period=0.005)
    row["safe_after_sim"] = round(obs.sim_time - sim0, 3) if still else None
    row["walked_to_stop_m"] = round(float(obs.position[0] - x0), 3)
    # Still stopped 1 s later, though /cmd_vel asks to walk all along.
    x1 = obs.position[0]
    walk_for(obs, 1.0, 60.0)
    row["moved_while_stopped_m"] = round(float(obs.position[0] - x1), 3)
    row["resume"] = obs.call("resume")
    walked = walk_for(obs, args.walk, args.walk * 60.0)
    row["walked_after_m"] = None if walked is None else round(walked, 3)
    row["fell"] = obs.fallen
    return row


def read_part(part: pathlib.Path) -> dict:
    """One bag directory, read with the independent mcap reader (summary and messages)."""
    files = sorted(part.glob("*.mcap"))
    out = {"dir": part.name, "closed": (part / "metadata.yaml").exists()}
    if not files:
        return {**out, "readable": False}
    try:
        with open(files[0], "rb") as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            summary = reader.get_summary()
            count = sum(1 for _ in reader.iter_messages())
            stamps = sorted(stamp_to_seconds(decoded.header.stamp) for _, _, _, decoded
                            in reader.iter_decoded_messages(topics=["/joint_states"]))
    except Exception as exc:  # whatever the reader raises, the part is unreadable
        return {**out, "readable": False, "error": str(exc)}
    out.update({"readable": summary is not None, "messages": count,
                "summary_messages": None if summary is None
                else summary.statistics.message_count,
                "joint_states_first": round(stamps[0], 3) if stamps else None,
                "joint_states_last": round(stamps[-1], 3) if stamps else None,
                "joint_states_max_gap": round(float(np.max(np.diff(stamps))), 3)
                if len(stamps) > 1 else None})
    return out


def config_copy(directory: pathlib.Path, profile: str) -> pathlib.Path:
    """The shipped ``config/`` copied to ``directory`` with the simulator's ``profile``."""
    shipped = pathlib.Path(get_package_share_directory("nao_bringup")) / "config"
    shutil.copytree(shipped, directory, dirs_exist_ok=True)
    sim = directory / "mujoco_sim.yaml"
    lines = sim.read_text().splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith("profile:"):
            lines[i] = f'{line[:len(line) - len(line.lstrip())]}profile: "{profile}"'
    sim.write_text("\n".join(lines) + "\n")
    return directory


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=pathlib.Path, required=True)
    parser.add_argument("--speed", type=float, default=0.15)
    parser.add_argument("--walk", type=float, default=2.0,
                        help="sim seconds of walking before the first kill and after each")
    parser.add_argument("--nodes", nargs="+", default=list(NODES), choices=NODES)
    parser.add_argument("--no-stop", action="store_true", help="skip the /stop row")
    parser.add_argument("--pacing", choices=("lockstep", "wall", "bounded"),
                        default="lockstep",
                        help="wall: the simulator on the wall clock; bounded: real time "
                             "never ahead of the controller, which is waited for "
                             "lockstep_timeout (1 s) at most (a dead node's time then "
                             "passes for the robot)")
    parser.add_argument("--sim-profile", choices=("ideal", "nao"), default=None,
                        help="the simulator's profile (default: config/mujoco_sim.yaml's)")
    parser.add_argument("--resume-timeout", type=float, default=180.0, help="wall s")
    parser.add_argument("--respawn-delay", type=float, default=None,
                        help="bringup's --respawn-delay (wall s; default bringup's)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    bag = args.out / "bag"
    log = open(args.out / "bringup.log", "w")  # noqa: SIM115 (closed below)
    executable = pathlib.Path(get_package_prefix("nao_bringup")) / "lib/nao_bringup/bringup"
    pacing = {"lockstep": ["--lockstep"], "wall": [],
              "bounded": ["--max-controller-lag", "0"]}[args.pacing]
    configs = []
    if args.sim_profile is not None:
        configs = ["--config-dir", str(config_copy(args.out / "config", args.sim_profile))]
    if args.respawn_delay is not None:
        configs += ["--respawn-delay", str(args.respawn_delay)]
    bringup = subprocess.Popen([str(executable), *pacing, "--record", str(bag), *configs],
                               stdout=log, stderr=subprocess.STDOUT)
    obs = Observer(args.speed)
    rows = []
    try:
        if not wait(lambda: obs.control_start is not None, 300.0, period=0.1):
            raise SystemExit("the MPC never answered")
        walk_for(obs, args.walk + 0.5, 600.0)
        if not args.no_stop:
            rows.append(stop_row(obs, args))
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
        for name in args.nodes:
            if obs.fallen and name != "mujoco_sim":  # the simulator's death ends the run
                rows.append({"node": name, "skipped": "the robot had fallen"})
                continue
            rows.append(kill_row(obs, bringup, name, args))
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    finally:
        obs.close()
        if bringup.poll() is None:
            bringup.send_signal(signal.SIGINT)
            bringup.wait(timeout=120.0)
        log.close()
    parts = sorted(p for p in args.out.iterdir() if p.is_dir() and p.name.startswith("bag"))
    bags = [read_part(p) for p in sorted(parts, key=lambda p: (len(p.name), p.name))]
    text = (args.out / "bringup.log").read_text(errors="replace")
    result = {"speed": args.speed, "pacing": args.pacing, "sim_profile": args.sim_profile,
              "rows": rows, "bags": bags,
              "bringup_exit": bringup.returncode,
              "respawn_lines": [line for line in text.splitlines() if "respawn" in line],
              "fallback_lines": [line for line in text.splitlines()
                                 if "fallback" in line or "watchdog" in line]}
    (args.out / "node_deaths.json").write_text(json.dumps(result, indent=1))
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
