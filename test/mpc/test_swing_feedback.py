"""The swing sole's height and tilt feedback: flat at touchdown, limited at node 0.

References independent of the OCP's CasADi model: pinocchio's frame placements and frame
velocities of the planned configurations (base velocity from h = A(q) v), and the
hand-computed feedback laws of docs/mpc.md.
"""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from schedules import single_step

from nao_locomotion.model import SOLE_FRAMES
from nao_locomotion.mpc import CentroidalMPC, MpcConfig, Observation

N, DT = 25, 0.02
TOUCHDOWN = 15  #: node at which the left sole lands (swing over nodes 0 … 14)


@pytest.fixture(scope="module")
def mpc():
    # The floor level at z = 0 (floor_time 0): the states here lift the whole robot, its
    # stance sole too, which the floor plane would follow (test_floor_plane.py).
    return CentroidalMPC(MpcConfig(horizon_nodes=N, horizon_dt=DT, floor_time=0.0))


def swing_schedule():
    return single_step(0.0, N, DT, start=0, length=TOUCHDOWN, foot=0)


def sole_placement(mpc, q, sole=0):
    """(R, origin) of a sole (world) at a reduced-model configuration, by pinocchio."""
    pin.framesForwardKinematics(mpc.model, mpc.data, q)
    frame = mpc.data.oMf[mpc.model.getFrameId(SOLE_FRAMES[sole])]
    return frame.rotation.copy(), frame.translation.copy()


def node0_sole_twist(mpc, result, sole=0):
    """[linear; angular] velocity (world axes) of a sole at the plan's node 0."""
    model, data = mpc.model, mpc.data
    q, h, vj = result.q[0], result.momentum[0], result.joint_velocities[0]
    A = pin.computeCentroidalMap(model, data, q)
    vb = np.linalg.solve(A[:, :6], h - A[:, 6:] @ vj)
    pin.forwardKinematics(model, data, q, np.r_[vb, vj])
    pin.updateFramePlacements(model, data)
    return pin.getFrameVelocity(model, data, model.getFrameId(SOLE_FRAMES[sole]),
                                pin.LOCAL_WORLD_ALIGNED).vector


def tilted_swing_state(mpc, ankle_pitch=0.08, lift=0.0):
    """Standing pose with the left ankle pitched by ``ankle_pitch`` (rad) and the whole
    robot raised by ``lift`` (m); still."""
    q = mpc.standing_configuration()
    q[mpc.robot.q_index["LAnklePitch"]] += ankle_pitch
    q[2] += lift
    return q, np.zeros(mpc.robot.nv)


def tilt(R) -> float:
    return float(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))


def test_tilted_swing_sole_is_planned_flat_by_touchdown(mpc):
    q, v = tilted_swing_state(mpc)
    mpc.reset()
    result = mpc.step(Observation(q, v), 0.0, swing_schedule(), sqp_iterations=20)
    assert result.ok, result.status
    R0, _ = sole_placement(mpc, result.q[0])
    assert tilt(R0) == pytest.approx(0.08, abs=0.01)  # the ankle's pitch tilts the sole
    # Node 0: ω_xy = K_t n × e_z (n the sole normal), within node 0's limit (not reached).
    k = mpc.config.swing_tilt_gain
    n = R0[:, 2]
    assert k * np.hypot(n[0], n[1]) < mpc.config.node0_tilt_correction
    np.testing.assert_allclose(node0_sole_twist(mpc, result)[3:5], k * np.array([n[1], -n[0]]),
                               atol=1e-5)
    # The tilt decays as ṅ = −K_t n through the swing: flat (< 0.01 rad) at touchdown,
    # where the spec's ω_x = ω_y = 0 keeps the lift-off tilt.
    tilts = [tilt(sole_placement(mpc, result.q[j])[0]) for j in range(TOUCHDOWN + 1)]
    assert np.all(np.diff(tilts[:TOUCHDOWN]) < 0)
    assert tilts[TOUCHDOWN] < 0.01
    assert tilts[TOUCHDOWN] < 0.1 * tilts[0]


def test_node0_asks_at_most_its_limit_of_the_swing_feedback(mpc):
    # Lifted 2 cm: the swing sole is 2 cm above its height reference (0 at lift-off);
    # the full feedback would ask K · 0.02 = 0.4 m/s downwards at node 0.
    q, v = tilted_swing_state(mpc, ankle_pitch=0.3, lift=0.02)
    mpc.reset()
    result = mpc.step(Observation(q, v), 0.0, swing_schedule())
    assert result.ok, result.status
    twist = node0_sole_twist(mpc, result)
    cfg = mpc.config
    assert cfg.swing_z_gain * 0.02 > cfg.node0_height_correction
    # v_z = v_z_ref − (limited correction); v_z_ref = 0 at lift-off.
    assert twist[2] == pytest.approx(-cfg.node0_height_correction, abs=1e-5)
    # The tilt correction at node 0 is the full law's, scaled down to the limit.
    R0, _ = sole_placement(mpc, result.q[0])
    n = R0[:, 2]
    full = cfg.swing_tilt_gain * np.array([n[1], -n[0]])
    assert np.linalg.norm(full) > cfg.node0_tilt_correction
    np.testing.assert_allclose(twist[3:5], full / np.linalg.norm(full)
                               * cfg.node0_tilt_correction, atol=1e-5)
    # Later nodes correct the rest: the sole comes down towards its reference.
    _, p_td = sole_placement(mpc, result.q[TOUCHDOWN])
    assert abs(p_td[2]) < 0.01


def test_node0_limits_off_ask_the_full_feedback(mpc):
    full = CentroidalMPC(replace(mpc.config, node0_height_correction=10.0,
                                 node0_tilt_correction=100.0), mpc.robot)
    q, v = tilted_swing_state(mpc, ankle_pitch=0.3, lift=0.005)
    full.reset()
    result = full.step(Observation(q, v), 0.0, swing_schedule())
    assert result.ok, result.status
    twist = node0_sole_twist(full, result)
    R0, p0 = sole_placement(full, result.q[0])
    n = R0[:, 2]
    # z_ref integrated backwards from 0 at touchdown over the swing's velocity reference.
    z_ref = -swing_schedule().swing_vz[:TOUCHDOWN, 0].sum() * DT
    assert twist[2] == pytest.approx(-full.config.swing_z_gain * (p0[2] - z_ref), abs=1e-5)
    np.testing.assert_allclose(twist[3:5], full.config.swing_tilt_gain * np.array([n[1], -n[0]]),
                               atol=1e-5)
