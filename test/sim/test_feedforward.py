"""The whole-body feed-forward against MuJoCo's own dynamics of the same robot."""

import mujoco
import numpy as np
import pytest

from nao_locomotion.model import MOTOR_JOINTS, SOLE_FRAMES, load_robot_model
from nao_locomotion.sim.feedforward import WholeBodyFeedforward
from nao_locomotion.sim.mujoco_model import ModelOptions, NaoMjModel


@pytest.fixture(scope="module")
def ff():
    return WholeBodyFeedforward(load_robot_model())


@pytest.fixture(scope="module")
def mj():
    # MuJoCo adds armature to its mass matrix; pinocchio's URDF model has none.
    return NaoMjModel(ModelOptions(armature_scale=0.0, joint_damping=0.0))


def mujoco_reference(mj, q_motor, v_motor, a_motor, quat_xyzw, wrenches):
    """tau from MuJoCo: M, bias, site Jacobians; base acceleration from the base rows."""
    m = mj.model
    d = mujoco.MjData(m)
    joints = dict(zip(MOTOR_JOINTS, q_motor, strict=True))
    d.qpos[:] = mj.qpos([0, 0, 0.5], quat_xyzw, joints)
    for name, value in zip(MOTOR_JOINTS, v_motor, strict=True):
        d.qvel[mj.dof_adr[name]] = value
    d.qvel[mj.dof_adr["RHipYawPitch"]] = d.qvel[mj.dof_adr["LHipYawPitch"]]
    a = np.zeros(m.nv)
    for name, value in zip(MOTOR_JOINTS, a_motor, strict=True):
        a[mj.dof_adr[name]] = value
    a[mj.dof_adr["RHipYawPitch"]] = a[mj.dof_adr["LHipYawPitch"]]
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    f_gen = np.zeros(m.nv)
    for sole, w in wrenches.items():
        site = mj.site_id[sole]
        jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        mujoco.mj_jacSite(m, d, jp, jr, site)
        rot = d.site_xmat[site].reshape(3, 3)
        f_gen += jp.T @ (rot @ w[:3]) + jr.T @ (rot @ w[3:])
    rhs = f_gen[:6] - d.qfrc_bias[:6] - M[:6, 6:] @ a[6:]
    a[:6] = np.linalg.solve(M[:6, :6], rhs)
    tau = M @ a + d.qfrc_bias - f_gen
    out = np.array([tau[mj.dof_adr[n]] for n in MOTOR_JOINTS])
    out[MOTOR_JOINTS.index("LHipYawPitch")] += tau[mj.dof_adr["RHipYawPitch"]]
    return out


def test_static_standing_torques_match_mujoco(ff, mj):
    q = ff.robot.nominal_configuration()
    q_motor = np.array([q[ff.robot.q_index[n]] for n in MOTOR_JOINTS])
    quat = q[3:7]
    wrenches = ff.static_wrenches(q_motor, quat)
    zero = np.zeros(len(MOTOR_JOINTS))
    tau = ff.torques(q_motor, zero, zero, quat, wrenches)
    ref = mujoco_reference(mj, q_motor, zero, zero, quat, wrenches)
    assert tau == pytest.approx(ref, abs=1e-9)
    # Standing NAO loads knees and ankles: the feed-forward is not trivially zero.
    assert np.abs(tau).max() > 0.2


def test_moving_tilted_robot_with_wrenches_matches_mujoco(ff, mj):
    rng = np.random.default_rng(7)
    q_motor = rng.uniform(-0.3, 0.3, 25)
    v_motor = rng.uniform(-1, 1, 25)
    a_motor = rng.uniform(-5, 5, 25)
    quat = np.array([0.05, -0.08, 0.3, 1.0])
    quat /= np.linalg.norm(quat)
    lift = np.array([0, 0, 25.0, 0, 0, 0])
    wrenches = {s: rng.uniform(-3, 3, 6) + lift for s in SOLE_FRAMES}
    tau = ff.torques(q_motor, v_motor, a_motor, quat, wrenches)
    # The feed-forward takes the base twist as zero; so does the reference.
    ref = mujoco_reference(mj, q_motor, v_motor, a_motor, quat, wrenches)
    assert tau == pytest.approx(ref, abs=1e-8)


def test_static_wrenches_carry_the_weight_under_the_com(ff):
    import pinocchio as pin

    q = ff.robot.nominal_configuration()
    q_motor = np.array([q[ff.robot.q_index[n]] for n in MOTOR_JOINTS])
    w = ff.static_wrenches(q_motor, q[3:7])
    weight = ff.robot.mass * 9.81
    total = sum(x[2] for x in w.values())
    assert total == pytest.approx(weight, rel=1e-3)
    # Moments about the world origin of the sole forces = weight at the CoM.
    data = ff.robot.model.createData()
    com = pin.centerOfMass(ff.robot.model, data, ff.configuration(q_motor, q[3:7]))
    pin.framesForwardKinematics(ff.robot.model, data, ff.configuration(q_motor, q[3:7]))
    moment = np.zeros(3)
    for sole, wrench in w.items():
        placement = data.oMf[ff.robot.frame_id(sole)]
        force = placement.rotation @ wrench[:3]
        moment += placement.rotation @ wrench[3:] + np.cross(placement.translation, force)
    assert moment[:2] == pytest.approx(np.cross(com, [0, 0, weight])[:2], abs=1e-9)
