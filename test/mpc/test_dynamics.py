"""f(x, u) against finite differences of a pinocchio forward simulation."""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from nao_locomotion.model import CORNER_FRAMES, LEG_JOINTS, SOLE_FRAMES, load_robot_model
from nao_locomotion.mpc.dynamics import CentroidalDynamics
from nao_locomotion.mpc.kinematics import SymbolicKinematics, reduced_model

CORNERS = [c for sole in SOLE_FRAMES for c in CORNER_FRAMES[sole]]


@pytest.fixture(scope="module")
def setup():
    robot = load_robot_model()
    model = reduced_model(robot.model, LEG_JOINTS, robot.nominal_configuration())
    dyn = CentroidalDynamics(SymbolicKinematics(model), CORNERS)
    x = ca.SX.sym("x", dyn.nx)
    u = ca.SX.sym("u", dyn.nu)
    f = ca.Function("f", [x, u], [dyn.continuous(x, u)])
    step = ca.Function("step", [x, u], [dyn.discrete(x, u, 1e-3)])
    return model, dyn, f, step


def state(model, rng):
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    q[:3] = rng.normal(size=3)
    q[3:7] = rng.normal(size=4)
    q[3:7] /= np.linalg.norm(q[3:7])
    return q, rng.normal(size=model.nv)


def base_acceleration(model, data, q, v, a_j, forces):
    """Base acceleration of the free-floating EoM under corner forces and given a_j."""
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    bias = pin.nonLinearEffects(model, data, q, v)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    generalized = np.zeros(model.nv)
    for name, force in zip(CORNERS, forces.T, strict=True):
        jac = pin.getFrameJacobian(model, data, model.getFrameId(name), pin.LOCAL_WORLD_ALIGNED)
        generalized += jac[:3].T @ force
    rhs = generalized[:6] - bias[:6] - mass[:6, 6:] @ a_j
    return np.linalg.solve(mass[:6, :6], rhs)


def test_f_matches_pinocchio_forward_simulation(setup):
    model, dyn, f, _ = setup
    data = model.createData()
    rng = np.random.default_rng(7)
    for _ in range(3):
        q, v = state(model, rng)
        a_j = rng.normal(size=dyn.nj)
        forces = rng.normal(scale=10.0, size=(3, dyn.nc))
        h = pin.computeCentroidalMap(model, data, q) @ v
        xdot = np.array(f(np.r_[h, q], np.r_[v[6:], forces.T.ravel()])).ravel()
        a = np.r_[base_acceleration(model, data, q, v, a_j, forces), a_j]

        def simulate(eps, q=q, v=v, a=a):
            q_eps = pin.integrate(model, q, v * eps + 0.5 * a * eps**2)
            v_eps = v + a * eps
            return np.r_[pin.computeCentroidalMap(model, data, q_eps) @ v_eps, q_eps]

        eps = 1e-5
        fd = (simulate(eps) - simulate(-eps)) / (2 * eps)
        np.testing.assert_allclose(xdot[:6], fd[:6], atol=1e-5 * max(1.0, np.abs(fd[:6]).max()))
        np.testing.assert_allclose(xdot[6:], fd[6:], atol=1e-7)


def test_base_velocity_inverts_the_centroidal_map(setup):
    model, dyn, _, _ = setup
    data = model.createData()
    rng = np.random.default_rng(3)
    h_sym, q_sym, vj_sym = ca.SX.sym("h", 6), ca.SX.sym("q", dyn.nq), ca.SX.sym("v", dyn.nj)
    vel = ca.Function("v", [h_sym, q_sym, vj_sym], [dyn.velocity(h_sym, q_sym, vj_sym)])
    for _ in range(5):
        q, v = state(model, rng)
        h = pin.computeCentroidalMap(model, data, q) @ v
        np.testing.assert_allclose(np.array(vel(h, q, v[6:])).ravel(), v, atol=1e-10)


def test_discrete_step_keeps_unit_quaternion_and_matches_euler(setup):
    model, dyn, f, step = setup
    rng = np.random.default_rng(5)
    data = model.createData()
    q, v = state(model, rng)
    h = pin.computeCentroidalMap(model, data, q) @ v
    x = np.r_[h, q]
    u = np.r_[v[6:], rng.normal(size=3 * dyn.nc)]
    x_next = np.array(step(x, u)).ravel()
    assert abs(np.linalg.norm(x_next[9:13]) - 1.0) < 1e-14
    euler = x + 1e-3 * np.array(f(x, u)).ravel()
    np.testing.assert_allclose(x_next[:6], euler[:6], atol=1e-12)
    np.testing.assert_allclose(x_next[6:], euler[6:], atol=1e-5)
