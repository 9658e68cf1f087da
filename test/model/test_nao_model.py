"""The project's NAO model against the published figures and the reference URDF."""

import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.model import (
    CORNER_FRAMES,
    FSR_FRAMES,
    IMU_FRAME,
    MIMIC_JOINTS,
    MOTOR_JOINTS,
    SOLE_FRAMES,
    URDF_JOINTS,
    joint_limits,
    load_robot_model,
    urdf_path,
)

WORKSPACE = pathlib.Path(__file__).resolve().parents[2]
REFERENCE = pathlib.Path(os.environ.get(
    "NAO_REFERENCE_URDF", WORKSPACE.parent / "shared" / "reference" / "nao_v50_reference.urdf"))
needs_reference = pytest.mark.skipif(not REFERENCE.exists(),
                                     reason=f"reference URDF not found at {REFERENCE}")


@pytest.fixture(scope="module")
def robot():
    return load_robot_model()


def _placement(robot, q, frame):
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.frame_id(frame)]


def _joint_origin(robot, q, joint):
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    return data.oMi[robot.model.getJointId(joint)].translation


def test_total_mass_matches_nao_v5(robot):
    assert robot.mass == pytest.approx(5.305, rel=0.005)


def test_joint_sets(robot):
    assert set(robot.joint_names) == set(URDF_JOINTS)
    assert len(URDF_JOINTS) == 26
    assert len(MOTOR_JOINTS) == 25
    assert "RHipYawPitch" not in MOTOR_JOINTS
    assert MIMIC_JOINTS == {"RHipYawPitch": "LHipYawPitch"}
    root = ET.parse(urdf_path()).getroot()
    mimic = {j.get("name"): j.find("mimic").get("joint") for j in root.findall("joint")
             if j.find("mimic") is not None}
    assert mimic == MIMIC_JOINTS


@pytest.mark.parametrize("side", ["L", "R"])
def test_leg_dimensions(robot, side):
    q = pin.neutral(robot.model)
    hip = _joint_origin(robot, q, f"{side}HipPitch")
    knee = _joint_origin(robot, q, f"{side}KneePitch")
    ankle = _joint_origin(robot, q, f"{side}AnklePitch")
    sole = _placement(robot, q, f"{side.lower()}_sole").translation
    assert np.linalg.norm(hip - knee) == pytest.approx(0.100, abs=1e-9)
    assert np.linalg.norm(knee - ankle) == pytest.approx(0.1029, abs=1e-9)
    assert np.linalg.norm(ankle - sole) == pytest.approx(0.04519, abs=1e-9)
    sign = 1.0 if side == "L" else -1.0
    np.testing.assert_allclose(hip, [0.0, sign * 0.050, -0.085], atol=1e-12)


@needs_reference
def test_limits_match_reference(robot):
    ref = {j.get("name"): j.find("limit").attrib for j in ET.parse(REFERENCE).getroot()
           .findall("joint") if j.get("name") in URDF_JOINTS}
    limits = joint_limits(robot)
    for i, name in enumerate(robot.joint_names):
        r = ref[name]
        assert limits.lower[i] == pytest.approx(float(r["lower"]), abs=1e-6), name
        assert limits.upper[i] == pytest.approx(float(r["upper"]), abs=1e-6), name
        assert limits.velocity[i] == pytest.approx(float(r["velocity"]), abs=1e-6), name
        assert limits.effort[i] == pytest.approx(float(r["effort"]), abs=1e-3), name


@needs_reference
def test_link_masses_match_reference(robot):
    ref_root = ET.parse(REFERENCE).getroot()
    ref_mass = {link.get("name"): float(link.find("inertial/mass").get("value"))
                for link in ref_root.findall("link") if link.find("inertial") is not None}
    model = robot.model
    # Pinocchio lumps each body's fixed children into its joint; compare per joint subtree.
    for joint in ("LKneePitch", "RKneePitch", "HeadPitch", "LElbowRoll"):
        child = {"LKneePitch": "LTibia", "RKneePitch": "RTibia", "HeadPitch": "Head",
                 "LElbowRoll": "LForeArm"}[joint]
        assert model.inertias[model.getJointId(joint)].mass == pytest.approx(ref_mass[child])


def test_nominal_pose_stands_with_soles_flat(robot):
    q = robot.nominal_configuration()
    for sole in SOLE_FRAMES:
        placement = _placement(robot, q, sole)
        assert placement.translation[2] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose(placement.rotation, np.eye(3), atol=1e-9)
    assert q[2] == pytest.approx(0.313, abs=0.003)
    limits = joint_limits(robot)
    joints = q[7:]
    assert np.all(joints >= limits.lower) and np.all(joints <= limits.upper)


@pytest.mark.parametrize("sole", SOLE_FRAMES)
def test_corner_and_fsr_frames_lie_on_the_sole(robot, sole):
    q = robot.nominal_configuration()
    sole_pose = _placement(robot, q, sole)
    corners = np.array([sole_pose.actInv(_placement(robot, q, f)).translation
                        for f in CORNER_FRAMES[sole]])
    np.testing.assert_allclose(corners[:, 2], 0.0, atol=1e-12)
    extent = corners.max(axis=0) - corners.min(axis=0)
    np.testing.assert_allclose(extent[:2], [0.160, 0.0888], atol=1e-6)
    for frame in FSR_FRAMES[sole]:
        p = sole_pose.actInv(_placement(robot, q, frame)).translation
        assert abs(p[2]) < 1e-3
        assert corners[:, 0].min() < p[0] < corners[:, 0].max()
        assert corners[:, 1].min() < p[1] < corners[:, 1].max()
    assert robot.model.existFrame(IMU_FRAME)


def test_no_meshes_and_unique_names():
    root = ET.parse(urdf_path()).getroot()
    assert not list(root.iter("mesh"))
    links = {link.get("name") for link in root.findall("link")}
    joints = {j.get("name") for j in root.findall("joint")}
    assert not links & joints


def test_committed_urdf_is_what_the_generator_writes(tmp_path):
    script = WORKSPACE / "urdf" / "generate_nao_urdf.py"
    copy = tmp_path / "generate_nao_urdf.py"
    copy.write_text(script.read_text())
    subprocess.run([sys.executable, str(copy)], check=True, capture_output=True)
    assert (tmp_path / "nao.urdf").read_text() == (WORKSPACE / "urdf" / "nao.urdf").read_text()
