"""The real-time iteration's split tick against the full tick of the same QP."""

import numpy as np
import pytest
from schedules import single_step

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.loop.latency_compensation import velocity_of_momentum
from nao_locomotion.model import LEG_JOINTS, load_robot_model
from nao_locomotion.mpc import CentroidalMPC, MpcConfig, Observation
from nao_locomotion.mpc.preparation import PER_STAGE_LIMIT
from nao_locomotion.mpc.soft_constraints import SLACK_ACTIVE

N, DT = 25, 0.02
T = 3.0
COMMAND = (0.1, 0.0, 0.0)


@pytest.fixture(scope="module")
def mpcs():
    robot = load_robot_model()
    return CentroidalMPC(MpcConfig(), robot), CentroidalMPC(MpcConfig(), robot)


@pytest.fixture
def observation(mpcs):
    q = mpcs[0].standing_configuration()
    q[2] -= 0.003
    v = np.zeros(mpcs[0].robot.nv)
    v[0] = 0.04
    return Observation(q, v)


def predicted(mpc, result, node):
    """The estimate a plan predicts at ``node``: its q and momentum (joint speeds its own)."""
    q = result.q[node]
    v = velocity_of_momentum(mpc.model, mpc.model.createData(), q, result.momentum[node],
                             result.joint_velocities[node])
    return mpc.full_observation(q, v)


def two_ticks(mpcs, observation, first, second, t_second=T + DT, prepare_at=T + DT):
    """Both MPCs solve ``first`` at T, the first (split) prepares ``prepare_at``, both solve
    ``second`` from the estimate the first plan predicts at T + DT: the state the split
    tick's references were made from, ahead."""
    out, estimate = [], None
    for mpc in mpcs:
        mpc.reset()
        plan = mpc.step(observation, T, first, COMMAND)
        assert plan.ok
        estimate = estimate or predicted(mpc, plan, 1)
        out.append(mpc.prepare(prepare_at) if mpc is mpcs[0] else 0.0)
        out.append(mpc.step(estimate, t_second, second, COMMAND))
    return out


def assert_same_plan(a, b):
    assert a.ok and b.ok, (a.status, b.status)
    np.testing.assert_allclose(a.q, b.q, atol=1e-7)
    np.testing.assert_allclose(a.momentum, b.momentum, atol=1e-5)
    np.testing.assert_allclose(a.joint_velocities, b.joint_velocities, atol=1e-5)
    np.testing.assert_allclose(a.corner_forces, b.corner_forces, atol=1e-3)


def test_a_prepared_tick_with_a_shifted_schedule_redoes_stage_0_alone(mpcs, observation):
    prep_time, split, _, full = two_ticks(
        mpcs, observation, single_step(T, N, DT, start=5, length=15),
        single_step(T + DT, N, DT, start=4, length=15))
    assert prep_time > 0.0
    assert split.extras["prepared"] and split.extras["redone_stages"] == 1
    assert not full.extras["prepared"]
    assert_same_plan(split, full)


def test_a_schedule_changed_late_in_the_horizon_redoes_the_stages_it_changes(
        mpcs, observation):
    # A swing past the horizon's end whose z-velocity the scheduler changed at node 22:
    # that stage's bound and the height reference of nodes 23 … 25, integrated from it.
    shifted = single_step(T + DT, N, DT, start=4, length=30)
    vz = shifted.swing_vz.copy()
    vz[22, 0] *= 1.2
    second = ContactSchedule(T + DT, DT, shifted.contact, vz, shifted.swing_progress)
    _, split, _, full = two_ticks(mpcs, observation, single_step(T, N, DT, start=5, length=30),
                                  second)
    assert split.extras["prepared"] and split.extras["redone_stages"] == 4  # 0, 22, 23, 24
    assert_same_plan(split, full)


def test_a_tick_at_another_time_is_solved_in_full(mpcs, observation):
    first = single_step(T, N, DT, start=5, length=15)
    _, late, _, full = two_ticks(mpcs, observation, first,
                                 single_step(T + 2 * DT, N, DT, start=3, length=15),
                                 t_second=T + 2 * DT)
    assert not late.extras["prepared"]
    assert_same_plan(late, full)


def test_a_schedule_changing_most_stages_relinearises_the_horizon(mpcs, observation):
    # The swing moved by 5 nodes against the prepared one (an early touchdown, say).
    _, moved, _, full = two_ticks(mpcs, observation, single_step(T, N, DT, start=5, length=15),
                                  single_step(T + DT, N, DT, start=9, length=15))
    assert moved.extras["prepared"] and moved.extras["redone_stages"] > PER_STAGE_LIMIT
    assert_same_plan(moved, full)


def test_a_fresh_estimate_enters_through_stage_0_and_node_0_feedback(mpcs, observation):
    """The split tick answers the new estimate at node 0 (the same as the full tick's
    there); later nodes differ from the full tick's by its references only, made from
    the state the last plan predicted."""
    first = single_step(T, N, DT, start=5, length=15)
    second = single_step(T + DT, N, DT, start=4, length=15)
    split_mpc = mpcs[0]
    moved = Observation(observation.q.copy(), observation.v.copy())
    moved.v[0] += 0.05
    results = []
    for mpc in mpcs:
        mpc.reset()
        mpc.step(observation, T, first, COMMAND)
        if mpc is split_mpc:
            mpc.prepare(T + DT)
        results.append(mpc.step(moved, T + DT, second, COMMAND))
    split, full = results
    assert split.extras["prepared"] and split.ok and full.ok
    measured = split_mpc.initial_state(moved)
    np.testing.assert_allclose(split.momentum[0], measured[:6], atol=1e-9)
    np.testing.assert_allclose(split.q[0], full.q[0], atol=1e-12)
    # 0.05 m/s more: 0.27 kg m/s of forward momentum the prepared node 0 did not have.
    assert abs(measured[0] - split_mpc.initial_state(observation)[0]) > 0.2
    gap = np.abs(split.momentum[:, 0] - full.momentum[:, 0])
    assert 1e-6 < gap.max() < 0.1, gap.max()


def test_a_prepared_tick_whose_hard_qp_fails_answers_with_the_slacked_qp(observation):
    """Elastic: only the hard QP's stages are prepared; when the estimate makes it
    infeasible (a knee at its limit, still moving outwards) the slacked QP is reduced in
    full from the prepared tick's blocks and answers with a fresh plan. Legs only: the
    default's swinging arms take up the knee's momentum, and the hard QP stays feasible
    (test_soft_constraints.py)."""
    mpc = CentroidalMPC(MpcConfig(joints=LEG_JOINTS), load_robot_model())
    assert mpc.config.soft_constraints and mpc.config.elastic
    mpc.reset()
    plan = mpc.step(observation, T, single_step(T, N, DT, start=5, length=15), COMMAND)
    estimate = predicted(mpc, plan, 1)
    knee = mpc.joint_names.index("LKneePitch")
    estimate.q[mpc.robot.q_index["LKneePitch"]] = mpc.ocp.joint_lower[knee]
    estimate.v[mpc.robot.v_index["LKneePitch"]] = -1.0
    assert mpc.prepare(T + DT) > 0.0
    result = mpc.step(estimate, T + DT, single_step(T + DT, N, DT, start=4, length=15),
                      COMMAND)
    assert result.ok and result.extras["prepared"], result.status
    assert result.slack > SLACK_ACTIVE and result.slack_rows  # the slacked QP's plan
    assert np.all(result.joint_positions >= mpc.ocp.joint_lower - 1e-6)
    assert np.all(result.joint_positions <= mpc.ocp.joint_upper + 1e-6)
