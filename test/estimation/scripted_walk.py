"""A scripted kinematic walk of NAO and the sensor data it would produce.

The base follows an analytic trajectory (forward speed, lateral sway, small height,
roll and pitch oscillations); stance soles stay exactly where they landed and swing
soles travel to the next foothold on a raised path. Leg joint angles come from
pinocchio inverse kinematics of each sole (position and flat orientation), so the joint
data are consistent with the model the estimator uses. The IMU readings are computed at
the IMU frame (with its lever arm), the sole forces follow the contact phases.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nao_locomotion.estimation import EstimatorObservation, quaternion_from_rotation
from nao_locomotion.model import (
    CORNER_FRAMES,
    IMU_FRAME,
    MOTOR_JOINTS,
    SOLE_FRAMES,
    load_robot_model,
)

LEG_IK_JOINTS = {
    "l_sole": ("LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"),
    "r_sole": ("RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll"),
}
G = np.array([0.0, 0.0, -9.81])


@dataclass
class ScriptedWalk:
    t: np.ndarray                 # (T,) s
    base_position: np.ndarray     # (T, 3) world
    base_velocity: np.ndarray     # (T, 3) world
    base_rotation: np.ndarray     # (T, 3, 3)
    omega_torso: np.ndarray       # (T, 3)
    stance: np.ndarray            # (T, 2) bool
    soles: np.ndarray             # (T, 2, 3) world
    q_joints: np.ndarray          # (T, 25) MOTOR_JOINTS order
    v_joints: np.ndarray          # (T, 25)
    imu_gyro: np.ndarray          # (T, 3) imu axes
    imu_accel: np.ndarray         # (T, 3) imu axes
    forces: np.ndarray            # (T, 2) N

    def observation(self, k: int, rng: np.random.Generator | None = None,
                    joint_noise: float = 0.0, velocity_noise: float = 0.0,
                    gyro_noise: float = 0.0, accel_noise: float = 0.0,
                    force_noise: float = 0.0) -> EstimatorObservation:
        def noisy(x, sd):
            return x + (rng.normal(0.0, sd, np.shape(x)) if rng is not None and sd else 0.0)
        return EstimatorObservation(
            joint_names=MOTOR_JOINTS,
            joint_positions=noisy(self.q_joints[k], joint_noise),
            joint_velocities=noisy(self.v_joints[k], velocity_noise),
            imu_orientation=quaternion_from_rotation(self.base_rotation[k]),
            imu_angular_velocity=noisy(self.omega_torso[k], gyro_noise),
            imu_linear_acceleration=noisy(self.imu_accel[k], accel_noise),
            sole_normal_force=noisy(self.forces[k], force_noise))


def _rpy(roll, pitch, yaw=0.0):
    return np.array(pin.rpy.rpyToMatrix(roll, pitch, yaw))


def make_walk(duration=4.0, rate=500.0, speed=0.1, swing=0.3, double_support=0.1,
              start=0.5, sway=0.015, height_wave=0.003, tilt=0.03) -> ScriptedWalk:
    """Stand ``start`` s, then walk forward at ``speed`` (m/s) until ``duration``."""
    robot = load_robot_model()
    model = robot.model
    data = model.createData()
    q_nom = robot.nominal_configuration()
    pin.framesForwardKinematics(model, data, q_nom)
    sole0 = np.array([data.oMf[robot.frame_id(f)].translation for f in SOLE_FRAMES])
    base0 = q_nom[:3].copy()
    period = swing + double_support
    dt = 1.0 / rate
    t = np.arange(0.0, duration, dt)
    n = t.size

    def base_pose(tt):
        walking = np.clip(tt - start, 0.0, None)
        ramp = np.clip(walking / 1.0, 0.0, 1.0)
        phase = np.pi * walking / period
        # Forward speed ramps up over 1 s (constant acceleration), then stays.
        x = speed * np.where(walking < 1.0, 0.5 * walking**2, walking - 0.5)
        p = base0 + np.array([x,
                              sway * ramp * np.sin(phase),
                              height_wave * ramp * np.sin(2 * phase)])
        R = _rpy(tilt * ramp * np.sin(phase), 0.5 * tilt * ramp * np.sin(2 * phase + 0.3))
        return p, R

    # Swing k (k = 0, 1, ...; left first) lifts at start + k * period + double_support
    # and lands its sole at x0 + speed * period * (k + 1): a half step, then strides.
    soles = np.repeat(sole0[None], n, axis=0).copy()
    stance = np.ones((n, 2), dtype=bool)
    for k in range(int((duration - start) / period) + 1):
        foot = k % 2
        t_lift = start + k * period + double_support
        if t_lift >= duration:
            break
        origin = soles[np.searchsorted(t, t_lift) - 1, foot].copy()
        target = sole0[foot] + np.array([speed * period * (k + 1), 0.0, 0.0])
        sel = (t >= t_lift) & (t < t_lift + swing)
        s = (t[sel] - t_lift) / swing
        blend = 3 * s**2 - 2 * s**3
        soles[sel, foot] = origin + np.outer(blend, target - origin)
        soles[sel, foot, 2] = 0.02 * np.sin(np.pi * s) ** 2
        stance[sel, foot] = False
        soles[t >= t_lift + swing, foot] = target

    positions = np.empty((n, 3))
    rotations = np.empty((n, 3, 3))
    for i, tt in enumerate(t):
        positions[i], rotations[i] = base_pose(tt)
    velocity = np.gradient(positions, dt, axis=0)
    accel = np.gradient(velocity, dt, axis=0)
    omega_world = np.empty((n, 3))
    for i in range(n):
        i0, i1 = max(i - 1, 0), min(i + 1, n - 1)
        dR = rotations[i1] @ rotations[i0].T
        omega_world[i] = np.array(pin.log3(dR)) / ((i1 - i0) * dt)
    omega_torso = np.einsum("nji,nj->ni", rotations, omega_world)
    alpha_world = np.gradient(omega_world, dt, axis=0)

    q = q_nom.copy()
    q_joint_urdf = np.empty((n, model.nq - 7))
    for i in range(n):
        q[:3] = positions[i]
        q[3:7] = quaternion_from_rotation(rotations[i])
        for f, sole in enumerate(SOLE_FRAMES):
            _solve_leg(robot, data, q, sole, soles[i, f])
        q_joint_urdf[i] = q[7:]
    imu = model.frames[robot.frame_id(IMU_FRAME)].placement
    r_imu = np.einsum("nij,j->ni", rotations, imu.translation)
    a_imu = (accel + np.cross(alpha_world, r_imu)
             + np.cross(omega_world, np.cross(omega_world, r_imu)))
    f_world = a_imu - G
    imu_accel = np.einsum("nji,nj->ni", rotations @ imu.rotation, f_world)
    imu_gyro = omega_torso @ imu.rotation

    motor_q = np.array([[qj[robot.q_index[j] - 7] for j in MOTOR_JOINTS]
                        for qj in q_joint_urdf])
    motor_v = np.gradient(motor_q, dt, axis=0)
    weight = robot.mass * 9.81
    share = np.where(stance.sum(axis=1, keepdims=True) == 2, 0.5, 1.0)
    forces = np.where(stance, weight * share, 0.0)
    return ScriptedWalk(t, positions, velocity, rotations, omega_torso, stance, soles,
                        motor_q, motor_v, imu_gyro, imu_accel, forces)


def _solve_leg(robot, data, q, sole, target, iterations=8, rotation=None):
    """Newton IK on the five leg joints: sole at ``target`` with the roll and pitch of
    ``rotation`` (world; None = flat)."""
    model = robot.model
    fid = robot.frame_id(sole)
    iv = [robot.v_index[j] for j in LEG_IK_JOINTS[sole]]
    iq = [robot.q_index[j] for j in LEG_IK_JOINTS[sole]]
    for _ in range(iterations):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        oMf = data.oMf[fid]
        err_p = target - oMf.translation
        goal = np.eye(3) if rotation is None else rotation
        err_r = np.array(pin.log3(goal @ oMf.rotation.T))
        err = np.concatenate([err_p, err_r[:2]])
        if np.linalg.norm(err) < 1e-10:
            break
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        Jl = np.vstack([J[:3, iv], J[3:5, iv]])
        q[iq] += np.linalg.solve(Jl, err)


def make_heel_lift(duration=1.0, rate=500.0, angle=0.2):
    """Stand on the left sole while it rolls about its front edge (heel rising).

    The right sole is in the air; the base moves a little while the left leg pitches
    the sole up about its toe line, which stays on the floor. Returns (walk, toe_x),
    ``toe_x`` the toe line's x in the sole frame. The IMU is taken at the torso origin.
    """
    robot = load_robot_model()
    model = robot.model
    data = model.createData()
    q = robot.nominal_configuration()
    pin.framesForwardKinematics(model, data, q)
    upper_x = _toe_x(robot, data)
    sole0 = np.array([data.oMf[robot.frame_id(f)].translation for f in SOLE_FRAMES])
    toe = sole0[0] + [upper_x, 0.0, 0.0]
    dt = 1.0 / rate
    t = np.arange(0.0, duration, dt)
    n = t.size
    theta = angle * 0.5 * (1 - np.cos(np.pi * t / duration))
    # The base sinks and tips a little too, so the kinematics is not trivial.
    positions = q[:3] + np.outer(np.sin(np.pi * t / duration), [0.01, 0.005, -0.01])
    rotations = np.array([_rpy(0.02 * np.sin(np.pi * tt / duration), 0.0) for tt in t])
    soles = np.empty((n, 2, 3))
    sole_rot = np.empty((n, 3, 3))
    q_joint = np.empty((n, model.nq - 7))
    for i in range(n):
        Rf = _rpy(0.0, theta[i])   # positive pitch about y: heel rises
        soles[i, 0] = toe - Rf @ np.array([upper_x, 0.0, 0.0])
        soles[i, 1] = sole0[1] + [0.0, 0.0, 0.03]
        sole_rot[i] = Rf
        q[:3] = positions[i]
        q[3:7] = quaternion_from_rotation(rotations[i])
        _solve_leg(robot, data, q, "l_sole", soles[i, 0], rotation=Rf)
        _solve_leg(robot, data, q, "r_sole", soles[i, 1])
        q_joint[i] = q[7:]
    velocity = np.gradient(positions, dt, axis=0)
    accel = np.gradient(velocity, dt, axis=0)
    omega_world = np.array([np.array(pin.log3(rotations[min(i + 1, n - 1)]
                                              @ rotations[max(i - 1, 0)].T))
                            / ((min(i + 1, n - 1) - max(i - 1, 0)) * dt) for i in range(n)])
    omega_torso = np.einsum("nji,nj->ni", rotations, omega_world)
    motor_q = np.array([[qj[robot.q_index[j] - 7] for j in MOTOR_JOINTS] for qj in q_joint])
    motor_v = np.gradient(motor_q, dt, axis=0)
    imu_accel = np.einsum("nji,nj->ni", rotations, accel - G)
    weight = robot.mass * 9.81
    forces = np.tile([weight, 0.0], (n, 1))
    stance = np.tile([True, False], (n, 1))
    walk = ScriptedWalk(t, positions, velocity, rotations, omega_torso, stance, soles,
                        motor_q, motor_v, omega_torso, imu_accel, forces)
    return walk, upper_x


def _toe_x(robot, data):
    """x of the left sole's front edge in its frame (from the corner frames)."""
    sole = data.oMf[robot.frame_id("l_sole")]
    return max(sole.actInv(data.oMf[robot.frame_id(c)]).translation[0]
               for c in CORNER_FRAMES["l_sole"])
