"""Low level: the torque law, hold, watchdog and refused commands."""

import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.model import MOTOR_JOINTS, load_robot_model
from nao_locomotion.sim.commands import CommandError
from nao_locomotion.sim.low_level import LowLevelController, LowLevelParams, MotorState
from nao_locomotion.sim.onboard_fallback import crouched
from nao_locomotion.sim.step_down_posture import StepDownPosture

N = len(MOTOR_JOINTS)
LEVEL = np.array([0.0, 0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def robot():
    return load_robot_model()


def controller(robot, **kw):
    return LowLevelController(robot, LowLevelParams(**kw))


def give_plan(ctl, t0, q, v=None, t_now=None):
    times = [0.0, 0.1]
    v = np.zeros(N) if v is None else v
    return ctl.accept_plan(t0, MOTOR_JOINTS, times, [q, q + 0.1 * v], [v, v], [[], []],
                           t0 if t_now is None else t_now)


def test_torque_mode_is_pd_on_the_plan_plus_feedforward(robot):
    ctl = controller(robot, torque_kp=3.0, torque_kd=0.05)
    q_plan = ctl.nominal + 0.05
    v_plan = np.full(N, 0.2)
    give_plan(ctl, 1.0, q_plan, v_plan)
    for s in ("l_sole", "r_sole"):
        ctl.accept_wrench(s, s, 1.0, [0, 0, 26.0, 0, -0.3, 0], 1.0)
    state = MotorState(q=ctl.nominal.copy(), v=np.zeros(N), base_quat_xyzw=LEVEL)
    tau = ctl.step(state, 1.05)
    sample = ctl.plan.evaluate(1.05)
    wrenches = {s: c.wrench for s, c in ctl.wrenches.items()}
    ff = ctl.ff.torques(sample.q, sample.v, sample.a, LEVEL, wrenches)
    expected = ctl.effort * (3.0 * (sample.q - state.q) + 0.05 * (sample.v - state.v)) + ff
    assert tau == pytest.approx(np.clip(expected, -ctl.effort, ctl.effort))
    assert np.all(np.abs(tau) <= ctl.effort + 1e-12)


def test_position_mode_offsets_the_target_by_feedforward_over_kp(robot):
    ctl = controller(robot, control_mode="position", servo_kp=20.0, servo_kd=0.0)
    give_plan(ctl, 0.0, ctl.nominal)
    state = MotorState(q=ctl.nominal.copy(), v=np.zeros(N), base_quat_xyzw=LEVEL)
    tau = ctl.step(state, 0.01)
    # At the planned posture the servo error is the offset, so tau = tau_ff.
    ff = ctl.ff.torques(ctl.nominal, np.zeros(N), np.zeros(N), LEVEL,
                        ctl.ff.static_wrenches(ctl.nominal, LEVEL))
    assert tau == pytest.approx(np.clip(ff, -ctl.effort, ctl.effort), abs=1e-9)


def test_watchdog_trips_the_fallback_once_and_a_plan_ends_it(robot):
    ctl = controller(robot, command_timeout=0.2, fallback="hold")
    q = ctl.nominal.copy()
    q[MOTOR_JOINTS.index("HeadYaw")] = 0.4
    give_plan(ctl, 0.0, q)
    state = MotorState(q=q, v=np.zeros(N), base_quat_xyzw=LEVEL)
    ctl.step(state, 0.15)
    assert not ctl.holding and not ctl.events
    for t in (0.25, 0.3, 0.5):
        ctl.step(state, t)
    assert ctl.holding
    assert len(ctl.events) == 1 and "watchdog" in ctl.events[0]
    assert ctl.fallback.step(state.q, 0.5)[MOTOR_JOINTS.index("HeadYaw")] == pytest.approx(0.4)
    give_plan(ctl, 0.5, q, t_now=0.5)
    assert not ctl.holding and "leaving the onboard fallback" in ctl.events[-1]


def test_stand_fallback_servos_from_the_measured_posture_to_standing(robot):
    # Tripped mid-swing (left knee bent 0.5 rad more than standing): the targets start at
    # the measured posture, reach the standing pose after the settle time with no jump,
    # and the torque there is the servo law toward standing plus the static feed-forward.
    ctl = controller(robot, command_timeout=0.2, fallback="stand", fallback_settle_time=0.4,
                     servo_kd=0.0)
    give_plan(ctl, 0.0, ctl.nominal)
    swing = ctl.nominal.copy()
    swing[MOTOR_JOINTS.index("LKneePitch")] += 0.5
    state = MotorState(q=swing, v=np.zeros(N), base_quat_xyzw=LEVEL)
    ctl.step(state, 0.25)  # trips at 0.25 s
    targets = [ctl.fallback.step(swing, t) for t in np.arange(0.25, 0.70, 0.01)]
    knee = np.array([q[MOTOR_JOINTS.index("LKneePitch")] for q in targets])
    assert knee[0] == pytest.approx(swing[MOTOR_JOINTS.index("LKneePitch")])
    assert knee[-1] == pytest.approx(ctl.nominal[MOTOR_JOINTS.index("LKneePitch")])
    # smoothstep: its steepest step is 1.5 x the mean speed (0.5 rad / 0.4 s) x 10 ms
    assert np.all(np.diff(knee) <= 1e-12)
    assert np.max(np.abs(np.diff(knee))) <= 1.5 * 0.5 / 0.4 * 0.01 + 1e-9
    assert not ctl.fallback.settled(0.64) and ctl.fallback.settled(0.65)
    tau = ctl.step(state, 0.7)
    assert any("stand posture reached" in e for e in ctl.events)
    ff = ctl.ff.torques(ctl.nominal, np.zeros(N), np.zeros(N), LEVEL,
                        ctl.ff.static_wrenches(ctl.nominal, LEVEL))
    expected = ctl.effort * 20.0 * (ctl.nominal - swing) + ff
    assert tau == pytest.approx(np.clip(expected, -ctl.effort, ctl.effort), abs=1e-9)


def test_crouch_lowers_the_torso_with_the_soles_level(robot):
    # Pinocchio forward kinematics of the crouched pose: the torso is lower over the
    # soles, which stay parallel to the torso.
    ctl = controller(robot)
    model, data = robot.model, robot.model.createData()

    def sole_in_torso(q_motor):
        q = robot.nominal_configuration()
        for name, value in zip(MOTOR_JOINTS, q_motor, strict=True):
            q[robot.q_index[name]] = value
        q[robot.q_index["RHipYawPitch"]] = q[robot.q_index["LHipYawPitch"]]
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[robot.frame_id("torso")].actInv(data.oMf[robot.frame_id("l_sole")])

    stand, crouch = sole_in_torso(ctl.nominal), sole_in_torso(crouched(ctl.nominal, 0.3))
    assert stand.translation[2] - crouch.translation[2] < -0.01  # sole 1 cm+ closer
    assert np.allclose(crouch.rotation, stand.rotation, atol=1e-9)


def test_refused_commands_leave_the_controller_unchanged(robot):
    ctl = controller(robot)
    give_plan(ctl, 1.0, ctl.nominal)
    plan = ctl.plan
    bad = ctl.nominal.copy()
    bad[3] = float("nan")
    with pytest.raises(CommandError):
        give_plan(ctl, 1.1, bad)
    with pytest.raises(CommandError, match="unknown"):
        ctl.accept_plan(1.1, ["Tail"], [0.0], [[0.0]], [[]], [[]], 1.1)
    with pytest.raises(CommandError, match="older"):
        give_plan(ctl, 0.5, ctl.nominal)
    with pytest.raises(CommandError):
        ctl.accept_wrench("l_sole", "l_sole", 1.0, [0, 0, float("inf"), 0, 0, 0], 1.0)
    assert ctl.plan is plan and not ctl.wrenches


def test_stale_wrench_commands_fall_back_to_the_static_split(robot):
    ctl = controller(robot, command_timeout=0.2)
    for s in ("l_sole", "r_sole"):
        ctl.accept_wrench(s, s, 0.0, [0, 0, 60.0, 0, 0, 0], 0.0)
    assert ctl._fresh_wrenches(0.1) is not None
    assert ctl._fresh_wrenches(0.3) is None


def test_step_down_puts_the_swing_sole_down_where_it_is_under_a_level_torso(robot):
    # Mid-swing: left knee bent 0.5 rad more, hip and ankle pitch half each (sole lifted
    # and level), torso tilted 0.05 rad. Checked with pinocchio forward kinematics of
    # the posture it returns: soles flat at one height, each where it was horizontally
    # relative to the other, the torso level over their midpoint at standing height.
    ctl = controller(robot)
    posture = StepDownPosture(robot, ctl.nominal, centering=1.0)
    swing = crouched(ctl.nominal, 0.0)
    for name, delta in (("LKneePitch", 0.5), ("LHipPitch", -0.25), ("LAnklePitch", -0.25),
                        ("RHipRoll", 0.03), ("LHipRoll", 0.03)):
        swing[MOTOR_JOINTS.index(name)] += delta
    tilt = pin.Quaternion(pin.utils.rpyToMatrix(0.05, 0.0, 0.0)).coeffs()
    before = soles_in_torso(robot, swing, tilt)
    assert before[0].translation[2] - before[1].translation[2] > 0.02  # left sole up
    after = soles_in_torso(robot, posture(swing, tilt), np.array([0.0, 0.0, 0.0, 1.0]))
    nominal = soles_in_torso(robot, ctl.nominal, np.array([0.0, 0.0, 0.0, 1.0]))
    for sole in after:
        assert np.allclose(sole.rotation, np.eye(3), atol=2e-3)
        assert sole.translation[2] == pytest.approx(nominal[0].translation[2], abs=1e-3)
    apart_before = before[0].translation[:2] - before[1].translation[:2]
    apart_after = after[0].translation[:2] - after[1].translation[:2]
    assert apart_after == pytest.approx(apart_before, abs=2e-3)
    middle = 0.5 * (after[0].translation[:2] + after[1].translation[:2])
    assert middle == pytest.approx(np.zeros(2), abs=2e-3)
    # centering 0 (the default): the torso stays where it is over the soles.
    stays = soles_in_torso(robot, StepDownPosture(robot, ctl.nominal)(swing, tilt),
                           np.array([0.0, 0.0, 0.0, 1.0]))
    for sole, was in zip(stays, before, strict=True):
        assert sole.translation[:2] == pytest.approx(was.translation[:2], abs=2e-3)


def soles_in_torso(robot, q_motor, quat_xyzw):
    """Sole placements (world-aligned axes at the torso) by pinocchio forward kinematics."""
    model, data = robot.model, robot.model.createData()
    q = pin.neutral(model)
    q[3:7] = quat_xyzw
    for name, value in robot.expand_motor(dict(zip(MOTOR_JOINTS, q_motor, strict=True))).items():
        q[robot.q_index[name]] = value
    pin.framesForwardKinematics(model, data, q)
    return [data.oMf[robot.frame_id(s)].copy() for s in ("l_sole", "r_sole")]
