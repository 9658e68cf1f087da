"""The recovery-step trigger: capture point, support polygon, sole choice, and the
scheduler's recovery steps, against hand-computed values."""

import math

import numpy as np
import pytest

from nao_locomotion.gait import (
    LEFT,
    RIGHT,
    BalanceObservation,
    FilteredCommand,
    GaitObservation,
    GaitParams,
    GaitScheduler,
    VelocityCommand,
)
from nao_locomotion.gait.capture_step import (
    assess,
    capture_point,
    convex_hull,
    outside_distance,
)

DT = 0.02
#: Two 0.16 x 0.089 m soles side by side, 1.1 cm apart: x in [-0.05, 0.11] m, the left
#: one at y in [0.0055, 0.0945] m, the right one mirrored.
LEFT_SOLE = np.array([[0.11, 0.0945], [0.11, 0.0055], [-0.05, 0.0945], [-0.05, 0.0055]])
SOLES = np.stack([LEFT_SOLE, LEFT_SOLE * [1.0, -1.0]])
COM_HEIGHT = 0.25
OMEGA = math.sqrt(9.81 / COM_HEIGHT)  # 6.264 1/s


def balance(xi, yaw=0.0, soles=SOLES):
    """A CoM at rest at the capture point ``xi`` (x, y), 0.25 m up."""
    return BalanceObservation(np.array([xi[0], xi[1], COM_HEIGHT]), np.zeros(3), soles, yaw)


def still():
    zero = VelocityCommand(0.0, 0.0, 0.0)
    return FilteredCommand(zero, zero)


def _walk_to_the_first_double_support(params: GaitParams):
    """A scheduler walking 0.1 m/s forward, in the double support after its first swing
    (left), the right sole next to swing; its command and the time (s)."""
    sched = GaitScheduler(params)
    walk = VelocityCommand(0.1, 0.0, 0.0)
    cmd = FilteredCommand(walk, walk)
    t = 0.0
    while not (sched.current.kind == "double_support" and sched._steps_taken == 1):
        sched.step(GaitObservation(cmd), t)
        t = round(t + DT, 10)
    assert sched._next_foot == RIGHT
    return sched, cmd, t


def _through_the_double_support(sched, cmd, t, xi, measured=(True, True)):
    end = sched.current.end
    while t < end + DT:
        sched.step(GaitObservation(cmd, measured, balance(xi)), t)
        t = round(t + DT, 10)
    return end


def test_capture_point_is_the_com_plus_its_velocity_over_omega():
    xi = capture_point(np.array([0.01, 0.0, COM_HEIGHT]), np.array([0.3, -0.1, 0.0]))
    assert xi == pytest.approx([0.01 + 0.3 / OMEGA, -0.1 / OMEGA], abs=1e-12)
    assert xi == pytest.approx([0.05789, -0.01596], abs=1e-5)


def test_distance_outside_the_hull_of_both_soles():
    hull = convex_hull(SOLES.reshape(-1, 2))
    assert len(hull) == 4  # the inner corners are not on the hull
    assert outside_distance([0.15, 0.0], hull) == pytest.approx(0.04)      # ahead of the toes
    assert outside_distance([0.0, -0.12], hull) == pytest.approx(0.0255)   # right of the right sole
    assert outside_distance([0.13, 0.12], hull) == pytest.approx(math.hypot(0.02, 0.0255))
    assert outside_distance([0.03, 0.0], hull) == pytest.approx(-0.08)  # 8 cm from toes, heels


def test_the_sole_on_the_side_the_capture_point_leaves_towards_steps():
    assert assess(balance([0.0, 0.12])).foot == LEFT
    assert assess(balance([0.0, -0.12]), preferred=LEFT).foot == RIGHT
    # Straight ahead (slightly left): the sole farther from it, or the walk's next one.
    ahead = assess(balance([0.15, 0.01]))
    assert ahead.foot == RIGHT and ahead.outside == pytest.approx(0.04)
    assert assess(balance([0.15, 0.01]), preferred=LEFT).foot == LEFT


def test_lateral_is_along_the_heading():
    # Robot and soles turned 90° left: the world's -x is its left.
    turned = SOLES @ np.array([[0.0, 1.0], [-1.0, 0.0]])  # rotate each (x, y) by +90°
    verdict = assess(balance([-0.12, 0.0], yaw=math.pi / 2, soles=turned))
    assert verdict.foot == LEFT and verdict.outside == pytest.approx(0.0255)


