"""MpcTick: the MPC's control tick and its safety branches, on the real MPC.

References: the balanced standing pose the MPC regulates to, the robot's weight from
pinocchio, the plan of an explicit standing schedule, and the measured joint angles.
"""

import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.loop.mpc_tick import LATENCY_RESOLUTION, MpcTick, MpcTickParams, tilt
from nao_locomotion.loop.tick_io import BaseEstimate, JointSample, Level, TickInputs
from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.mpc import CentroidalMPC

pytestmark = pytest.mark.timeout(120)
T = 1.0


@pytest.fixture(scope="module")
def mpc():
    return CentroidalMPC()


@pytest.fixture
def tick(mpc):
    return MpcTick(mpc)


def _standing(mpc):
    q = mpc.standing_configuration()
    return {n: float(q[mpc.robot.q_index[n]]) for n in MOTOR_JOINTS}


def _quat_about_x(angle):
    return np.array([np.sin(angle / 2), 0.0, 0.0, np.cos(angle / 2)])


def _stepping(t, mpc, foot=0):
    """Both soles down except ``foot`` in swing over nodes 3..15 (progress 0..1)."""
    n, dt = mpc.config.horizon_nodes, mpc.config.horizon_dt
    contact = np.ones((n + 1, 2))
    progress = np.zeros((n + 1, 2))
    contact[3:16, foot] = 0.0
    progress[3:16, foot] = np.linspace(0.0, 1.0, 13)
    return ContactSchedule(t, dt, contact, np.zeros((n + 1, 2)), progress)


def _inputs(mpc, t=T, *, estimate_stamp=None, wall_age=None, joint_stamp=None,
            orientation=None, joints=None, schedule="stepping", velocity=None):
    q = mpc.standing_configuration()
    est = BaseEstimate(t if estimate_stamp is None else estimate_stamp, q[:3].copy(),
                       q[3:7].copy() if orientation is None else orientation,
                       np.zeros(3), np.zeros(3))
    angles = joints or _standing(mpc)
    speeds = {n: 0.0 for n in MOTOR_JOINTS}
    if velocity is not None:
        speeds["LKneePitch"] = velocity
    sample = JointSample(t if joint_stamp is None else joint_stamp, angles, speeds)
    if schedule == "stepping":
        schedule = _stepping(t, mpc)
    return TickInputs(est, sample, schedule, (0.0, 0.0, 0.0), t, wall_age)


def test_fresh_inputs_give_a_solved_plan_at_the_tick(tick, mpc):
    out = tick.step(_inputs(mpc), T)
    assert out.level == Level.OK and out.result.ok
    assert out.t == out.state_time == out.result.t0 == T
    command = out.command()
    assert command.positions.shape == (mpc.config.horizon_nodes + 1, len(command.names))
    assert tick.stats["ticks"] == 1 and tick.stats["failures"] == 0


def _assert_standing_pose(out, tick, mpc):
    assert out.result is None and out.level == Level.WARN
    command = out.command()
    standing = _standing(mpc)
    np.testing.assert_allclose(command.positions[0],
                               [standing[n] for n in command.names])
    np.testing.assert_array_equal(command.velocities, 0.0)
    weight = pin.computeTotalMass(mpc.robot.model) * 9.81
    assert command.sole_wrenches[:, 2] == pytest.approx([weight / 2, weight / 2])
    assert mpc.plan is None, "the MPC must forget its plan"


def test_stale_estimate_commands_nothing_and_forgets_the_plan(tick, mpc):
    # Silence leaves the robot's onboard fallback to finish the step; a standing pose sent
    # mid-swing would not.
    tick.step(_inputs(mpc), T)
    assert mpc.plan is not None
    later = T + 0.15
    stale = _inputs(mpc, later, estimate_stamp=T, wall_age=0.15)
    assert tick.estimate_stale(stale, later)
    out = tick.step(stale, later)
    assert out.command() is None and out.result is None
    assert out.reason == "no command: stale estimate (the robot's fallback acts)"
    assert out.level == Level.WARN and out.state_time == T
    assert mpc.plan is None, "the MPC must forget its plan"
    assert tick.stats["no_command"] == 1 and tick.stats["safe_stance"] == 0
    fresh = tick.step(_inputs(mpc, later + 0.02), later + 0.02)
    assert fresh.result is not None and fresh.result.ok, "fresh inputs plan again"


def test_estimate_old_in_sim_time_but_fresh_on_the_wall_is_not_stale(tick, mpc):
    # Lockstep: sim time jumps on the simulator's timeout while the wall clock says the
    # estimate just arrived.
    later = T + 0.15
    inputs = _inputs(mpc, later, estimate_stamp=T, wall_age=0.01)
    assert not tick.estimate_stale(inputs, later)
    assert tick.estimate_stale(_inputs(mpc, later, estimate_stamp=T), later)


def test_stale_joint_states_command_nothing(tick, mpc):
    tick.step(_inputs(mpc), T)
    out = tick.step(_inputs(mpc, T + 0.02, joint_stamp=T - 0.04), T + 0.02)
    assert out.command() is None
    assert out.reason == "no command: stale joint states (the robot's fallback acts)"
    assert out.state_time == T + 0.02
    assert mpc.plan is None and tick.stats["no_command"] == 1


