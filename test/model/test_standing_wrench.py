"""The safe-stance weight split: m·g halved over the soles, at each sole's corner centroid."""

import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.model import CORNER_FRAMES, SOLE_FRAMES, load_robot_model
from nao_locomotion.model.standing_wrench import even_sole_wrenches


def test_weight_is_split_evenly_at_the_corner_centroids():
    robot = load_robot_model()
    q = robot.nominal_configuration()
    wrench = even_sole_wrenches(robot, q)
    total_mass = pin.computeTotalMass(robot.model)
    np.testing.assert_allclose(wrench[:, :3].sum(axis=0), [0.0, 0.0, total_mass * 9.81],
                               rtol=1e-12)
    assert wrench[0, 2] == pytest.approx(wrench[1, 2])
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    for i, sole in enumerate(SOLE_FRAMES):
        fz, tx, ty = wrench[i, 2], wrench[i, 3], wrench[i, 4]
        cop = np.array([-ty / fz, tx / fz])  # centre of pressure in the sole frame
        corners = [data.oMf[robot.frame_id(sole)].actInv(data.oMf[robot.frame_id(c)])
                   .translation for c in CORNER_FRAMES[sole]]
        # The corners span the sole: its centroid is inside their bounding box.
        xy = np.array(corners)[:, :2]
        np.testing.assert_allclose(cop, xy.mean(axis=0), atol=1e-12)
        assert np.all(xy.min(axis=0) < cop) and np.all(cop < xy.max(axis=0))
        assert abs(wrench[i, 5]) < 1e-12  # a vertical force has no moment about z


def test_the_split_does_not_depend_on_the_legs_posture():
    robot = load_robot_model()
    q = robot.nominal_configuration()
    bent = q.copy()
    bent[robot.q_index["LKneePitch"]] += 0.3
    bent[robot.q_index["RHipRoll"]] -= 0.1
    np.testing.assert_allclose(even_sole_wrenches(robot, bent), even_sole_wrenches(robot, q),
                               atol=1e-12)
