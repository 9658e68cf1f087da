"""Solutions of the OCP: standing, stepping, RTI convergence, noisy states, bad input."""

import numpy as np
import pinocchio as pin
import pytest
from schedules import single_step

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.model import SOLE_FRAMES, load_robot_model
from nao_locomotion.mpc import CentroidalMPC, MpcConfig, Observation

N, DT = 25, 0.02


@pytest.fixture(scope="module")
def mpc():
    return CentroidalMPC(MpcConfig(horizon_nodes=N, horizon_dt=DT), load_robot_model())


def even_stance(mpc):
    """The MPC's balanced standing pose (CoM above the corner centroid), at rest."""
    return mpc.standing_configuration(), np.zeros(mpc.robot.nv)


def sole_height(mpc, q, frame):
    """z (m, world) of a sole frame's origin at a reduced configuration, by pinocchio."""
    pin.framesForwardKinematics(mpc.model, mpc.data, q)
    return float(mpc.data.oMf[mpc.model.getFrameId(frame)].translation[2])


def sole_normal(mpc, q, frame):
    """(3,) z axis (world) of a sole frame at a reduced configuration, by pinocchio."""
    pin.framesForwardKinematics(mpc.model, mpc.data, q)
    return mpc.data.oMf[mpc.model.getFrameId(frame)].rotation[:, 2].copy()


def sole_twists(mpc, result):
    """(N, 2, 6) sole velocities [linear; angular] (world axes) of the plan."""
    import casadi as ca

    kin = mpc.ocp.kin
    jac = ca.Function("j", [kin.q], [ca.vertcat(*[kin.frame_jacobian(s)
                                                  for s in ("l_sole", "r_sole")])])
    out = np.zeros((N, 2, 6))
    for k in range(N):
        x = np.r_[result.momentum[k], result.q[k]]
        u = np.r_[result.joint_velocities[k], result.corner_forces[k].ravel()]
        v = np.asarray(ca.Function("v", [], [mpc.ocp.applied_velocity(ca.DM(x), ca.DM(u))])()
                       ["o0"]).ravel()
        out[k] = (np.asarray(jac(result.q[k])) @ v).reshape(2, 6)
    return out


def test_standing_carries_weight_evenly_on_eight_corners(mpc):
    mpc.reset()
    q, v = even_stance(mpc)
    result = mpc.step(Observation(q, v), 0.0, ContactSchedule.standing(0.0, DT, N),
                      sqp_iterations=20)
    assert result.ok, result.status
    weight = mpc.ocp.mass * 9.81
    np.testing.assert_allclose(result.corner_forces[:, :, 2], weight / 8, rtol=1e-4)
    assert np.abs(result.corner_forces[:, :, :2]).max() < 1e-3
    # The sole wrenches are the resultant: each sole carries half the weight.
    np.testing.assert_allclose(result.sole_wrenches[:, :, 2], weight / 2, rtol=1e-4)
    assert result.constraint_violation < 1e-8


def test_stepping_keeps_stance_still_lifts_swing_and_respects_friction(mpc):
    mpc.reset()
    q, v = even_stance(mpc)
    schedule = single_step(0.0, N, DT)
    result = mpc.step(Observation(q, v), 0.0, schedule, sqp_iterations=25)
    assert result.ok, result.status
    assert result.constraint_violation < 1e-8
    twists = sole_twists(mpc, result)
    contact = schedule.contact[:N]
    stance = twists[contact > 0.5]
    assert np.abs(stance).max() < 1e-6
    swing = twists[:, 0][contact[:, 0] < 0.5]
    # Flat-foot rows: ω_xy = K_t n × e_z of the sole normal n (pinocchio), ≈ 0 here (flat).
    normals = np.array([sole_normal(mpc, qk, SOLE_FRAMES[0]) for qk in result.q[:N]])
    tilt_rate = mpc.config.swing_tilt_gain * np.c_[normals[:, 1], -normals[:, 0]]
    np.testing.assert_allclose(swing[:, 3:5], tilt_rate[contact[:, 0] < 0.5], atol=1e-6)
    assert np.abs(swing[:, 3:5]).max() < 1e-3
    # v_z follows the Bezier reference up to the height feedback (< 1 mm off the profile).
    gain = mpc.config.swing_z_gain
    z = np.array([sole_height(mpc, qk, SOLE_FRAMES[0]) for qk in result.q])
    zref = mpc.plan[2][:, 4]
    swing_nodes = np.flatnonzero(contact[:, 0] < 0.5)
    np.testing.assert_allclose(
        swing[:, 2], schedule.swing_vz[swing_nodes, 0] - gain * (z - zref)[swing_nodes],
        atol=1e-6)
    assert np.abs(z - zref)[swing_nodes].max() < 1e-3
    assert z.max() == pytest.approx(0.02, abs=2e-3)
    forces = result.corner_forces
    mu = mpc.config.friction
    assert np.all(forces[:, :, 2] >= -1e-8)
    assert np.all(np.linalg.norm(forces[:, :, :2], axis=2) <= mu * forces[:, :, 2] + 1e-8)
    left_swing = contact[:, 0] < 0.5
    assert np.abs(forces[left_swing][:, :4]).max() < 1e-8
    assert np.abs(result.sole_wrenches[left_swing][:, 0]).max() < 1e-8


def test_real_time_iteration_converges_to_the_converged_solution(mpc):
    q, v = even_stance(mpc)
    q[2] -= 0.005
    schedule = single_step(0.0, N, DT)
    mpc.reset()
    converged = mpc.step(Observation(q, v), 0.0, schedule, sqp_iterations=30)
    mpc.reset()
    errors = []
    for _ in range(8):
        rti = mpc.step(Observation(q, v), 0.0, schedule)
        assert rti.ok
        errors.append(np.abs(rti.q - converged.q).max())
    assert errors[-1] < 1e-6
    assert errors[-1] < 1e-3 * errors[0]


def test_feasible_from_noisy_measured_states_in_double_support(mpc):
    rng = np.random.default_rng(11)
    q0, _ = even_stance(mpc)
    mpc.reset()
    for tick in range(10):
        q = q0.copy()
        q[7:] += rng.normal(scale=0.01, size=q.size - 7)
        q[:3] += rng.normal(scale=0.002, size=3)
        v = np.r_[rng.normal(scale=0.05, size=3), rng.normal(scale=0.2, size=3),
                  rng.normal(scale=0.3, size=q.size - 7)]
        t = tick * DT
        result = mpc.step(Observation(q, v), t, ContactSchedule.standing(t, DT, N))
        assert result.ok, result.status
        assert np.all(np.isfinite(result.q))


def test_bad_input_returns_flagged_shifted_plan(mpc):
    q, v = even_stance(mpc)
    mpc.reset()
    good = mpc.step(Observation(q, v), 0.0, ContactSchedule.standing(0.0, DT, N))
    assert good.ok
    bad_q = q.copy()
    bad_q[8] = np.nan
    failed = mpc.step(Observation(bad_q, v), DT, ContactSchedule.standing(DT, DT, N))
    assert not failed.ok and "bad input" in failed.status
    np.testing.assert_allclose(failed.q[:-1], good.q[1:])
    wrong = mpc.step(Observation(q, v), DT, ContactSchedule.standing(DT, DT, N + 3))
    assert not wrong.ok
    nan_cmd = mpc.step(Observation(q, v), DT, ContactSchedule.standing(DT, DT, N),
                       command=(np.inf, 0.0, 0.0))
    assert not nan_cmd.ok
