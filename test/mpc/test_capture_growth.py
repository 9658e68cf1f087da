"""The foothold's capture-point growth term (``capture_growth_*``): a pushed robot's next
foothold moves by how much farther its capture point will have diverged from the
reference's at touchdown, computed here independently by integrating the linear inverted
pendulum of the robot and of its reference about the same stance point; and only once a
push is detected (the error beyond the deadband stays above the trigger for the onset),
for the hold after it, then decaying: not for the walk's sway or a one-tick spike."""

import numpy as np
import pytest
from schedules import bare_references

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.mpc.capture_growth import CaptureGrowth, GrowthMemory
from nao_locomotion.mpc.preparation import copy_reference_state

DT, NODES, SWING_NODES = 0.02, 26, 15   # a 0.3 s swing from node 0, touchdown at node 15
WIDTH, HEIGHT = 0.1, 0.3
GRAVITY = 9.81  # m/s²


def generator(gain, deadband=0.0, max_growth=100.0, bias_time=1.0, gate=(0.0, 0.0, 0.0, 0.0)):
    """The references with a growth term; ``gate`` (trigger m, onset s, hold s, decay s):
    the push detection (zeros: every counted error acts)."""
    return bare_references(
        WIDTH, capture_gain=1.0, max_step_length=0.3, min_width_fraction=0.0,
        max_extra_width=0.3, growth=CaptureGrowth(gain, deadband, max_growth, bias_time, 0.0,
                                                  *gate))


def schedule(t0, nodes_left):
    """The left sole swings until node ``nodes_left``, the right one stands."""
    contact = np.ones((NODES, 2))
    contact[:nodes_left, 0] = 0.0
    progress = np.zeros((NODES, 2))
    progress[:nodes_left, 0] = (SWING_NODES - nodes_left + np.arange(nodes_left)) / SWING_NODES
    return ContactSchedule(t0, DT, contact, np.zeros((NODES, 2)), progress)


SOLES = (np.array([[0.0, WIDTH / 2, 0.0], [0.0, -WIDTH / 2, 0.0]]), np.zeros(2),
         np.tile([0.0, 0.0, 1.0], (2, 1)))


def left_foothold(ref, ticks):
    """Left foothold (2,) after ``ticks`` [(t, com (3,), com velocity (3,))], standing
    command, the left sole swinging to node SWING_NODES of the first tick."""
    for k, (t, com, velocity) in enumerate(ticks):
        ref.stage_references(t, schedule(t, SWING_NODES - k), (0.0, 0.0, 0.0), com, velocity,
                             0.0, SOLES)
    return ref.footholds[0, :2].copy()


def pendulum_capture_point(c, v, p, t, steps=20000):
    """ξ = c + ċ/ω after ``t`` s of the linear inverted pendulum c̈ = ω² (c − p) (RK4)."""
    omega2 = GRAVITY / HEIGHT
    x = np.r_[c, v].astype(float)
    h = t / steps

    def f(s):
        return np.r_[s[2:], omega2 * (s[:2] - p)]

    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x[:2] + x[2:] / np.sqrt(omega2)


def test_the_shift_is_the_pendulum_divergence_until_touchdown():
    # The reference is set at the first tick's CoM; 20 ms later the CoM is pushed 2 cm
    # ahead and 1 cm left of it, moving at (0.15, -0.1) m/s (the reference stands still).
    c_ref = np.zeros(2)
    com = np.array([0.02, 0.01, HEIGHT])
    velocity = np.array([0.15, -0.1, 0.0])
    ticks = [(0.0, np.r_[c_ref, HEIGHT], np.zeros(3)), (DT, com, velocity)]
    shift = left_foothold(generator(1.0), ticks) - left_foothold(generator(0.0), ticks)

    t_td = (SWING_NODES - 1) * DT        # touchdown 14 nodes after the second tick
    stance = SOLES[0][1, :2]             # both pendulums about the right sole
    robot = pendulum_capture_point(com[:2], velocity[:2], stance, t_td)
    reference = pendulum_capture_point(c_ref, np.zeros(2), stance, t_td)
    present = com[:2] + velocity[:2] / np.sqrt(GRAVITY / HEIGHT) - c_ref
    # The growth beyond the present error (which the capture term and the reference's
    # anchoring already hold).
    assert shift == pytest.approx((robot - reference) - present, abs=1e-6)
    assert np.linalg.norm(shift) > 0.05   # 2.5 cm of error grew to more than 7 cm


