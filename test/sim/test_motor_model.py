"""The drives against hand-computed values: speed envelope, no-load saturation, heat,
stiffness cut, gearbox friction and play."""

import mujoco
import numpy as np
import pytest

from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.sim import SimParams, Simulator
from nao_locomotion.sim.joint_play import JointPlay
from nao_locomotion.sim.motor_model import MotorModel, MotorParams
from nao_locomotion.sim.mujoco_model import ModelOptions, NaoMjModel
from nao_locomotion.sim.profiles import sim_profile

KNEE = MOTOR_JOINTS.index("LKneePitch")
HIP_ROLL = MOTOR_JOINTS.index("LHipRoll")
HEAD = MOTOR_JOINTS.index("HeadYaw")
RPM = 2 * np.pi / 60


def test_joint_figures_follow_from_motor_and_reduction():
    m = MotorModel(MotorParams(motor_model=True))
    # 0.8 efficiency x ratio x 65 mNm; 8300 rpm over the ratio.
    assert m.peak_torque[KNEE] == pytest.approx(0.8 * 130.85 * 0.065)  # 6.804 N·m
    assert m.peak_torque[HIP_ROLL] == pytest.approx(0.8 * 201.3 * 0.065)  # 10.47 N·m
    assert m.no_load_speed[KNEE] == pytest.approx(8300 * RPM / 130.85)  # 6.643 rad/s
    assert m.no_load_speed[HIP_ROLL] == pytest.approx(8300 * RPM / 201.3)  # 4.318 rad/s
    assert m.no_load_speed[HEAD] == pytest.approx(11900 * RPM / 150.27)  # 8.293 rad/s


def test_torque_speed_envelope():
    m = MotorModel(MotorParams(motor_model=True))
    tau_s, w0 = m.peak_torque[KNEE], m.no_load_speed[KNEE]
    w = np.zeros(25)
    w[KNEE] = 3.0
    lower, upper = m.limits(w)
    assert upper[KNEE] == pytest.approx(tau_s * (1 - 3.0 / w0))  # forwards: the line
    assert lower[KNEE] == pytest.approx(-tau_s)  # braking: the current limit
    tau = m.step(np.full(25, 100.0), w, 0.001)
    assert tau[KNEE] == pytest.approx(tau_s * (1 - 3.0 / w0))
    assert m.saturated[KNEE]
    w[KNEE] = 1.2 * w0
    assert m.limits(w)[1][KNEE] < 0.0  # beyond no-load speed it cannot push forwards
    small = np.full(25, 0.01)
    assert m.step(small, np.zeros(25), 0.001) == pytest.approx(small)
    assert not m.saturated.any()


def test_a_free_drive_at_full_command_approaches_its_no_load_speed():
    """J w' = tau_s (1 - w / w0): w(t) = w0 (1 - exp(-t tau_s / (J w0)))."""
    m = MotorModel(MotorParams(motor_model=True))
    tau_s, w0 = m.peak_torque[KNEE], m.no_load_speed[KNEE]
    inertia, dt = 0.0075, 1e-4
    w = np.zeros(25)
    for _ in range(1000):
        w = w + dt * m.step(np.full(25, 1e3), w, dt) / inertia
    expected = w0 * (1 - np.exp(-0.1 * tau_s / (inertia * w0)))
    assert w[KNEE] == pytest.approx(expected, rel=1e-3)
    assert w[KNEE] < w0


def test_head_yaw_driven_at_full_command_saturates_at_its_no_load_speed():
    sim = Simulator(SimParams(motor=MotorParams(motor_model=True), settle_time=0.05))
    w0 = sim.drives.motor.no_load_speed[HEAD]
    q = np.tile(sim.controller.nominal, (2, 1))
    q[:, HEAD] = 2.0  # far ahead: the PD asks for many times the stall torque
    sim.controller.accept_plan(sim.time, MOTOR_JOINTS, [0.0, 1.0], q, np.zeros((2, 25)),
                               [[], []], sim.time)
    speeds = []
    for _ in range(150):
        sim.step(1)
        speeds.append(sim.observation().true_v[HEAD])
    speeds = np.array(speeds)
    assert speeds.max() <= w0 + 1e-6
    assert speeds.max() > 0.95 * w0  # it reaches the line's end within ~0.1 s
    assert sim.observation().effort[HEAD] < 0.1 * sim.drives.motor.peak_torque[HEAD]


