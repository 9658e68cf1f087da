"""The ``nao`` profile's simulator computes what it computed before it was made faster.

``data/nao_reference.npz`` was recorded with main's code at commit 1afdf2a, before the
simulator's per-step work was cut (issue 10), by running this file with that commit's
``nao_locomotion`` first on the Python path: ``python test/sim/test_nao_profile_reference.py``.
The scripted run drives the three control modes with a moving plan, commanded sole
wrenches and a push through every NAO model (transport delay, held feed-forward, motor
model, play, friction, encoders, FSR and IMU errors). The physics must be equal to
round-off (measured: bit for bit), the sensor readings too.
"""

from __future__ import annotations

import pathlib
from dataclasses import replace

import numpy as np

from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.sim import SimParams, Simulator
from nao_locomotion.sim.profiles import sim_profile

REFERENCE = pathlib.Path(__file__).parent / "data" / "nao_reference.npz"
MODES = ("torque", "position", "stiffness")


def scripted_motion() -> dict[str, np.ndarray]:
    """State and every observation field every 10 ms of a scripted 0.6 s run per mode."""
    out: dict[str, list] = {}
    for mode in MODES:
        base = SimParams()
        params = sim_profile("nao", replace(base, low_level=replace(base.low_level,
                                                                    control_mode=mode)))
        sim = Simulator(params)
        nominal = sim.controller.nominal
        times = np.arange(12) * 0.025
        joints = [MOTOR_JOINTS.index(n) for n in ("LKneePitch", "RKneePitch",
                                                  "LAnklePitch", "LShoulderPitch")]
        sim.step(50)
        for tick in range(30):
            q = np.tile(nominal, (12, 1))
            q[:, joints] += 0.15 * np.sin(2.0 * np.pi * (sim.time + times))[:, None]
            v = np.gradient(q, 0.025, axis=0)
            sim.controller.accept_plan(sim.time, MOTOR_JOINTS, times, q, v, [[]] * 12,
                                       sim.time)
            share = 0.5 + 0.45 * np.sin(3.0 * sim.time)
            for sole, part in (("l_sole", share), ("r_sole", 1.0 - share)):
                sim.controller.accept_wrench(sole, sole, sim.time,
                                             [0.0, 0.0, 52.0 * part, 0.3, -0.4, 0.0],
                                             sim.time)
            if tick == 15:
                sim.apply_push([8.0, -6.0, 0.0])
            for _ in range(2):
                sim.step(10)
                obs = sim.observation()
                row = {"qpos": sim.data.qpos, "qvel": sim.data.qvel, "q": obs.q, "v": obs.v,
                       "effort": obs.effort, "true_v": obs.true_v,
                       "temperature": obs.motor_temperature, "gyro": obs.gyro,
                       "accel": obs.accel, "imu_quat": obs.imu_quat_xyzw,
                       "base": np.concatenate([obs.base_pos, obs.base_quat_xyzw,
                                               obs.base_lin_vel, obs.base_ang_vel]),
                       "fallen": np.array([obs.fallen])}
                for key in ("fsr", "sole_wrench", "true_sole_wrench"):
                    row[key] = np.concatenate([getattr(obs, key)[s] for s in
                                               ("l_sole", "r_sole")])
                for key, value in row.items():
                    out.setdefault(key, []).append(np.array(value, dtype=float))
    return {k: np.array(v) for k, v in out.items()}


if __name__ == "__main__":
    np.savez_compressed(REFERENCE, **scripted_motion())


def test_nao_profile_computes_what_it_did_before_the_speed_up():
    now = scripted_motion()
    reference = np.load(REFERENCE)
    assert set(now) == set(reference.files)
    for key in reference.files:
        scale = max(1.0, float(np.abs(reference[key]).max()))
        assert np.abs(now[key] - reference[key]).max() <= 1e-9 * scale, key