def test_the_growth_factor_is_bounded():
    ticks = [(0.0, np.r_[0.0, 0.0, HEIGHT], np.zeros(3)),
             (DT, np.r_[0.0, 0.0, HEIGHT], np.r_[0.2, 0.0, 0.0])]
    base = left_foothold(generator(0.0), ticks)
    error = 0.2 / np.sqrt(GRAVITY / HEIGHT)
    bounded = left_foothold(generator(1.0, max_growth=2.0), ticks) - base
    assert bounded == pytest.approx([error * (2.0 - 1.0), 0.0], abs=1e-9)
    half = left_foothold(generator(0.5, max_growth=2.0), ticks) - base
    assert half == pytest.approx(bounded / 2, abs=1e-9)


def test_sway_within_the_deadband_moves_nothing_and_a_push_beyond_it_does():
    rest = (0.0, np.r_[0.0, 0.0, HEIGHT], np.zeros(3))
    omega = np.sqrt(GRAVITY / HEIGHT)
    for vy, moves in ((0.015 * omega, False), (0.05 * omega, True)):   # 1.5 cm, 5 cm
        ticks = [rest, (DT, np.r_[0.0, 0.0, HEIGHT], np.r_[0.0, vy, 0.0])]
        shift = (left_foothold(generator(1.0, deadband=0.02), ticks)
                 - left_foothold(generator(0.0), ticks))
        if moves:   # only the 3 cm beyond the deadband grows
            growth = np.exp(omega * (SWING_NODES - 1) * DT) - 1.0
            assert shift == pytest.approx([0.0, 0.03 * growth], abs=1e-9)
        else:
            assert shift == pytest.approx([0.0, 0.0], abs=1e-12)


def test_a_steady_lag_behind_the_reference_is_learnt_and_stops_growing():
    # The walk's CoM 1.8 cm behind its reference for many ticks (a speed shortfall): the
    # error's mean takes it, so the foothold moves less and less.
    growth = CaptureGrowth(1.0, 0.02, 6.0, 0.5)
    memory = GrowthMemory()
    deviations = []
    for _ in range(200):
        deviation, memory = growth.deviation(np.array([-0.045, 0.0]), memory, 0.3, DT)
        deviations.append(float(np.linalg.norm(deviation)))
    bias = memory.bias
    # The deadband and the mean are in the heading frame (yaw 0.3).
    assert deviations[0] == pytest.approx(0.045 * np.cos(0.3) - 0.02, abs=1e-9)
    assert deviations[-1] < 1e-3
    assert bias == pytest.approx([-0.045 * np.cos(0.3), 0.045 * np.sin(0.3)], abs=1e-3)


def test_walking_sideways_the_lateral_deadband_widens():
    growth = CaptureGrowth(1.0, 0.02, 10.0, 1.0, sway_time=0.2)
    error = np.array([0.03, 0.04])   # heading frame = world at yaw 0
    standing, _ = growth.deviation(error, GrowthMemory(), 0.0, 0.0)
    sideways, _ = growth.deviation(error, GrowthMemory(), 0.0, 0.0, side_speed=-0.15)
    assert standing == pytest.approx([0.01, 0.02], abs=1e-12)
    assert sideways == pytest.approx([0.01, 0.0], abs=1e-12)   # 4 cm within 2 + 3 cm
    wider, _ = growth.deviation(2 * error, GrowthMemory(), 0.0, 0.0, side_speed=0.15)
    assert wider == pytest.approx([0.04, 0.08 - 0.05], abs=1e-12)


# The push gate of the defaults: 4 cm beyond the deadband for 40 ms (three ticks), held
# 1.5 s after the last such tick, then closing over 0.5 s.
GATE = (0.04, 0.04, 1.5, 0.5)


