"""``bringup``: start the NAO stack's nodes as separate processes and supervise them.

Each node runs as its own process with its YAML from ``config/``; its output is
prefixed with its name. A node that dies is restarted after a back-off (0.5 s, doubling
after each death within 10 s of its start, at most 8 s); the simulator's death ends the
run, and with ``--no-respawn`` any node's does. Everything stops on Ctrl-C, after
``--duration`` seconds of sim time, or then. The run is recorded to ``runs/<UTC stamp>/``
unless ``--no-record``; a respawned recorder records to ``<bag>_1``, ``<bag>_2``, ... and
the bag of a killed one is repaired (``recorder --repair``) when the run ends.
``--profile NAME`` publishes a scripted ``/cmd_vel``; ``--demo`` is ``--profile demo``
plus a report of the recorded run.

The bringup process itself is a small rclpy node on sim time: it watches ``/clock``
and ``/sim/fallen`` and publishes the scripted command.
"""

from __future__ import annotations

import argparse
import datetime
import os
import pathlib
import subprocess
import sys
import time

import rclpy
from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool

from nao_bringup.process_group import ProcessGroup, ProcessSpec
from nao_bringup.respawn_policy import RespawnParams
from nao_bringup.stack_layout import (
    ENDS_THE_RUN,
    RESPAWN_DELAY,
    NodeLaunch,
    Pacing,
    imu_measures_yaw,
    recorder_node,
    ros_args,
    stack_nodes,
    viewer_nodes,
)
from nao_locomotion.loop.command_profile import PROFILES, CommandProfile
from nao_ros_common import qos
from nao_ros_common.conversions import stamp_to_seconds
from nao_ros_common.discovery import localhost_by_default
from nao_ros_common.runner import StopRequest, make_executor

#: Stop order: the simulator first (the world freezes, nothing falls after the run),
#: the recorder last so it sees everything.
STOP_ORDER = ["mujoco_sim", "centroidal_mpc", "gait_scheduler", "state_estimator",
              "tf_publisher", "foxglove_bridge", "recorder"]


def config_dir() -> pathlib.Path:
    try:
        return pathlib.Path(get_package_share_directory("nao_bringup")) / "config"
    except PackageNotFoundError:
        return pathlib.Path(__file__).resolve().parents[3] / "config"


def executable_path(package: str, name: str) -> str:
    try:
        prefix = pathlib.Path(get_package_share_directory(package)).parents[1]
    except PackageNotFoundError as exc:
        raise SystemExit(f"bringup: package {package} not found; source install/setup.bash") \
            from exc
    return str(prefix / "lib" / package / name)


def process_spec(node: NodeLaunch, configs: pathlib.Path,
                 extra: list[str] | None = None) -> ProcessSpec:
    """Command line of one node: its YAML files from ``configs`` (its own, then the stack
    timing), then its overrides."""
    args = ["--ros-args"]
    for name in node.config_names:
        if (configs / name).exists():
            args += ["--params-file", str(configs / name)]
    args += ros_args(node.overrides)
    return ProcessSpec(node.executable, [executable_path(node.package, node.executable),
                                         *args, *(extra or [])])


def recorder_spec(bag_dir: pathlib.Path, configs: pathlib.Path) -> ProcessSpec:
    """The recorder's spec; its n-th restart records to ``<bag_dir>_<n>`` (a bag directory
    is written once)."""
    spec = process_spec(recorder_node(str(bag_dir)), configs)
    spec.respawn_spec = lambda n: process_spec(
        recorder_node(str(bag_part(bag_dir, n))), configs)
    return spec


def bag_part(bag_dir: pathlib.Path, n: int) -> pathlib.Path:
    """The bag of the recorder's n-th restart (n = 0: the run's bag)."""
    return bag_dir if n == 0 else bag_dir.with_name(f"{bag_dir.name}_{n}")


def repair_killed_bags(bag_dir: pathlib.Path, parts: int) -> None:
    """Complete the bags of killed recorders (no metadata.yaml) with ``recorder --repair``."""
    for n in range(parts):
        part = bag_part(bag_dir, n)
        if part.is_dir() and not (part / "metadata.yaml").exists():
            print(f"[bringup] repairing {part} (its recorder was killed)", flush=True)
            subprocess.run([executable_path("nao_recording", "recorder"), "--repair",
                            str(part)], check=False)


