"""Symbolic kinematics against pinocchio's numerics at random configurations."""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.model import ARM_JOINTS, LEG_JOINTS, SOLE_FRAMES, load_robot_model
from nao_locomotion.mpc.kinematics import SymbolicKinematics, reduced_model


@pytest.fixture(scope="module")
def robot():
    return load_robot_model()


def random_configuration(model, rng):
    lower = np.maximum(model.lowerPositionLimit, -1.0)
    upper = np.minimum(model.upperPositionLimit, 1.0)
    lower[:3], upper[:3] = -1.0, 1.0
    q = lower + rng.random(model.nq) * (upper - lower)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    return q


@pytest.mark.parametrize("joints", [LEG_JOINTS, LEG_JOINTS + ARM_JOINTS], ids=["legs", "legs+arms"])
def test_symbolic_kinematics_match_pinocchio(robot, joints):
    model = reduced_model(robot.model, joints, robot.nominal_configuration())
    assert model.nv == 6 + len(joints)
    kin = SymbolicKinematics(model)
    frames = [*SOLE_FRAMES, "l_sole_front_left", "r_sole_back_right"]
    outputs = [kin.com, kin.centroidal_map()]
    for name in frames:
        outputs += [kin.frame_placement(name)[0], kin.frame_placement(name)[1],
                    kin.frame_jacobian(name)]
    fun = ca.Function("kin", [kin.q], outputs)
    data = model.createData()
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = random_configuration(model, rng)
        v = rng.normal(size=model.nv)
        values = [np.array(o) for o in fun(q)]
        np.testing.assert_allclose(values[0].ravel(), pin.centerOfMass(model, data, q), atol=1e-12)
        cmm = pin.computeCentroidalMap(model, data, q)
        np.testing.assert_allclose(values[1], cmm, atol=1e-10)
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        for i, name in enumerate(frames):
            rot, pos, jac = values[2 + 3 * i: 5 + 3 * i]
            fid = model.getFrameId(name)
            np.testing.assert_allclose(rot, data.oMf[fid].rotation, atol=1e-12)
            np.testing.assert_allclose(pos.ravel(), data.oMf[fid].translation, atol=1e-12)
            twist = pin.getFrameVelocity(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(jac @ v, twist.vector, atol=1e-10)
