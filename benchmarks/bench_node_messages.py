"""Benchmark of the gait scheduler's and the state estimator's per-message work (µs/call).

The two nodes run in this process (real rclpy nodes, their publishers on DDS, no
subscriber) and their callbacks are called directly, without an executor, so the figures
are the CPU of each node's own work per tick or sample:

* gait, per 20 ms tick while walking at 0.2 m/s: ``scheduler_step`` (the core's schedule
  sampling), ``schedule_message`` (the schedule's JointTrajectory, refilled as the node
  does), ``node_tick`` (the node's whole tick: command filter, scheduler, both messages,
  publish);
* estimator, per 100 Hz sensor sample of the simulator's ``nao`` profile standing on hold:
  ``estimator_step`` (the core), ``node_sample`` (the node's four sensor callbacks of
  one sample: checks, matching, step, odometry and contacts messages, publish).

The same-process baseline is rclpy's deserialisation of what a subscriber receives per
call (the schedule and twist for the gait, the four sensor messages for the estimator):
work every reader pays, independent of these nodes' code, so the ratios compare runs
made under different machine load. One JSON line.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Imu, JointState

from nao_locomotion.estimation import EstimatorObservation, StateEstimator
from nao_locomotion.gait import GaitObservation, GaitScheduler, VelocityCommandFilter
from nao_locomotion.model import MOTOR_JOINTS, SOLE_FRAMES
from nao_locomotion.sim import Simulator
from nao_locomotion.sim.profiles import sim_profile
from nao_mpc_ros.gait_scheduler_node import GaitSchedulerNode
from nao_mpc_ros.state_estimator_node import StateEstimatorNode
from nao_ros_common import contact_schedule_msg
from nao_ros_common.conversions import seconds_to_stamp
from nao_sim_bridge.sensor_messages import SensorMessages, stamp_from_ns

TICKS = 1000
SAMPLES = 1000
#: Sensor sample period (s): the shipped ``publish_rate`` of config/mujoco_sim.yaml.
SAMPLE_PERIOD = 0.01


def _stats(seconds: list[float]) -> dict:
    us = 1e6 * np.asarray(seconds)
    return {"median_us": round(float(np.median(us)), 1),
            "p95_us": round(float(np.percentile(us, 95)), 1)}


def _timed(calls) -> list[float]:
    out = []
    for call in calls:
        start = time.perf_counter()
        call()
        out.append(time.perf_counter() - start)
    return out


def gait_figures() -> dict:
    command_filter = VelocityCommandFilter()
    core = GaitScheduler()
    schedule_message = contact_schedule_msg.ContactScheduleMessage()
    node = GaitSchedulerNode()
    step, encode, tick, baseline = [], [], [], []
    try:
        for k in range(TICKS):
            t = 0.02 * k
            command_filter.request(0.2, 0.0, 0.0, t)
            node.filter.request(0.2, 0.0, 0.0, t)
            observation = GaitObservation(command_filter.step(t))
            start = time.perf_counter()
            schedule = core.step(observation, t)
            step.append(time.perf_counter() - start)
            start = time.perf_counter()
            msg = schedule_message.fill(schedule, seconds_to_stamp(t))
            encode.append(time.perf_counter() - start)
            start = time.perf_counter()
            node._tick(t)
            tick.append(time.perf_counter() - start)
            wire = serialize_message(msg)
            start = time.perf_counter()
            deserialize_message(wire, type(msg))
            baseline.append(time.perf_counter() - start)
    finally:
        node.destroy_node()
    return {"ticks": TICKS, "scheduler_step": _stats(step), "schedule_message": _stats(encode),
            "node_tick": _stats(tick), "baseline_deserialize_schedule": _stats(baseline),
            "node_tick_to_baseline_ratio": round(
                float(np.median(tick) / np.median(baseline)), 2)}


def sensor_wire() -> list[tuple[float, dict[str, bytes], EstimatorObservation]]:
    """Per sample: its time, the serialised sensor messages, the core's observation."""
    params = sim_profile("nao")
    sim = Simulator(params)
    messages = SensorMessages(params.imu)
    steps = round(SAMPLE_PERIOD / params.model.timestep)
    out = []
    for _ in range(SAMPLES):
        sim.step(steps)
        obs = sim.observation()
        messages.fill(obs, stamp_from_ns(round(obs.time * 1e9)))
        wire = {"joint_states": serialize_message(messages.joints),
                "imu": serialize_message(messages.imu),
                **{k: serialize_message(messages.wrenches[s])
                   for k, s in zip(("l_foot", "r_foot"), SOLE_FRAMES, strict=True)}}
        w = [obs.sole_wrench[s] for s in SOLE_FRAMES]
        cov = np.asarray(messages.imu.orientation_covariance).reshape(3, 3)
        out.append((obs.time, wire, EstimatorObservation(
            joint_names=MOTOR_JOINTS, joint_positions=obs.q, joint_velocities=obs.v,
            imu_orientation=obs.imu_quat_xyzw, imu_angular_velocity=obs.gyro,
            imu_linear_acceleration=obs.accel,
            sole_normal_force=np.array([x[2] for x in w]),
            sole_torque=np.array([[x[3], x[4]] for x in w]),
            orientation_covariance=cov)))
    return out


def estimator_figures() -> dict:
    samples = sensor_wire()
    types = {"joint_states": JointState, "imu": Imu, "l_foot": WrenchStamped,
             "r_foot": WrenchStamped}
    core = StateEstimator()
    node = StateEstimatorNode()
    step, sample_times, baseline = [], [], []
    try:
        for t, wire, observation in samples:
            start = time.perf_counter()
            core.step(observation, t)
            step.append(time.perf_counter() - start)
            start = time.perf_counter()
            received = {k: deserialize_message(b, types[k]) for k, b in wire.items()}
            baseline.append(time.perf_counter() - start)
            start = time.perf_counter()
            for key, msg in received.items():
                node._on(key, msg)
            sample_times.append(time.perf_counter() - start)
    finally:
        node.destroy_node()
    return {"samples": SAMPLES, "estimator_step": _stats(step),
            "node_sample": _stats(sample_times),
            "baseline_deserialize_sample": _stats(baseline),
            "node_sample_to_baseline_ratio": round(
                float(np.median(sample_times) / np.median(baseline)), 2),
            "samples_estimated": node._published}


def main() -> None:
    os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rclpy.init()
    try:
        gait = gait_figures()
        estimator = estimator_figures()
    finally:
        rclpy.try_shutdown()
    print(json.dumps({"benchmark": "node_messages",
                      "load_average_1min": round(os.getloadavg()[0], 2),
                      "gait": gait, "estimator": estimator}))


if __name__ == "__main__":
    main()