class Supervisor(Node):
    """Watches sim time and falls; publishes the scripted command at 20 Hz of sim time.

    The profile's time starts when the controller takes over (its first diagnostics): in
    real time the simulator runs on hold while the MPC starts, for a machine-dependent
    time, and a profile on raw sim time would start walking at a different point of it.
    """

    def __init__(self, profile: CommandProfile | None):
        super().__init__("bringup", parameter_overrides=[
            Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self.sim_time = 0.0
        self.fallen = False
        self._profile = profile
        self.control_start: float | None = None
        self.create_subscription(Clock, "/clock", self._on_clock, qos.CLOCK)
        self.create_subscription(Bool, "/sim/fallen", self._on_fallen, qos.LATCHED)
        if profile is not None:
            self._cmd = self.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
            self.create_timer(0.05, self._publish_command)
            self._diag = self.create_subscription(DiagnosticArray, "/mpc/diagnostics",
                                                  self._on_diagnostics, qos.COMMAND)

    def _on_clock(self, msg: Clock) -> None:
        self.sim_time = msg.clock.sec + 1e-9 * msg.clock.nanosec

    def _on_fallen(self, msg: Bool) -> None:
        if msg.data and not self.fallen:
            self.get_logger().error(f"the robot fell at t = {self.sim_time:.2f} s")
        self.fallen = msg.data

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        if self.control_start is None:
            self.control_start = stamp_to_seconds(msg.header.stamp)
            self.get_logger().info(f"controller took over at t = {self.control_start:.2f} s: "
                                   "command profile starts")
            self.destroy_subscription(self._diag)

    def _publish_command(self) -> None:
        if self.control_start is None:
            return
        vx, vy, wz = self._profile.at(self.sim_time - self.control_start)
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        self._cmd.publish(msg)


#: Simulator topics only the recorder subscribes to before the controller starts.
RECORDED_FIRST = ("/joint_states", "/imu", "/l_foot/wrench", "/r_foot/wrench",
                  "/sim/ground_truth/odom", "/tf_static")


def wait_for_recorder(supervisor: Supervisor, group: ProcessGroup, spin_for,
                      timeout: float = 30.0) -> None:
    """Spin until the recorder subscribes to the simulator's topics (or ``timeout`` s)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and group.first_exited() is None:
        if all(supervisor.count_subscribers(t) > 0 for t in RECORDED_FIRST):
            return
        if spin_for(0.1):
            return
    if group.first_exited() is None:
        supervisor.get_logger().warning(
            f"the recorder did not subscribe to the simulator's topics within {timeout:.0f} s;"
            " starting the controller anyway")


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="bringup", description=__doc__.split("\n\n")[0])
    parser.add_argument("--lockstep", action="store_true",
                        help="simulator waits for the controller each control period")
    parser.add_argument("--duration", type=float, default=0.0,
                        help="stop after this many seconds of sim time (0 = until Ctrl-C)")
    parser.add_argument("--record", type=pathlib.Path, default=None,
                        help="bag directory (default runs/<UTC stamp>)")
    parser.add_argument("--no-record", action="store_true", help="do not record the run")
    parser.add_argument("--max-controller-lag", type=float, default=-1.0, metavar="S",
                        help="real time: the simulator slows down rather than run more than "
                             "S past the control period of the newest tick answered (-1, the "
                             "default: the pure wall clock, as on the robot; 0: no latency in "
                             "sim time; 0.02: up to one period)")
    parser.add_argument("--sim-only", action="store_true",
                        help="start the simulator alone, standing on position hold")
    parser.add_argument("--profile", choices=sorted(PROFILES), default=None,
                        help="publish a scripted /cmd_vel profile")
    parser.add_argument("--demo", action="store_true",
                        help="--profile demo, then write the run's report")
    parser.add_argument("--foxglove", action="store_true",
                        help="start the Foxglove WebSocket bridge (ws://127.0.0.1:8765)")
    parser.add_argument("--foxglove-port", type=int, default=None, metavar="PORT",
                        help="the bridge's port (default: config/foxglove_bridge.yaml)")
    parser.add_argument("--no-respawn", action="store_true",
                        help="stop everything when any node exits (default: restart it)")
    parser.add_argument("--respawn-delay", type=float, default=RESPAWN_DELAY, metavar="S",
                        help="wall seconds before the first restart of a dead node (default "
                             f"{RESPAWN_DELAY}; the back-off doubles it after short lives)")
    parser.add_argument("--config-dir", type=pathlib.Path, default=None)
    args = parser.parse_args(argv)
    longest = RespawnParams().max_delay
    if not 0.0 < args.respawn_delay <= longest:
        parser.error(f"--respawn-delay must be in (0, {longest}] s, not {args.respawn_delay}")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    configs = args.config_dir or config_dir()
    profile_name = "demo" if args.demo else args.profile
    pacing = Pacing(args.lockstep, args.max_controller_lag)
    # With no controller coming, a lockstep simulator must not wait for one.
    sim_extra = ["-p", "lockstep_start_wait:=0.0"] if args.sim_only else []
    nodes = stack_nodes(pacing, args.sim_only, imu_measures_yaw(configs))
    specs = [process_spec(node, configs, sim_extra if node.executable == "mujoco_sim" else [])
             for node in nodes]
    specs[1:1] = [process_spec(node, configs)
                  for node in viewer_nodes(args.foxglove, args.foxglove_port)]
    bag_dir = None
    if not args.no_record:
        stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%SZ")
        bag_dir = args.record or pathlib.Path(os.getcwd()) / "runs" / stamp
        bag_dir.parent.mkdir(parents=True, exist_ok=True)
        specs.insert(0, recorder_spec(bag_dir, configs))
    respawned = [] if args.no_respawn else [s.name for s in specs
                                            if s.name not in ENDS_THE_RUN]
    group = ProcessGroup(specs, respawn={name: RespawnParams(initial_delay=args.respawn_delay)
                                         for name in respawned})
    localhost_by_default()  # its own node too, as the children it starts
    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    supervisor = Supervisor(PROFILES[profile_name] if profile_name else None)
    executor = make_executor()
    executor.add_node(supervisor)
    stop = StopRequest()

    def spin_for(seconds: float) -> bool:
        """Spin the supervisor; True once Ctrl-C (SIGINT/SIGTERM) asked to stop."""
        executor.spin_until_future_complete(stop.future, timeout_sec=seconds)
        return stop.future.done()

    status = 0
    try:
        if bag_dir is not None:
            # The recorder subscribes to the simulator's topics before the controller
            # starts, so the bag holds the run from its first controlled tick.
            group.start(["recorder", "mujoco_sim", "tf_publisher"])
            wait_for_recorder(supervisor, group, spin_for)
        if not stop.future.done():
            group.start()
        while not stop.future.done():
            if spin_for(0.1):
                break
            dead = group.supervise()
            if dead is not None:
                status = 0 if dead.returncode == 0 else 1
                supervisor.get_logger().error(
                    f"{dead.spec.name} exited with status {dead.returncode}; stopping all")
                break
            if args.duration > 0.0 and supervisor.sim_time >= args.duration:
                supervisor.get_logger().info(f"{args.duration:.1f} s of sim time done")
                break
    except KeyboardInterrupt:
        pass
    finally:
        stop.restore()
        codes = group.stop(STOP_ORDER)
        if bag_dir is not None:
            repair_killed_bags(bag_dir, group.respawns.get("recorder", 0) + 1)
        fell = supervisor.fallen
        executor.shutdown()
        supervisor.destroy_node()
        rclpy.try_shutdown()
    print(f"[bringup] exit codes: {codes}; fallen: {fell}; bag: {bag_dir}")
    if args.demo and bag_dir is not None:
        time.sleep(0.5)
        return os.spawnv(os.P_WAIT, executable_path("nao_recording", "report"),
                         ["report", str(bag_dir)]) or status
    return status


if __name__ == "__main__":
    sys.exit(main())
