"""The clearances of two sole outlines against MuJoCo's box-box distance, and the MPC's
clearance rows.

Two boxes shaped as NAO's soles (the robot model's corner frames) are placed mirror-
symmetric about the frame at their mean yaw, their origins level fore and aft: there the
clearance's extreme corners face each other, so the boxes touch exactly at that gap.
"""

import casadi as ca
import mujoco
import numpy as np
import pinocchio as pin
import pytest
from schedules import bare_references, single_step

from nao_locomotion.model import SOLE_FRAMES
from nao_locomotion.model.robot_model import load_robot_model
from nao_locomotion.mpc import CentroidalMPC, MpcConfig
from nao_locomotion.mpc.heading_frame import rot_z
from nao_locomotion.mpc.ocp import N_PARAM, P_CLEAR, P_CLEAR_W
from nao_locomotion.mpc.sole_clearance import fore_aft_clearance, lateral_clearance, sole_outline


@pytest.fixture(scope="module")
def outline():
    robot = load_robot_model()
    return sole_outline(robot.model, robot.nominal_configuration())


def box_distance(outline, yaw_difference, gap, ahead=0.0):
    """MuJoCo's signed distance (m) between the two sole boxes, the left sole yawed
    +Δψ/2 and the right −Δψ/2, origins ``gap`` apart sideways and the left one ``ahead``
    of the right one fore and aft."""
    lo, hi = outline.min(axis=0), outline.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    bodies = []
    for side, yaw in ((1.0, 0.5 * yaw_difference), (-1.0, -0.5 * yaw_difference)):
        rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
        x, y = rot @ [centre[0], side * centre[1]] + [side * ahead / 2, side * gap / 2]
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


@pytest.mark.parametrize("degrees", [0.0, 15.0, -30.0])
def test_the_boxes_are_apart_beyond_the_fore_aft_clearance(outline, degrees):
    dyaw = np.radians(degrees)
    ahead = fore_aft_clearance(outline, dyaw)
    assert box_distance(outline, dyaw, 0.0, ahead + 2e-3) > 1e-3
    assert box_distance(outline, dyaw, 0.0, ahead - 2e-2) < 0.0


def test_parallel_soles_touch_at_their_inner_edges(outline):
    assert lateral_clearance(outline, 0.0) == pytest.approx(-2 * outline[:, 1].min())


def test_the_clearance_grows_with_the_yaw_difference_and_toes_in_need_more(outline):
    toe_in, heels_in = (lateral_clearance(outline, np.radians(d)) for d in (-20.0, 20.0))
    assert lateral_clearance(outline, 0.0) < heels_in < toe_in


def test_the_symbolic_clearance_is_the_numeric_one(outline):
    dyaw = ca.SX.sym("dyaw")
    f = ca.Function("clearance", [dyaw], [lateral_clearance(outline, dyaw)])
    for d in np.radians([-35.0, -5.0, 0.0, 12.0, 40.0]):
        assert float(f(d)) == pytest.approx(lateral_clearance(outline, d), abs=1e-12)


def test_the_references_set_the_clearance_over_the_swing_and_touchdown():
    nodes, start, length = 26, 3, 15
    schedule = single_step(0.0, horizon=nodes - 1, start=start, length=length, foot=1)
    soles = (np.array([[0.01, 0.05, 0.0], [0.0, -0.05, 0.0]]), np.array([0.17, 0.0]),
             np.tile([0.0, 0.0, 1.0], (2, 1)))

    def clearance_rows(clearance):
        ref = bare_references(clearance=clearance)
        return ref.stage_references(0.0, schedule, (0.0, 0.0, 0.5),
                                    np.array([0.0, 0.0, 0.3]), np.zeros(3), 0.0, soles)

    p = clearance_rows(True)
    swing = np.arange(start, start + length + 1)   # the swing's nodes and its touchdown
    weight = p[:, P_CLEAR_W.start + 1]
    assert np.all(weight[swing] == 1.0) and not np.delete(weight, swing).any()
    assert not p[:, P_CLEAR_W.start].any()
    # The right sole swings: it keeps clear of the left one where it stands.
    assert np.all(p[swing, P_CLEAR.start + 3:P_CLEAR.start + 6] == [0.01, 0.05, 0.17])
    assert not clearance_rows(False)[:, P_CLEAR_W].any()


@pytest.fixture(scope="module")
def ocp():
    return CentroidalMPC(MpcConfig(horizon_nodes=5, w_sole_clearance=3e4), load_robot_model()).ocp


@pytest.mark.parametrize(("foot", "offset", "other_yaw", "inside"), [
    (1, (0.0, 0.06), 0.3, True), (1, (0.0, 0.06), -0.3, True), (0, (0.0, -0.07), 0.0, True),
    (0, (0.0, -0.2), 0.2, False), (1, (0.0, 0.09), 0.0, False), (0, (0.0, -0.09), 0.0, False),
    (1, (0.12, 0.06), 0.2, True), (1, (-0.175, 0.06), 0.0, False), (0, (0.3, -0.05), 0.1, False),
    # a step ahead or behind, turned: the fore-aft shortfall is the smaller one
    (1, (0.15, 0.03), 0.3, True), (1, (-0.15, 0.04), -0.3, True)])
def test_the_stage_cost_charges_the_shortfall_from_the_clearance(ocp, foot, offset, other_yaw,
                                                                 inside):
    """The cost's growth from the clearance rows is w s⁺², s the smaller of the sideways
    and the fore-aft shortfall (clearance + margin − distance), the distances and yaws
    from pinocchio's placement of the swing sole at the nominal pose."""
    x = np.r_[np.zeros(6), ocp.q_nominal]
    data = ocp.kin.model.createData()
    pin.framesForwardKinematics(ocp.kin.model, data, ocp.q_nominal)
    sole = data.oMf[ocp.kin.model.getFrameId(SOLE_FRAMES[foot])]
    position, yaw = sole.translation[:2], float(np.arctan2(sole.rotation[1, 0],
                                                           sole.rotation[0, 0]))
    other = position + np.array(offset)   # the other sole, sideways on the swing sole's side
    p = np.zeros(N_PARAM)
    p[P_CLEAR.start + 3 * foot:P_CLEAR.start + 3 * foot + 3] = [*other, other_yaw]

    def cost(weight):
        p[P_CLEAR_W.start + foot] = weight
        u = np.zeros(ocp.nu)
        return float(ca.sumsqr(ocp.stage_residual(ca.DM(x), ca.DM(u), ca.DM(p))))

    side = 1.0 if foot == 0 else -1.0
    along, across = rot_z(0.5 * (yaw + other_yaw)).T @ (position - other)
    dyaw, margin = side * (yaw - other_yaw), ocp.config.sole_clearance_margin
    shortfall = max(0.0, min(lateral_clearance(ocp.sole_outline, dyaw) + margin - side * across,
                             fore_aft_clearance(ocp.sole_outline, dyaw) + margin - abs(along)))
    assert cost(1.0) - cost(0.0) == pytest.approx(
        ocp.config.w_sole_clearance * shortfall ** 2, rel=1e-9, abs=1e-12)
    assert (shortfall > 0.0) == inside
