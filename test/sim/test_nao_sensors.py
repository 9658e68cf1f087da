"""NAO's sensors: encoder quantisation, differentiated velocity, IMU without yaw, gyro
drift, FSR errors, and the transport delay and stiffness interface of the low level."""

from dataclasses import replace

import numpy as np
import pytest

from nao_locomotion.model import MOTOR_JOINTS, load_robot_model
from nao_locomotion.sim import SimParams, Simulator
from nao_locomotion.sim.fsr_errors import FsrErrorParams, FsrErrors
from nao_locomotion.sim.imu_sensor import ImuNoise, ImuSensor, level_quaternion
from nao_locomotion.sim.joint_encoders import EncoderParams, JointEncoders
from nao_locomotion.sim.low_level import LowLevelController, LowLevelParams, MotorState

STEP = 2 * np.pi / 4096  # 12 bits: 1.534 mrad = 0.088°
LEVEL = np.array([0.0, 0.0, 0.0, 1.0])


def test_encoder_quantises_to_twelve_bits_and_differentiates_over_the_dcm_cycle():
    enc = JointEncoders(EncoderParams(encoder_bits=12, velocity_window=0.01), 1, 0.001)
    assert enc.step == pytest.approx(np.radians(0.088), rel=0.01)
    assert enc.quantise(np.array([0.6 * STEP, 1.4 * STEP, -2.6 * STEP])) == pytest.approx(
        [STEP, STEP, -3 * STEP])
    speed = 0.5  # rad/s ramp
    for k in range(30):
        enc.record(np.array([speed * k * 0.001]))
    q_now, q_before = speed * 0.029, speed * 0.019
    assert enc.position()[0] == pytest.approx(STEP * round(q_now / STEP))
    expected = (STEP * round(q_now / STEP) - STEP * round(q_before / STEP)) / 0.01
    assert enc.velocity()[0] == pytest.approx(expected)
    assert abs(enc.velocity()[0] - speed) <= STEP / 0.01 + 1e-12  # one step in 10 ms


def test_simulator_reports_quantised_joints_and_true_speeds_apart():
    sim = Simulator(SimParams(encoders=EncoderParams(encoder_bits=12), settle_time=0.05))
    sim.step(20)
    obs = sim.observation()
    assert np.all(np.abs(obs.q / STEP - np.round(obs.q / STEP)) < 1e-9)
    moved = np.abs(sim.data.qvel[sim.mj.motor_dof]).max() * sim.dt  # since the sample
    assert np.abs(obs.q - sim.data.qpos[sim.mj.motor_qpos]).max() <= STEP / 2 + moved + 1e-9
    assert np.all(np.abs(obs.v / (STEP / 0.01) - np.round(obs.v / (STEP / 0.01))) < 1e-6)
    assert np.abs(obs.true_v - obs.v).max() > 0.0


def test_imu_angle_has_roll_and_pitch_but_no_yaw():
    roll, pitch, yaw = 0.1, -0.2, 0.7
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    quat = np.array([cy * cp * cr + sy * sp * sr, cy * cp * sr - sy * sp * cr,
                     cy * sp * cr + sy * cp * sr, sy * cp * cr - cy * sp * sr])  # Z-Y-X
    level = level_quaternion(quat)
    w, x, y, z = level
    assert np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)) == pytest.approx(0.0)
    assert np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)) == pytest.approx(roll)
    assert np.arcsin(2 * (w * y - z * x)) == pytest.approx(pitch)
    imu = ImuSensor(replace(ImuNoise.none(), measures_yaw=False))
    _, _, read = imu.read(np.zeros(3), np.zeros(3), quat, 0.0)
    assert read == pytest.approx(level)


def test_gyro_bias_drifts_as_a_seeded_random_walk():
    noise = replace(ImuNoise.none(), gyro_bias_std=0.001, gyro_bias_walk=2e-4,
                    noise_seed=3)
    runs = []
    for _ in range(2):
        imu = ImuSensor(noise)
        runs.append(np.array([imu.read(np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0]),
                                       0.01 * k)[0] for k in range(6000)]))
    assert runs[0] == pytest.approx(runs[1])
    steps = np.diff(runs[0], axis=0)
    assert steps.std() == pytest.approx(2e-4 * np.sqrt(0.01), rel=0.05)


def test_fsr_errors_are_offset_nonlinear_and_seeded():
    params = FsrErrorParams(fsr_offset_std=0.3, fsr_nonlinearity=-0.1, fsr_full_scale=25.0)
    a, b = FsrErrors(params, seed=5), FsrErrors(params, seed=5)
    assert a.offsets == pytest.approx(b.offsets)
    forces = np.array([0.0, 5.0, 12.5, 25.0])
    expected = np.maximum(forces * (1 - 0.1 * forces / 25.0) + a.offsets[1], 0.0)
    assert a.measure(1, forces) == pytest.approx(expected)  # 25 N reads 22.5 N + offset


def test_transport_delay_and_dcm_rate_stiffness_interface():
    robot = load_robot_model()
    state = lambda ctl: MotorState(q=ctl.nominal.copy(), v=np.zeros(25),  # noqa: E731
                                   base_quat_xyzw=LEVEL)
    head = MOTOR_JOINTS.index("HeadYaw")
    for mode in ("torque", "stiffness"):
        # stiffness_offset none: the targets are the plan's positions alone.
        ctl = LowLevelController(robot, LowLevelParams(
            control_mode=mode, transport_delay=0.01, stiffness_offset="none"), 0.001)
        fresh = LowLevelController(
            robot, LowLevelParams(control_mode=mode, stiffness_offset="none"), 0.001)
        torques, undelayed = [], []
        for k in range(40):
            t = 0.001 * k
            if k == 15:
                for c in (ctl, fresh):
                    q = np.tile(c.nominal, (2, 1))
                    q[:, head] += [0.01, 0.03]
                    c.accept_plan(t, MOTOR_JOINTS, [0.0, 0.1], q, np.zeros((2, 25)),
                                  [[], []], t)
            torques.append(ctl.step(state(ctl), t)[head])
            undelayed.append(fresh.step(state(fresh), t)[head])
        if mode == "torque":  # exactly the command of 10 steps earlier
            assert torques[10:] == pytest.approx(undelayed[:-10])
        else:  # targets taken every 10 ms (at 0, 10, 20 ms, ...), then 10 ms in transit
            servo = 20.0 * ctl.effort[head]  # servo_kp per N·m of limit, no feed-forward
            assert torques[25] == torques[29] != torques[30]
            # The plan sampled at 20 ms: 0.01 rad + 0.02 rad * 5 ms / 100 ms off nominal.
            assert torques[30] / servo == pytest.approx(0.011)
            assert torques[39] == torques[30]
