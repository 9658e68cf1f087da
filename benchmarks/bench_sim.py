"""Benchmark of the simulated NAO: real-time factor of the core and of the node.

Figures (one JSON line):

* ``bare_mujoco_rtf``: ``mj_step`` of the same model with constant controls (baseline);
* ``core_hold_rtf``: :class:`Simulator` standing on hold (low level every step);
* ``core_torque_rtf``: torque mode tracking a 12-node plan renewed every 20 ms, with an
  observation every 2 ms (what the node computes);
* ``node_rtf``: the ``mujoco_sim`` process free-running (real-time pacing at a factor of
  100, which it cannot reach) with every sensor topic published at 500 Hz and a raw
  subscriber of each, measured from /clock;
* per-step wall time median / p95 (µs) of the core in torque mode, and the ratios of
  each RTF to the bare-MuJoCo baseline;
* the same core torque-mode figures with the ``nao`` simulator profile (motor model,
  play, friction, transport delay, NAO's sensors), suffixed ``_nao``, and the CPU time
  per step of both profiles (``core_step_cpu_us``: process time, less sensitive to
  other processes than wall time), and ``core_step_cpu_us_held``: the ``ideal`` core
  with the whole-body feed-forward held for the 10 ms DCM cycle (``feedforward_period``,
  as the ``nao`` profile does);
* ``walk_*``: the walking closed loop replayed. The in-process stack (:class:`StackLoop`,
  lockstep) stands 1 s and walks 0.2 m/s for ``--walk-seconds`` of sim time per
  profile while a :class:`CommandLog` records the low level's commands; a fresh
  simulator of that profile then replays them (the same run, without the MPC),
  observed at 100 Hz as the node publishes, its drives keeping no figures as in the
  node. Per physics step (observations included):
  CPU time (``walk_cpu_us_<profile>``), wall time median / p95, the share of a core at
  a real-time factor of 1 (``walk_core_share_<profile>``), the ratio to bare
  ``mj_step`` of the same model in the same process (``walk_over_bare_<profile>``), and
  the observation's own wall time (``walk_observation_us_<profile>``, per call).

``--skip-node`` leaves out the node figure (it starts a process); ``--walk-only`` prints
only the walking replay.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import signal
import subprocess
import time
from dataclasses import replace

import mujoco
import numpy as np

from nao_locomotion.loop.stack_loop import LoopParams, StackLoop
from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.sim import LowLevelParams, SimParams, Simulator
from nao_locomotion.sim.command_log import CommandLog
from nao_locomotion.sim.profiles import sim_profile

SIM_SECONDS = 3.0
WORKSPACE = pathlib.Path(__file__).resolve().parent.parent


def bare_mujoco_rtf(sim: Simulator) -> float:
    data = mujoco.MjData(sim.model)
    data.qpos[:] = sim.data.qpos
    n = int(SIM_SECONDS / sim.dt)
    start = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(sim.model, data)
    return SIM_SECONDS / (time.perf_counter() - start)


def core_hold_rtf() -> float:
    sim = Simulator()
    start = time.perf_counter()
    sim.step(int(SIM_SECONDS / sim.dt))
    return SIM_SECONDS / (time.perf_counter() - start)


def core_torque(sim: Simulator) -> tuple[float, np.ndarray]:
    nom = sim.controller.nominal
    times = np.arange(12) * 0.025
    knee = [MOTOR_JOINTS.index(n) for n in ("LKneePitch", "RKneePitch")]
    step_times = []
    cpu = time.process_time()
    start = time.perf_counter()
    while sim.time < SIM_SECONDS:
        q = np.tile(nom, (12, 1))
        q[:, knee] += 0.1 * np.sin(np.pi * (sim.time + times))[:, None]
        v = np.gradient(q, 0.025, axis=0)
        sim.controller.accept_plan(sim.time, MOTOR_JOINTS, times, q, v, [[]] * 12, sim.time)
        for k in range(20):
            t0 = time.perf_counter()
            sim.step(1)
            if k % 2 == 1:
                sim.observation()
            step_times.append(time.perf_counter() - t0)
    sim.cpu_per_step = (time.process_time() - cpu) / len(step_times)
    return SIM_SECONDS / (time.perf_counter() - start), np.array(step_times)


def record_walk(params: SimParams, seconds: float) -> CommandLog:
    """The low level's commands of the in-process stack standing 1 s, then walking 0.2 m/s."""
    loop_params = LoopParams(sim=params)
    if not params.imu.measures_yaw:  # an IMU without yaw: the estimator integrates it
        loop_params = replace(loop_params, estimator=replace(loop_params.estimator,
                                                             yaw_source="gyro"))
    loop = StackLoop(loop_params)
    log = CommandLog()
    log.record(loop.sim)
    records = loop.run(seconds, lambda t: (0.2 if t >= 1.0 else 0.0, 0.0, 0.0))
    if records[-1].fallen:
        raise RuntimeError("the recorded walk fell")
    return log