def test_heating_at_constant_torque_and_the_stiffness_cut():
    """Knee at 2 N·m: I = 2 / (0.8 * 130.85 * 0.0214) A, P = I² R, and
    T(t) = T_env + P / C_t (1 - exp(-t C_t / C_h))."""
    p = MotorParams(motor_model=True)
    m = MotorModel(p)
    tau = np.zeros(25)
    tau[KNEE] = 2.0
    for _ in range(60_000):
        m.step(tau, np.zeros(25), 0.001)
    current = 2.0 / (0.8 * 130.85 * 0.0214)
    power = current**2 * 6.44
    ct, ch = 0.0198, 43.6
    expected = 27.0 + power / ct * (1 - np.exp(-60.0 * ct / ch))  # 33.9 °C
    assert m.temperature[KNEE] == pytest.approx(expected, abs=0.01)
    assert m.temperature[HEAD] == 27.0  # only leg drives heat
    hot = MotorModel(MotorParams(motor_model=True, initial_temperature=75.0))
    # Halfway between 70 and 80 °C: 1 - 0.7 * 0.5 of the stall torque.
    assert hot.limits(np.zeros(25))[1][KNEE] == pytest.approx(0.65 * hot.peak_torque[KNEE])
    assert hot.limits(np.zeros(25))[1][HEAD] == pytest.approx(hot.peak_torque[HEAD])


def test_gearbox_friction_is_a_fraction_of_the_effort_limit():
    mj = NaoMjModel(ModelOptions(gear_friction=0.033))
    knee_dof = mj.dof_adr["LKneePitch"]
    assert mj.model.dof_frictionloss[knee_dof] == pytest.approx(0.033 * 3.023, rel=1e-3)
    assert np.all(NaoMjModel().model.dof_frictionloss == 0.0)



