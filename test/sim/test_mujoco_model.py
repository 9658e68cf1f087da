"""The MuJoCo model against the URDF as pinocchio reads it."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.model import (
    CORNER_FRAMES,
    FSR_FRAMES,
    IMU_FRAME,
    MOTOR_JOINTS,
    NOMINAL_JOINT_ANGLES,
    SOLE_FRAMES,
    joint_limits,
    load_robot_model,
)
from nao_locomotion.sim.mujoco_model import ModelOptions, NaoMjModel, joint_armature


@pytest.fixture(scope="module")
def robot():
    return load_robot_model()


@pytest.fixture(scope="module")
def mj():
    return NaoMjModel()


def test_actuators_are_the_25_motors_with_urdf_torque_limits(mj, robot):
    m = mj.model
    assert m.nu == 25
    assert [m.actuator(i).name for i in range(m.nu)] == list(MOTOR_JOINTS)
    limits = joint_limits(robot)
    for name in MOTOR_JOINTS:
        effort = limits.effort[robot.joint_names.index(name)]
        assert m.actuator_ctrlrange[mj.actuator_id[name]] == pytest.approx([-effort, effort])


def test_mass_and_inertia_equal_pinocchio(mj, robot):
    assert mj.mass == pytest.approx(robot.mass, rel=1e-9)
    q = robot.nominal_configuration()
    data = mujoco.MjData(mj.model)
    mj.set_configuration(data, q[:3], q[3:7], NOMINAL_JOINT_ANGLES)
    mujoco.mj_comPos(mj.model, data)
    com_pin = pin.centerOfMass(robot.model, robot.model.createData(), q)
    assert data.subtree_com[mj.torso_body] == pytest.approx(com_pin, abs=1e-9)


def test_frames_kept_as_sites_where_pinocchio_puts_them(mj, robot):
    q = robot.nominal_configuration()
    q[7:] += np.random.default_rng(3).uniform(-0.3, 0.3, robot.nv - 6)
    joints = {n: q[robot.q_index[n]] for n in robot.joint_names}
    data = mujoco.MjData(mj.model)
    mj.set_configuration(data, q[:3], q[3:7], joints)
    pdata = robot.model.createData()
    pin.framesForwardKinematics(robot.model, pdata, q)
    names = [IMU_FRAME, *SOLE_FRAMES, *(f for s in SOLE_FRAMES for f in CORNER_FRAMES[s]),
             *(f for s in SOLE_FRAMES for f in FSR_FRAMES[s])]
    for name in names:
        oMf = pdata.oMf[robot.frame_id(name)]
        site = mj.site_id[name]
        assert data.site_xpos[site] == pytest.approx(oMf.translation, abs=1e-9), name
        assert data.site_xmat[site].reshape(3, 3) == pytest.approx(oMf.rotation, abs=1e-9)


def test_one_hip_yaw_pitch_motor_drives_both_joints(mj):
    model = NaoMjModel(ModelOptions()).model
    model.opt.gravity[:] = 0.0
    data = mujoco.MjData(model)
    data.qpos[2] = 1.0
    data.ctrl[mj.actuator_id["LHipYawPitch"]] = 0.5
    for _ in range(200):
        mujoco.mj_step(model, data)
    left, right = (data.qpos[mj.qpos_adr[n]] for n in ("LHipYawPitch", "RHipYawPitch"))
    assert abs(left) > 0.01
    assert right == pytest.approx(left, abs=1e-3)


def test_armature_is_the_reflected_rotor_inertia(mj):
    # RE-max 24 through the 130.85 knee gear: 4.4e-7 * 130.85² kg·m².
    dof = mj.dof_adr["LKneePitch"]
    assert mj.model.dof_armature[dof] == pytest.approx(4.4e-7 * 130.85**2)
    both = joint_armature("LHipYawPitch") + joint_armature("RHipYawPitch")
    assert both == pytest.approx(4.4e-7 * 201.3**2)


def test_feet_collide_with_each_other_and_the_floor(mj, robot):
    """A crossing gait must be visible: put the left foot through the right one."""
    data = mujoco.MjData(mj.model)
    joints = dict(NOMINAL_JOINT_ANGLES, LHipRoll=-0.35, RHipRoll=0.35)
    mj.set_configuration(data, [0, 0, 0.31], [0, 0, 0, 1], joints)
    mujoco.mj_forward(mj.model, data)
    pairs = {frozenset((c.geom1, c.geom2)) for c in data.contact[:data.ncon]}
    feet = frozenset(mj.foot_geoms.values())
    assert feet in pairs
    floor = mj.model.geom("floor").id
    assert any(frozenset((floor, g)) in pairs for g in feet)


def test_qpos_from_base_pose_and_joint_names(mj):
    q = mj.qpos([0.1, 0.2, 0.3], [0, 0, np.sin(0.2), np.cos(0.2)], {"LKneePitch": 0.7})
    assert q[:3] == pytest.approx([0.1, 0.2, 0.3])
    assert q[3:7] == pytest.approx([np.cos(0.2), 0, 0, np.sin(0.2)])
    assert q[mj.qpos_adr["LKneePitch"]] == pytest.approx(0.7)
    q = mj.qpos([0, 0, 0], [0, 0, 0, 1], {"LHipYawPitch": -0.4})
    assert q[mj.qpos_adr["RHipYawPitch"]] == pytest.approx(-0.4)