def replay_walk(params: SimParams, log: CommandLog, seconds: float) -> dict[str, float]:
    """Per-step figures of replaying ``log`` (see the module docstring)."""
    # The recording simulator was reset by its constructor and by StackLoop's. As in the
    # node, the drives keep no scenario figures.
    sim = Simulator(params, drive_figures=False)
    sim.reset()
    sim.observation()
    walls, obs_walls = [], []
    last = [time.perf_counter()]

    def after_step(s: Simulator) -> None:
        if s.step_count % 10 == 0:
            t0 = time.perf_counter()
            s.observation()
            obs_walls.append(time.perf_counter() - t0)
        now = time.perf_counter()
        walls.append(now - last[0])
        last[0] = now

    n = round(seconds / sim.dt)
    cpu = time.process_time()
    last[0] = time.perf_counter()
    log.replay(sim, n, after_step)
    cpu_us = (time.process_time() - cpu) / n * 1e6
    bare_us = 1e6 * sim.dt / bare_mujoco_rtf(sim)
    walls_us = 1e6 * np.array(walls)
    return {"cpu_us": round(cpu_us, 1),
            "wall_us_median": round(float(np.median(walls_us)), 1),
            "wall_us_p95": round(float(np.percentile(walls_us, 95)), 1),
            "core_share": round(cpu_us * 1e-6 / sim.dt, 3),
            "bare_us": round(bare_us, 1),
            "over_bare": round(cpu_us / bare_us, 2),
            "observation_us": round(float(np.median(obs_walls)) * 1e6, 1),
            "fallen": sim.observation().fallen}


def walk_figures(seconds: float) -> dict:
    out = {"walk_seconds": seconds}
    for name in ("nao", "ideal"):
        params = sim_profile(name)
        figures = replay_walk(params, record_walk(params, seconds), seconds)
        out.update({f"walk_{k}_{name}": v for k, v in figures.items()})
    return out


def node_rtf(window: float = 4.0) -> float:
    """Sim seconds per wall second of the node process, from its /clock."""
    import rclpy
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock

    from nao_ros_common import qos

    env = {**os.environ, "ROS_DOMAIN_ID": str(150 + os.getpid() % 50),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    exe = WORKSPACE / "install/nao_sim_bridge/lib/nao_sim_bridge/mujoco_sim"
    proc = subprocess.Popen([str(exe), "--ros-args", "--params-file",
                             str(WORKSPACE / "config/mujoco_sim.yaml"), "-p", "pacing:=realtime",
                             "-p", "real_time_factor:=100.0"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    rclpy.init()
    node = Node("bench_sim_listener")
    last = [0]
    node.create_subscription(Clock, "/clock", lambda m: last.__setitem__(
        0, m.clock.sec * 10**9 + m.clock.nanosec), qos.CLOCK)
    for topic, kind in _sensor_topics().items():
        node.create_subscription(kind, topic, lambda _m: None, qos.SENSOR, raw=True)
    try:
        deadline = time.monotonic() + 60
        while last[0] < 1e9 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        t_wall0, t_sim0 = time.monotonic(), last[0]
        while time.monotonic() < t_wall0 + window:
            rclpy.spin_once(node, timeout_sec=0.05)
        return (last[0] - t_sim0) * 1e-9 / (time.monotonic() - t_wall0)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(20)


def _sensor_topics():
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu, JointState

    return {"/joint_states": JointState, "/imu": Imu, "/l_foot/wrench": WrenchStamped,
            "/r_foot/wrench": WrenchStamped, "/sim/ground_truth/odom": Odometry}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--walk-seconds", type=float, default=6.0,
                        help="sim seconds of the recorded walk per profile (default 6)")
    parser.add_argument("--skip-node", action="store_true", help="no node figure")
    parser.add_argument("--walk-only", action="store_true",
                        help="only the walking replay figures")
    args = parser.parse_args()
    walk = walk_figures(args.walk_seconds)
    if args.walk_only:
        print(json.dumps({"bench": "sim", **walk}))
        return
    sim = Simulator(SimParams(low_level=LowLevelParams(control_mode="torque")))
    bare = bare_mujoco_rtf(sim)
    hold = core_hold_rtf()
    torque, steps = core_torque(sim)
    nao = Simulator(sim_profile("nao", SimParams(low_level=LowLevelParams(control_mode="torque"))))
    torque_nao, steps_nao = core_torque(nao)
    held = Simulator(SimParams(low_level=LowLevelParams(control_mode="torque",
                                                        feedforward_period=0.01)))
    core_torque(held)
    node = float("nan") if args.skip_node else node_rtf()
    print(json.dumps({
        "bench": "sim",
        "sim_seconds": SIM_SECONDS,
        "bare_mujoco_rtf": round(bare, 2),
        "core_hold_rtf": round(hold, 2),
        "core_torque_rtf": round(torque, 2),
        "node_rtf": round(node, 2),
        "core_step_us_median": round(float(np.median(steps)) * 1e6, 1),
        "core_step_us_p95": round(float(np.percentile(steps, 95)) * 1e6, 1),
        "core_step_cpu_us": round(sim.cpu_per_step * 1e6, 1),
        "core_torque_rtf_nao": round(torque_nao, 2),
        "core_step_us_median_nao": round(float(np.median(steps_nao)) * 1e6, 1),
        "core_step_us_p95_nao": round(float(np.percentile(steps_nao, 95)) * 1e6, 1),
        "core_step_cpu_us_nao": round(nao.cpu_per_step * 1e6, 1),
        "core_step_cpu_us_held": round(held.cpu_per_step * 1e6, 1),
        "core_torque_over_bare": round(torque / bare, 3),
        "node_over_bare": round(node / bare, 3),
        "fallen": sim.observation().fallen,
        "fallen_nao": nao.observation().fallen,
        **walk,
    }))


if __name__ == "__main__":
    main()