def test_no_schedule_or_an_old_one_solves_the_standing_schedule(tick, mpc):
    standing = ContactSchedule.standing(T, mpc.config.horizon_dt, mpc.config.horizon_nodes)
    reference = tick.step(_inputs(mpc, schedule=standing), T).result
    for schedule in (None, _stepping(T - 0.15, mpc)):
        tick.reset()
        out = tick.step(_inputs(mpc, schedule=schedule), T)
        assert out.result.ok
        assert out.notes == ("no recent contact schedule: standing",)
        np.testing.assert_allclose(out.result.q, reference.q, atol=1e-9)
        np.testing.assert_allclose(out.result.sole_wrenches, reference.sole_wrenches,
                                   atol=1e-6)
    stepped = tick.step(_inputs(mpc, T + 0.02), T + 0.02).result
    assert np.all(stepped.sole_wrenches[3:15, 0, 2] == 0.0), "the left sole swings"


def test_tilt_beyond_the_limit_holds_the_measured_posture_with_zero_forces(tick, mpc):
    tick.step(_inputs(mpc), T)
    measured = {n: 0.1 * (i % 3) for i, n in enumerate(MOTOR_JOINTS)}
    tilted = _quat_about_x(1.0)
    assert tilt(tilted) == pytest.approx(1.0)
    out = tick.step(_inputs(mpc, T + 0.02, orientation=tilted, joints=measured), T + 0.02)
    assert tick.fallen and out.level == Level.ERROR and out.result is None
    command = out.command()
    np.testing.assert_allclose(command.positions[0], [measured[n] for n in command.names])
    np.testing.assert_array_equal(command.sole_wrenches, 0.0)
    assert mpc.plan is None
    # Within the limit it plans again.
    out = tick.step(_inputs(mpc, T + 0.04, orientation=_quat_about_x(0.5)), T + 0.04)
    assert not tick.fallen and out.result is not None


def test_solver_failure_on_a_non_finite_state_shifts_the_previous_plan(tick, mpc):
    good = tick.step(_inputs(mpc), T).result
    out = tick.step(_inputs(mpc, T + 0.02, velocity=np.nan), T + 0.02)
    assert out.level == Level.WARN and not out.result.ok
    assert "bad input" in out.reason
    np.testing.assert_allclose(out.result.q[:-1], good.q[1:])
    assert tick.stats == {"ticks": 2, "failures": 1, "overruns": tick.stats["overruns"],
                          "safe_stance": 0, "no_command": 0, "late_ticks": 0,
                          "preparations_skipped": 0,
                          "failures_non_finite_data": 1}
    assert tick.step(_inputs(mpc, T + 0.04), T + 0.04).result.ok


@pytest.mark.parametrize("split", [True, False])
def test_the_next_tick_is_prepared_after_a_plan_when_the_tick_splits(mpc, split):
    tick = MpcTick(mpc, MpcTickParams(real_time_iteration=split))
    assert tick.prepare_next() == 0.0, "nothing to prepare before a plan"
    assert tick.step(_inputs(mpc), T).result.ok
    assert (tick.prepare_next() > 0.0) is split
    out = tick.step(_inputs(mpc, T + 0.02), T + 0.02)
    assert out.result.ok and out.result.extras["prepared"] is split
    # A tick without a command forgets the plan: nothing prepared from it.
    tick.prepare_next()
    assert tick.step(_inputs(mpc, T + 0.04, joint_stamp=T - 1.0), T + 0.04).result is None
    assert tick.prepare_next() == 0.0
    assert not tick.step(_inputs(mpc, T + 0.06), T + 0.06).result.extras["prepared"]


def test_a_preparation_is_skipped_when_it_would_hold_the_next_estimate_back_too_long(mpc):
    tick = MpcTick(mpc)
    first = tick.step(_inputs(mpc), T).result
    assert tick.preparation.whole_tick == first.solve_time, "the whole tick is measured"
    took = tick.prepare_next(time_left=1.0)
    assert took > 0.0 and tick.preparation.preparation == took
    second = tick.step(_inputs(mpc, T + 0.02), T + 0.02).result
    assert second.extras["prepared"]
    assert tick.preparation.prepared_feedback == second.solve_time
    # Set the estimates: a whole tick 5 ms longer than a prepared one.
    tick.preparation.whole_tick = tick.preparation.prepared_feedback + 0.005
    # Overrunning by 6 ms loses more than it saves: skipped, the next tick solved whole.
    assert tick.prepare_next(time_left=took - 0.006) == 0.0
    assert tick.stats["preparations_skipped"] == 1
    assert not tick.step(_inputs(mpc, T + 0.04), T + 0.04).result.extras["prepared"]
    # Overrunning by 4 ms saves 1 ms: prepared.
    tick.preparation.whole_tick = tick.preparation.prepared_feedback + 0.005
    assert tick.prepare_next(time_left=tick.preparation.preparation - 0.004) > 0.0
    assert tick.step(_inputs(mpc, T + 0.06), T + 0.06).result.extras["prepared"]


def test_late_plans_are_counted_and_the_measured_latency_is_compensated(mpc):
    tick = MpcTick(mpc, MpcTickParams(compensate_latency=True))
    assert tick.step(_inputs(mpc), T).result.t0 == T, "nothing measured yet"
    assert not tick.record_latency(0.012)
    assert tick.record_latency(0.035)
    assert tick.stats["late_ticks"] == 1
    for _ in range(2):
        tick.record_latency(0.012)
    # Upper quartile of 12, 35, 12, 12 ms (17.75), rounded up to the 2 ms resolution.
    quartile = np.quantile([0.012, 0.035, 0.012, 0.012], 0.75)
    assert tick.latency.value == pytest.approx(
        np.ceil(quartile / LATENCY_RESOLUTION) * LATENCY_RESOLUTION)
    assert tick.latency.value == pytest.approx(0.018)
    out = tick.step(_inputs(mpc, T + 0.02), T + 0.02)
    assert out.state_time == T + 0.02
    assert out.result.t0 == pytest.approx(T + 0.02 + tick.latency.value)