def test_gearbox_friction_holds_below_and_subtracts_above_its_torque():
    """Head yaw of the floating robot without gravity, constant motor torque tau for 0.1 s
    from rest: J a = tau - f - c v with J = 1 / (M^-1)_hh (the torso turning back included),
    f the friction, c the joint damping: v(t) = (tau - f) / c (1 - exp(-c t / J))."""
    mj = NaoMjModel(ModelOptions(gear_friction=0.033))
    m = mj.model
    m.opt.gravity[:] = 0.0
    d = mujoco.MjData(m)
    dof = mj.dof_adr["HeadYaw"]
    f, c = m.dof_frictionloss[dof], m.dof_damping[dof]
    assert f == pytest.approx(0.033 * mj.effort_limit[MOTOR_JOINTS.index("HeadYaw")])
    for ratio in (0.5, 2.0, 4.0):
        mujoco.mj_resetData(m, d)
        d.qpos[2] = 1.0
        d.ctrl[mj.actuator_id["HeadYaw"]] = ratio * f
        for _ in range(100):
            mujoco.mj_step(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        inv_inertia = np.linalg.inv(full)[dof, dof]
        if ratio < 1.0:  # 0.009 rad/s: the soft constraint's creep; free, 0.86 rad/s
            assert abs(d.qvel[dof]) < 0.02 * inv_inertia * ratio * f * 0.1
        else:  # 1.446 vs 1.455 rad/s, 4.339 vs 4.365 rad/s
            expected = (ratio - 1.0) * f / c * (1.0 - np.exp(-c * inv_inertia * 0.1))
            assert d.qvel[dof] == pytest.approx(expected, rel=0.02)

def test_play_delays_the_torque_until_the_gap_is_crossed():
    """Semi-implicit Euler from the middle of a 1.2° gap at 1 N·m, J = 0.0075 kg·m²:
    theta_n = dt² (tau / J) n (n + 1) / 2 reaches b/2 at the first n beyond."""
    b, inertia, dt = np.radians(1.2), 0.0075, 0.001
    play = JointPlay(np.array([b]), np.array([inertia]))
    n_hit = next(n for n in range(1, 100) if dt**2 / inertia * n * (n + 1) / 2 >= b / 2)
    out = [play.step(np.array([1.0]), np.zeros(1), dt)[0] for _ in range(n_hit + 3)]
    assert out[:n_hit - 1] == [0.0] * (n_hit - 1)
    # Impact: the rotor's relative momentum J * w = n * dt * tau passes within one step.
    assert out[n_hit - 1] == pytest.approx(n_hit * dt * 1.0 / dt)
    assert out[n_hit:] == [1.0] * 3
    assert play.theta[0] == pytest.approx(b / 2)
    # Reversing crosses the whole gap: nothing passes for about sqrt(2 b J / tau).
    back = [play.step(np.array([-1.0]), np.zeros(1), dt)[0] for _ in range(40)]
    free = next(i for i, t in enumerate(back) if t != 0.0)
    assert free == pytest.approx(np.sqrt(2 * b * inertia) / dt, abs=1.5)
    assert JointPlay(np.zeros(1), np.zeros(1)).step(np.array([0.3]), np.zeros(1), dt) == 0.3


def vectorised_play_step(state, half, inertia, tau, a_joint, dt):
    """The play's update written over whole arrays (the module docstring's rules);
    ``state`` = [theta, omega] is updated."""
    theta, omega = state
    engaged = theta * tau >= half * np.abs(tau)
    free = ~engaged
    omega = np.where(free, omega + dt * (tau / inertia - a_joint), 0.0)
    theta = theta + dt * omega
    hit = free & (np.abs(theta) >= half)
    state[0] = np.clip(theta, -half, half)
    state[1] = np.where(hit, 0.0, omega)
    return np.where(engaged, tau, 0.0) + np.where(hit, inertia * omega / dt, 0.0)


def test_play_equals_the_rules_written_over_whole_arrays():
    # Six joints with play among 25, torques that reverse and joints that accelerate: every
    # joint crosses its gap and hits its ends many times.
    rng = np.random.default_rng(3)
    gaps = np.zeros(25)
    gaps[[2, 3, 4, 8, 9, 10]] = np.radians(1.2)
    inertia = np.where(gaps > 0, rng.uniform(0.003, 0.01, 25), 0.0)
    play = JointPlay(gaps, inertia)
    half, inertia_used = 0.5 * gaps, np.where(gaps > 0, inertia, 1.0)
    state = [np.zeros(25), np.zeros(25)]
    dt, impacts = 0.001, 0
    for k in range(3000):
        tau = 2.0 * np.sin(0.01 * k + np.arange(25)) + rng.normal(0, 0.3, 25)
        a_joint = rng.normal(0, 20, 25)
        out = play.step(tau, a_joint, dt)
        expected = vectorised_play_step(state, half, inertia_used, tau, a_joint, dt)
        impacts += int(np.count_nonzero(np.abs(expected) > np.abs(tau) + 1e-9))
        assert np.array_equal(out, expected)
        assert np.array_equal(play.theta, state[0]) and np.array_equal(play.omega, state[1])
    assert impacts > 100


def test_drives_that_keep_no_figures_drive_the_same():
    sims = [Simulator(sim_profile("nao"), drive_figures=keep) for keep in (True, False)]
    for sim in sims:
        sim.step(200)
    assert np.array_equal(sims[0].data.qpos, sims[1].data.qpos)
    assert sims[0].drives.figures()["leg_speed_max"] > 0.0
    with pytest.raises(RuntimeError):
        sims[1].drives.figures()