def foothold_shifts(errors, gate=GATE, deadband=0.02):
    """The left foothold's growth shift (2,) at each tick of a standing robot whose CoM
    velocity gives the capture-point ``errors`` [(x, y) m] one tick after another (each
    tick's touchdown SWING_NODES ahead)."""
    omega = np.sqrt(GRAVITY / HEIGHT)
    gated, free = generator(1.0, deadband, bias_time=1e9, gate=gate), generator(0.0)
    out = []
    for k, e in enumerate([(0.0, 0.0), *errors]):
        tick = (k * DT, np.r_[0.0, 0.0, HEIGHT], np.r_[np.asarray(e) * omega, 0.0])
        out.append(left_foothold(gated, [tick]) - left_foothold(free, [tick]))
    return np.array(out[1:])


def test_a_one_tick_velocity_spike_moves_no_foothold():
    # An impact's estimated-velocity spike: 8 cm of capture-point error for one tick.
    spike = [(0.0, 0.0), (0.0, 0.08), (0.0, 0.0), (0.0, 0.0)]
    assert np.abs(foothold_shifts(spike)).max() == 0.0
    # Without the gate the spike throws the foothold by centimetres.
    assert np.abs(foothold_shifts(spike, gate=(0.0, 0.0, 0.0, 0.0))).max() > 0.1


def test_sway_beyond_the_deadband_but_below_the_trigger_moves_no_foothold():
    sway = [(0.0, 0.055)] * 8   # 3.5 cm beyond the 2 cm deadband for 0.16 s
    assert np.abs(foothold_shifts(sway)).max() == 0.0
    assert np.abs(foothold_shifts(sway, gate=(0.0, 0.0, 0.0, 0.0))[0]).max() > 0.05


def test_a_push_acts_after_the_onset():
    push = [(0.0, 0.07)] * 5   # 5 cm beyond the deadband
    shifts = foothold_shifts(push)
    assert np.abs(shifts[:2]).max() == 0.0     # above the trigger for 0 and 20 ms
    # The third tick (40 ms over): the full growth to the touchdown SWING_NODES ahead.
    growth = np.exp(np.sqrt(GRAVITY / HEIGHT) * SWING_NODES * DT) - 1.0
    assert shifts[2] == pytest.approx([0.0, 0.05 * growth], abs=1e-9)
    assert np.all(shifts[2:, 1] > 0.05)


def test_after_a_push_the_growth_holds_then_decays():
    growth = CaptureGrowth(1.0, 0.02, 10.0, 1e9, 0.0, *GATE)
    memory = GrowthMemory()
    for _ in range(3):   # detected
        _, memory = growth.deviation(np.array([0.08, 0.0]), memory, 0.0, DT)
    shares = []
    for _ in range(110):  # then 1 cm beyond the deadband, below the trigger, for 2.2 s
        acting, memory = growth.deviation(np.array([0.03, 0.0]), memory, 0.0, DT)
        shares.append(acting[0] / 0.01)
    t = DT * np.arange(1, 111)   # since the last detection
    expected = np.clip(1.0 - (t - 1.5) / 0.5, 0.0, 1.0)
    assert shares == pytest.approx(expected, abs=1e-6)
    assert shares[74] == pytest.approx(1.0) and shares[-1] == 0.0


def test_the_gate_is_part_of_the_reference_state():
    # The MPC's preparation and restore copy the reference state: the gate must survive.
    ref = generator(1.0, 0.02, gate=GATE)
    omega = np.sqrt(GRAVITY / HEIGHT)
    for k in range(3):
        ref.stage_references(k * DT, schedule(k * DT, SWING_NODES - k), (0.0, 0.0, 0.0),
                             np.r_[0.0, 0.0, HEIGHT], np.r_[0.0, 0.08 * omega, 0.0], 0.0,
                             SOLES)
    copied = copy_reference_state(ref.state)
    assert copied is not None and copied.capture.quiet == 0.0
    assert copied.capture.over == pytest.approx(0.04)
    ref.state.capture.bias[0] = 1.0
    assert copied.capture.bias[0] == 0.0
