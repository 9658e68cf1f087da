"""The sideways clearance of two sole outlines against MuJoCo's box-box distance.

Two boxes shaped as NAO's soles (the robot model's corner frames) are placed mirror-
symmetric about the frame at their mean yaw, their origins level fore and aft: there the
clearance's extreme corners face each other, so the boxes touch exactly at that gap.
"""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.model import CORNER_FRAMES, SOLE_FRAMES
from nao_locomotion.model.robot_model import load_robot_model
from nao_locomotion.mpc.sole_clearance import lateral_clearance, swing_clearance


@pytest.fixture(scope="module")
def outline():
    robot = load_robot_model()
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.nominal_configuration())
    sole = data.oMf[robot.frame_id(SOLE_FRAMES[0])]
    return np.array([sole.actInv(data.oMf[robot.frame_id(c)].translation)[:2]
                     for c in CORNER_FRAMES[SOLE_FRAMES[0]]])


def box_distance(outline, yaw_difference, gap):
    """MuJoCo's signed distance (m) between the two sole boxes, the left sole yawed
    +Δψ/2 and the right −Δψ/2, origins ``gap`` apart sideways."""
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    bodies = []
    for side, yaw in ((1.0, 0.5 * yaw_difference), (-1.0, -0.5 * yaw_difference)):
        rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        x, y = rot @ [centre[0], side * centre[1]] + [0.0, side * gap / 2]
        bodies.append(f'<body pos="{x} {y} 0" euler="0 0 {np.degrees(yaw)}">'
                      f'<geom type="box" size="{half[0]} {half[1]} 0.01"/></body>')
    model = mujoco.MjModel.from_xml_string(
        f"<mujoco><worldbody>{''.join(bodies)}</worldbody></mujoco>")
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return mujoco.mj_geomDistance(model, data, 0, 1, 0.1, None)


@pytest.mark.parametrize("degrees", [0.0, 10.0, -10.0, 30.0, -30.0])
def test_the_boxes_touch_at_the_clearance(outline, degrees):
    dyaw = np.radians(degrees)
    gap = lateral_clearance(outline, dyaw)
    assert box_distance(outline, dyaw, gap) == pytest.approx(0.0, abs=1e-6)
    assert box_distance(outline, dyaw, gap + 2e-3) > 1e-3
    assert box_distance(outline, dyaw, gap - 2e-3) < -1e-4


def test_parallel_soles_touch_at_their_inner_edges(outline):
    assert lateral_clearance(outline, 0.0) == pytest.approx(-2 * outline[:, 1].min())


def test_a_swing_keeps_the_larger_clearance_of_its_yaws(outline):
    toe_in = lateral_clearance(outline, np.radians(-20))
    # The left sole turning right by 20° (toes in) from parallel; then the right sole
    # turning right by 20° from the left's yaw 0 (its toes out of the left's way).
    assert swing_clearance(outline, 0, [0.0, np.radians(-20)], 0.0) == pytest.approx(toe_in)
    heels_in = lateral_clearance(outline, np.radians(20))
    assert swing_clearance(outline, 1, [0.0, np.radians(-20)], 0.0) == pytest.approx(heels_in)
    assert heels_in < toe_in
