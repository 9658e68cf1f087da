"""The state_estimator node on the mujoco_sim node's sensors, against its ground truth.

Both as real processes over DDS on sim time; the simulator free-runs (no plan
publisher) holding the standing pose; a torso push makes the base move.
"""

import time

import numpy as np
import pytest
from conftest import CONFIG_DIR, wait_for
from gait_estimation_probe import Probe
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry

from nao_ros_common import qos

pytestmark = pytest.mark.integration


def by_stamp(msgs):
    out = {}
    for m in msgs:
        s = m.header.stamp
        p, v = m.pose.pose.position, m.twist.twist.linear
        out[s.sec * 10**9 + s.nanosec] = (np.array([p.x, p.y, p.z]), np.array([v.x, v.y, v.z]))
    return out


def test_estimate_follows_ground_truth_of_the_simulated_robot(start_node):
    probe = Probe("estimator_sim_probe")
    try:
        probe.subscribe(Odometry, "/state_estimate/odom", qos.SENSOR)
        probe.subscribe(Odometry, "/sim/ground_truth/odom", qos.SENSOR)
        push = probe.publisher(WrenchStamped, "/sim/external_wrench", qos.COMMAND)
        est = start_node("nao_mpc_ros", "state_estimator", "--ros-args", "--params-file",
                         str(CONFIG_DIR / "state_estimator.yaml"), "-p", "use_sim_time:=true")
        # ideal: the 1 cm/s bound is for exact joint velocities (nao's are differentiated
        # 12-bit positions: 0.0106 m/s RMSE in x, measured).
        sim = start_node("nao_sim_bridge", "mujoco_sim", "--ros-args", "-p",
                         "real_time_factor:=1.0", "-p", "profile:=ideal")
        assert wait_for(lambda: len(probe.messages("/state_estimate/odom")) > 200, 60.0), \
            est.output() + sim.output()
        assert wait_for(lambda: push.get_subscription_count() > 0, 10.0)
        msg = WrenchStamped()
        msg.header.frame_id = "world"
        msg.wrench.force.y = 10.0
        push.publish(msg)
        time.sleep(3.0)
        estimates = by_stamp(probe.messages("/state_estimate/odom"))
        truth = by_stamp(probe.messages("/sim/ground_truth/odom"))
        common = sorted(set(estimates) & set(truth))
        assert len(common) > 250, (len(estimates), len(truth))  # > 2.5 s at 100 Hz
        pe = np.array([estimates[k][0] for k in common])
        pt = np.array([truth[k][0] for k in common])
        ve = np.array([estimates[k][1] for k in common])
        vt = np.array([truth[k][1] for k in common])
        rmse = np.sqrt(np.mean((ve - vt) ** 2, axis=0))
        print({"samples": len(common), "velocity_rmse_torso_axes": rmse.round(5).tolist(),
               "max_true_speed": np.abs(vt).max(axis=0).round(4).tolist(),
               "position_error_max": np.abs(pe - pt).max(axis=0).round(5).tolist()})
        assert np.abs(vt[:, 1]).max() > 0.02          # the push moved the robot
        assert np.all(rmse < 0.01)
        assert np.all(np.abs(pe - pt).max(axis=0) < 0.01)
        assert est.alive() and sim.alive()
    finally:
        probe.close()
