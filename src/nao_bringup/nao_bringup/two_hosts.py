"""``two_hosts``: the stack split over two network namespaces, as a NAO driven from a
laptop is split over two machines (root only).

* ``robot`` (10.77.0.1/24): the simulator, the state estimator and the recorder;
* ``offboard`` (10.77.0.2/24): the gait scheduler, the MPC and the operator's
  ``/cmd_vel`` (``cmd_vel_publisher``);

joined by one veth pair, on the pure wall clock (the shipped YAMLs, as the README's
node-by-node start). Discovery is limited to those two addresses: every process has
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (the stack's default, see
:mod:`nao_ros_common.discovery`) and ``ROS_STATIC_PEERS`` = the other host's address,
the Jazzy way (rcl hands both to rmw_fastrtps: no multicast, unicast discovery to
loopback and to the listed peer only). The offboard processes use Fast DDS's UDPv4
transport alone (``FASTDDS_BUILTIN_TRANSPORTS=UDPv4``): on one machine Fast DDS's
shared-memory transport would otherwise carry data past the veth, which two real hosts
cannot do. Every process also gets ``two_hosts_fastdds.xml`` (unless
``FASTRTPS_DEFAULT_PROFILES_FILE`` is set): reliable writers' heartbeat every 50 ms, so
that a reader resumes within a heartbeat of the link's return rather than Fast DDS's 3 s.
The robot's own processes keep shared memory among themselves, as on the
robot (measured: with a private ``/dev/shm`` per process the robot's nodes no longer
heard each other). Shared memory also reaches other runs
on this machine with the same ``ROS_DOMAIN_ID``: give a run its own.

``--cut AT:FOR`` takes the link down AT s (wall) after the controller took over, for FOR
s (``ip link set down``, both ends lose carrier), any number of times. Everything stops
``--duration`` s (wall) after the controller took over, on Ctrl-C, or on an error; the
namespaces, the veth and every process go with it. ``OUT/run.json`` has the wall times
(ns since the epoch, the bag's log time) of the take-over and of every cut; the bag is
``OUT/bag``, the node logs ``OUT/logs``.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, field

from ament_index_python.packages import get_package_prefix

from nao_bringup.cmd_vel_publisher import TOOK_OVER
from nao_bringup.netns import Hosts, Link
from nao_bringup.stack_layout import (
    NodeLaunch,
    Pacing,
    imu_measures_yaw,
    recorder_node,
    ros_args,
    stack_nodes,
)

ROBOT, OFFBOARD = "robot", "offboard"
ROBOT_ADDR, OFFBOARD_ADDR = "10.77.0.1", "10.77.0.2"
ROBOT_NODES = ("mujoco_sim", "state_estimator")
#: Stop order: the world first, the recorder last so it sees everything.
STOP_ORDER = ("mujoco_sim", "cmd_vel_publisher", "centroidal_mpc", "gait_scheduler",
              "state_estimator", "recorder")
#: Fast DDS profile of every process: reliable writers' heartbeat every 50 ms.
FASTDDS_PROFILE = pathlib.Path(__file__).with_name("two_hosts_fastdds.xml")
#: Wall seconds given to the recorder to subscribe before the controller starts.
RECORDER_HEAD_START = 3.0


def workspace_config_dir() -> pathlib.Path:
    return pathlib.Path(__file__).resolve().parents[3] / "config"


def dds_env(peer: str, udp_only: bool) -> dict[str, str]:
    """The environment of a process on a host whose one DDS peer is ``peer``."""
    env = {"FASTRTPS_DEFAULT_PROFILES_FILE": str(FASTDDS_PROFILE), **os.environ,
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_STATIC_PEERS": peer}
    if udp_only:
        env["FASTDDS_BUILTIN_TRANSPORTS"] = "UDPv4"
    return env


def node_argv(node: NodeLaunch, configs: pathlib.Path) -> list[str]:
    """Executable and arguments of a stack node (its YAML files, then its overrides)."""
    exe = pathlib.Path(get_package_prefix(node.package)) / "lib" / node.package / node.executable
    args = [str(exe), "--ros-args"]
    for name in node.config_names:
        args += ["--params-file", str(configs / name)]
    return args + ros_args(node.overrides)


@dataclass
class RunRecord:
    """What a run did, in wall time (ns since the epoch)."""

    out_dir: str
    robot_namespace: str
    offboard_namespace: str
    vx: float
    walk_after: float
    control_start_ns: int | None = None
    cuts_ns: list[tuple[int, int]] = field(default_factory=list)
    exit_codes: dict[str, int] = field(default_factory=dict)
    error: str = ""


@dataclass(frozen=True)
class Options:
    out_dir: pathlib.Path
    duration: float = 10.0
    cuts: tuple[tuple[float, float], ...] = ()
    vx: float = 0.0
    walk_after: float = 2.0
    record: bool = True
    robot: str = ROBOT
    offboard: str = OFFBOARD
    control_timeout: float = 120.0
    configs: pathlib.Path = field(default_factory=workspace_config_dir)


class TwoHosts:
    """One run (see the module docstring); :meth:`run` returns its record."""

    def __init__(self, opts: Options):
        self.opts = opts
        self.record = RunRecord(str(opts.out_dir), opts.robot, opts.offboard, opts.vx,
                                opts.walk_after)
        self.procs: dict = {}
        self._took_over = threading.Event()

    def _start(self, hosts: Hosts, ns: str, name: str, argv: list[str], env) -> None:
        log = open(self.opts.out_dir / "logs" / f"{name}.log", "wb")  # noqa: SIM115
        self.procs[name] = hosts.popen(ns, argv, env, stdout=log, stderr=log)
        log.close()

    def _start_publisher(self, hosts: Hosts, env) -> None:
        argv = [sys.executable, "-m", "nao_bringup.cmd_vel_publisher",
                "--vx", str(self.opts.vx), "--after", str(self.opts.walk_after)]
        proc = hosts.popen(self.opts.offboard, argv, env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT)
        self.procs["cmd_vel_publisher"] = proc
        log = self.opts.out_dir / "logs" / "cmd_vel_publisher.log"

        def pump() -> None:
            with open(log, "wb") as out:
                for line in iter(proc.stdout.readline, b""):
                    out.write(line)
                    out.flush()
                    if TOOK_OVER.encode() in line:
                        self.record.control_start_ns = time.time_ns()
                        self._took_over.set()

        threading.Thread(target=pump, daemon=True).start()

    def _check(self) -> None:
        for name, proc in self.procs.items():
            if proc.poll() is not None:
                raise RuntimeError(f"{name} exited with status {proc.returncode}")

    def _sleep_watching(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        self._check()
        while time.monotonic() < end:
            time.sleep(min(0.01, max(0.0, end - time.monotonic())))
            self._check()

    def run(self) -> RunRecord:
        opts = self.opts
        (opts.out_dir / "logs").mkdir(parents=True, exist_ok=True)
        robot_env = dds_env(OFFBOARD_ADDR, udp_only=False)
        offboard_env = dds_env(ROBOT_ADDR, udp_only=True)
        nodes = {n.executable: n
                 for n in stack_nodes(Pacing(), imu_yaw=imu_measures_yaw(opts.configs))}
        hosts = Hosts([opts.robot, opts.offboard])
        try:
            link = hosts.connect(Link(opts.robot, "veth-robot", ROBOT_ADDR,
                                      opts.offboard, "veth-offboard", OFFBOARD_ADDR))
            if opts.record:
                rec = recorder_node(str(opts.out_dir / "bag"))
                self._start(hosts, opts.robot, "recorder", node_argv(rec, opts.configs),
                            robot_env)
            for name in ROBOT_NODES:
                self._start(hosts, opts.robot, name, node_argv(nodes[name], opts.configs),
                            robot_env)
            self._sleep_watching(RECORDER_HEAD_START if opts.record else 0.0)
            for name in ("gait_scheduler", "centroidal_mpc"):
                self._start(hosts, opts.offboard, name, node_argv(nodes[name], opts.configs),
                            offboard_env)
            self._start_publisher(hosts, offboard_env)
            deadline = time.monotonic() + opts.control_timeout
            while not self._took_over.wait(0.1):
                if time.monotonic() > deadline:
                    raise RuntimeError(f"the controller did not take over within "
                                       f"{opts.control_timeout:.0f} s")
                self._check()
            start = time.monotonic()
            for at, length in sorted(opts.cuts):
                self._sleep_watching(start + at - time.monotonic())
                hosts.set_link(link, up=False)
                down = time.time_ns()
                self._sleep_watching(length)
                hosts.set_link(link, up=True)
                self.record.cuts_ns.append((down, time.time_ns()))
            self._sleep_watching(start + opts.duration - time.monotonic())
        except (RuntimeError, KeyboardInterrupt) as exc:
            self.record.error = str(exc) or type(exc).__name__
        finally:
            # The world first (nothing falls after the run), the recorder last.
            for group in (("mujoco_sim",), STOP_ORDER[1:-1], ("recorder",)):
                names = [n for n in group if n in self.procs]
                codes = hosts.stop([self.procs[n] for n in names])
                self.record.exit_codes.update(zip(names, codes, strict=True))
            hosts.close()
        (opts.out_dir / "run.json").write_text(json.dumps(asdict(self.record), indent=1))
        return self.record


def parse_cut(text: str) -> tuple[float, float]:
    at, _, length = text.partition(":")
    return float(at), float(length)


def parse_args(argv: list[str]) -> Options:
    parser = argparse.ArgumentParser(prog="two_hosts", description=__doc__.split("\n\n")[0])
    parser.add_argument("out_dir", type=pathlib.Path, help="new directory for bag, logs, "
                        "run.json")
    parser.add_argument("--duration", type=float, default=10.0,
                        help="wall s after the controller took over")
    parser.add_argument("--cut", type=parse_cut, action="append", default=[],
                        metavar="AT:FOR", help="link down AT s after take-over for FOR s")
    parser.add_argument("--vx", type=float, default=0.0, help="walk at this speed (m/s)")
    parser.add_argument("--walk-after", type=float, default=2.0,
                        help="s of sim time standing before --vx")
    parser.add_argument("--no-record", action="store_true")
    parser.add_argument("--robot", default=ROBOT, help="robot namespace name")
    parser.add_argument("--offboard", default=OFFBOARD, help="offboard namespace name")
    parser.add_argument("--config-dir", type=pathlib.Path, default=workspace_config_dir())
    a = parser.parse_args(argv)
    return Options(a.out_dir, a.duration, tuple(a.cut), a.vx, a.walk_after,
                   not a.no_record, a.robot, a.offboard, configs=a.config_dir)


def main(argv: list[str] | None = None) -> int:
    opts = parse_args(sys.argv[1:] if argv is None else argv)
    # SIGINT and SIGTERM end the run through the cleanup (SIGINT too: a shell starts a
    # background command with it ignored, and Python then leaves it so).
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.default_int_handler)
    record = TwoHosts(opts).run()
    print(json.dumps(asdict(record)), flush=True)
    return 1 if record.error else 0


if __name__ == "__main__":
    sys.exit(main())
