"""Ticks from states that break the seed's constraints answer with a fresh plan and slacks.

The references are independent of the OCP's CasADi model: pinocchio's centroidal map and
frame velocities (the planned sole velocity at node 0), the URDF limits, and the seed's
hard QP (``soft_constraints=False``) on the same ticks.
"""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from schedules import single_step

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.model import LEG_JOINTS, SOLE_FRAMES
from nao_locomotion.mpc import CentroidalMPC, MpcConfig, Observation
from nao_locomotion.mpc.soft_constraints import SLACK_ACTIVE

N, DT = 25, 0.02


@pytest.fixture(scope="module")
def soft():
    # Legs only: in double support their 12 joint speeds at node 0 are pinned by the
    # measured momentum and the 12 stance sole rows, so a measured state can make the hard
    # QP infeasible; the default's swinging arms take up a knee's momentum instead.
    return CentroidalMPC(MpcConfig(horizon_nodes=N, horizon_dt=DT, soft_constraints=True,
                                   joints=LEG_JOINTS))


@pytest.fixture(scope="module")
def hard(soft):
    return CentroidalMPC(replace(soft.config, soft_constraints=False), soft.robot)


def tick(mpc, q, v, schedule, **kw):
    mpc.reset()
    return mpc.step(Observation(q, v), 0.0, schedule, **kw)


def planned_sole_twists(mpc, result):
    """(2, 6) sole velocities [linear; angular] (world axes) of the plan's node 0, by
    pinocchio: base velocity from h = A(q) v with the planned joint velocities."""
    model, data = mpc.model, mpc.data
    q, h, vj = result.q[0], result.momentum[0], result.joint_velocities[0]
    A = pin.computeCentroidalMap(model, data, q)
    vb = np.linalg.solve(A[:, :6], h - A[:, 6:] @ vj)
    v = np.r_[vb, vj]
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    return np.array([pin.getFrameVelocity(model, data, model.getFrameId(s),
                                          pin.LOCAL_WORLD_ALIGNED).vector for s in SOLE_FRAMES])


def sliding(mpc, speed=0.05):
    """The standing pose with the whole robot, soles included, moving sideways (m/s)."""
    v = np.zeros(mpc.robot.nv)
    v[1] = speed  # base linear velocity (base frame), joints still: the soles slide too
    return mpc.standing_configuration(), v


def test_sliding_stance_soles_get_a_fresh_plan_with_the_slack_reported(soft):
    # Joint speeds limited to 10 %: the joints cannot stop a 5 cm/s slide in one node
    # within their limits, as on the walking ticks that failed. The slacked QP on every tick
    # (elastic = false): in double support the seed's QP drops node 0's joint speed limits
    # and answers too. A stance sole's stillness weighs more than joint speed
    # (slack_stance_velocity > slack_joint_velocity): the plan holds both soles still and
    # the joint speed limits give way.
    slow = CentroidalMPC(replace(soft.config, joint_velocity_fraction=0.1, elastic=False),
                         soft.robot, compile=False)  # (a new OCP: not compiled for one tick)
    q, v = sliding(slow)
    result = tick(slow, q, v, ContactSchedule.standing(0.0, DT, N))
    assert result.ok and result.status == "ok" and result.cause == ""
    assert result.t0 == 0.0
    assert SLACK_ACTIVE < result.slack < slow.config.slack_limit
    assert result.slack_rows and all(" joint_velocity " in r for r in result.slack_rows)
    # The soles stay still at node 0 (pinocchio), and the slack is the largest excess of a
    # planned joint speed over its limit.
    twists = planned_sole_twists(slow, result)
    assert np.abs(twists).max() < 1e-6
    excess = np.abs(result.joint_velocities[0]) - slow.ocp.joint_velocity
    np.testing.assert_allclose(excess.max(), result.slack, rtol=1e-3)
    # The same state with the stance weight below the joint speed's: the soles slide.
    cheap = CentroidalMPC(replace(slow.config, slack_stance_velocity=1e3), soft.robot,
                          compile=False)
    sliding_plan = tick(cheap, q, v, ContactSchedule.standing(0.0, DT, N))
    assert sliding_plan.ok and all(" stance_velocity " in r for r in sliding_plan.slack_rows)
    np.testing.assert_allclose(np.abs(planned_sole_twists(cheap, sliding_plan)).max(),
                               sliding_plan.slack, rtol=0.05)


@pytest.mark.parametrize("elastic", [True, False])
def test_joint_at_its_limit_gets_a_fresh_plan_within_the_limits(soft, slacked, hard, elastic):
    soft = soft if elastic else slacked
    j = soft.joint_names.index("LKneePitch")
    q, v = soft.standing_configuration(), np.zeros(soft.robot.nv)
    lower = soft.ocp.joint_lower[j]
    schedule = ContactSchedule.standing(0.0, DT, N)
    for beyond in (0.0, 0.02):  # at the limit, and past it as an encoder may read
        q[soft.robot.q_index["LKneePitch"]] = lower - beyond
        v[soft.robot.v_index["LKneePitch"]] = -1.0  # still moving outwards
        seed = tick(hard, q, v, schedule)
        assert not seed.ok and seed.cause.startswith("infeasible_")
        # The rows the failed QP ends on are named: the knee's limit at node 1.
        assert "k1 joint_position LKneePitch: 0" in seed.active_rows + seed.violated_rows
        result = tick(soft, q, v, schedule)
        assert result.ok and result.status == "ok", result.status
        assert result.projection == pytest.approx(beyond, abs=1e-12)
        assert result.slack > SLACK_ACTIVE and result.slack_rows
        joints = result.joint_positions
        assert np.all(joints >= soft.ocp.joint_lower - 1e-6)
        assert np.all(joints <= soft.ocp.joint_upper + 1e-6)


@pytest.fixture(scope="module")
def slacked(soft):
    """The slacked QP on every tick (not only where the seed's QP fails)."""
    return CentroidalMPC(replace(soft.config, elastic=False), soft.robot)


@pytest.mark.parametrize("case", ["standing", "stepping", "sliding"])
def test_exact_constraints_hold_on_feasible_states(slacked, hard, case):
    soft = slacked
    q, v = sliding(soft) if case == "sliding" else (soft.standing_configuration(),
                                                     np.zeros(soft.robot.nv))
    schedule = (single_step(0.0, N, DT) if case == "stepping"
                else ContactSchedule.standing(0.0, DT, N))
    exact = tick(hard, q, v, schedule, sqp_iterations=20)
    relaxed = tick(soft, q, v, schedule, sqp_iterations=20)
    assert exact.ok and relaxed.ok
    assert relaxed.slack < SLACK_ACTIVE and relaxed.slack_rows == ()
    assert relaxed.constraint_violation < 1e-7
    np.testing.assert_allclose(relaxed.q, exact.q, atol=1e-5)  # (QP tolerance 1e-6)
    np.testing.assert_allclose(relaxed.corner_forces, exact.corner_forces, atol=1e-2)  # of ≈ 6 N
    twists = planned_sole_twists(soft, relaxed)
    assert np.abs(twists).max() < 1e-6  # node 0: both soles in stance, still


def test_non_finite_observation_is_reported_as_such(soft):
    q, v = soft.standing_configuration(), np.zeros(soft.robot.nv)
    v[3] = np.nan
    result = tick(soft, q, v, ContactSchedule.standing(0.0, DT, N))
    assert not result.ok and result.cause == "non_finite_data"