def test_standing_a_capture_point_beyond_the_margin_starts_a_step_at_once():
    sched = GaitScheduler(GaitParams(capture_margin=0.02, closing_steps=1))
    sched.step(GaitObservation(still(), (True, True), balance([0.03, 0.0])), 1.0)
    schedule = sched.step(GaitObservation(still(), (True, True), balance([0.125, 0.0])), 1.02)
    assert sched.recovery_steps == 0 and schedule.contact[0].tolist() == [1.0, 1.0]  # 1.5 cm out
    schedule = sched.step(GaitObservation(still(), (True, True), balance([0.135, 0.01])), 1.04)
    assert sched.recovery_steps == 1
    assert schedule.contact[0].tolist() == [1.0, 0.0]  # the right sole lifts off now
    assert sched.current.recovery and sched.current.start == pytest.approx(1.04)
    # The step, a closing step of the other sole, then standing (the capture point inside).
    p = sched.params
    phases = sched.phases(1.04 + 2 * p.swing_duration + p.double_support_duration)
    assert [(ph.kind, ph.swing_foot) for ph in phases] == [
        ("swing", RIGHT), ("double_support", -1), ("swing", LEFT), ("stand", -1)]
    assert phases[2].start == pytest.approx(1.04 + p.swing_duration + p.double_support_duration)
    for t in np.arange(1.06, phases[3].start + 0.1, DT):
        schedule = sched.step(GaitObservation(still(), None, balance([0.03, 0.0])), float(t))
    assert sched.mode == "standing" and schedule.contact.min() == 1.0
    assert sched.recovery_steps == 1


def test_no_recovery_step_when_switched_off():
    sched = GaitScheduler(GaitParams(recovery_steps=False))
    schedule = sched.step(GaitObservation(still(), (True, True), balance([0.3, 0.0])), 1.0)
    assert sched.recovery_steps == 0 and schedule.contact.min() == 1.0


def test_walking_a_recovery_step_cuts_the_double_support_after_a_touchdown():
    sched, cmd, t = _walk_to_the_first_double_support(
        GaitParams(recovery_double_support=0.04))
    touchdown = sched.current.start
    # Pushed to the left: the left sole, which just landed, steps again, 40 ms after.
    sched.step(GaitObservation(cmd, None, balance([0.0, 0.13])), t)
    assert sched.recovery_steps == 1
    phases = sched.phases(t + 0.5)
    assert phases[0].end == pytest.approx(touchdown + 0.04)
    assert phases[1].kind == "swing" and phases[1].swing_foot == LEFT
    assert phases[1].start == pytest.approx(touchdown + 0.04)
    # The walk goes on, alternating from there.
    assert phases[3].kind == "swing" and phases[3].swing_foot == RIGHT


def test_no_step_with_a_sole_whose_partner_is_off_the_floor():
    # Pushed left onto the left sole, the right one lifted: the left cannot step.
    sched = GaitScheduler(GaitParams())
    sched.step(GaitObservation(still(), (True, False), balance([0.0, 0.13])), 1.0)
    assert sched.recovery_steps == 0
    sched.step(GaitObservation(still(), (True, True), balance([0.0, 0.13])), 1.02)
    assert sched.recovery_steps == 1 and sched.current.swing_foot == LEFT


def test_lift_off_swings_the_sole_the_robot_is_not_over():
    # The capture point over the right sole, 5.55 cm outside the left one: lifting the
    # right sole would tip the robot towards it, so the left sole steps again.
    sched, cmd, t = _walk_to_the_first_double_support(GaitParams(lift_off_margin=0.04))
    end = _through_the_double_support(sched, cmd, t, [0.03, -0.05])
    assert sched.current.kind == "swing" and sched.current.swing_foot == LEFT
    assert sched.current.recovery and sched.current.start == pytest.approx(end)
    assert sched.recovery_steps == 1
    # The walk alternates from there.
    phases = sched.phases(sched.current.end + 0.1)
    assert phases[2].kind == "swing" and phases[2].swing_foot == RIGHT


def test_lift_off_within_the_margin_keeps_the_alternation():
    # 3 cm outside the left sole (within 4 cm): the right sole swings as planned.
    sched, cmd, t = _walk_to_the_first_double_support(GaitParams(lift_off_margin=0.04))
    _through_the_double_support(sched, cmd, t, [0.03, -0.0245])
    assert sched.current.kind == "swing" and sched.current.swing_foot == RIGHT
    assert not sched.current.recovery and sched.recovery_steps == 0


def test_lift_off_does_not_swap_onto_a_sole_measured_off_the_floor():
    # The right sole measured unloaded: it cannot carry the robot, so no swap (the
    # double support waits for the left sole, then the right swings).
    sched, cmd, t = _walk_to_the_first_double_support(GaitParams(lift_off_margin=0.04))
    end = _through_the_double_support(sched, cmd, t, [0.03, -0.05], measured=(True, False))
    assert sched.recovery_steps == 0
    assert sched.current.kind == "swing" and sched.current.swing_foot == RIGHT
    assert sched.current.start == pytest.approx(end)


def test_lift_off_rule_is_part_of_the_recovery_steps():
    sched, cmd, t = _walk_to_the_first_double_support(GaitParams(recovery_steps=False))
    _through_the_double_support(sched, cmd, t, [0.03, -0.05])
    assert sched.current.swing_foot == RIGHT and sched.recovery_steps == 0
