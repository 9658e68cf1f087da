"""The balanced standing posture: the MPC's nominal configuration.

NAO's nominal joint angles put the CoM about 1.5 cm behind the centre of the sole corners,
so a stationary robot in that pose cannot load the eight corners evenly (the centre of
pressure must sit under the CoM). The MPC's posture reference is therefore the pose closest
to the nominal one with the soles where the nominal pose has them, the torso level, and the
CoM x/y above the centroid of the eight corners; found by Gauss-Newton on those tasks, the
remaining freedom kept at the nominal joints.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def balanced_standing_configuration(model: pin.Model, q_nominal: np.ndarray, soles, corners,
                                    iterations: int = 30) -> np.ndarray:
    """Configuration (nq,) with the soles of ``q_nominal``, a level base and the CoM x/y over
    the mean of the ``corners`` frames."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q_nominal)
    sole_ids = [model.getFrameId(s) for s in soles]
    targets = [data.oMf[i].copy() for i in sole_ids]
    corner_ids = [model.getFrameId(c) for c in corners]
    centre = np.mean([data.oMf[i].translation for i in corner_ids], axis=0)
    base_rotation = pin.Quaternion(q_nominal[3:7]).matrix()
    q = q_nominal.copy()
    for _ in range(iterations):
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        errors, jacobians = [], []
        for fid, target in zip(sole_ids, targets, strict=True):
            errors.append(pin.log6(target.actInv(data.oMf[fid])).vector)
            jacobians.append(pin.getFrameJacobian(model, data, fid, pin.LOCAL))
        com = pin.centerOfMass(model, data, q)
        errors.append(com[:2] - centre[:2])
        jacobians.append(pin.jacobianCenterOfMass(model, data, q)[:2])
        rot = pin.Quaternion(q[3:7]).matrix()
        errors.append(pin.log3(base_rotation.T @ rot))
        jac_rot = np.zeros((3, model.nv))
        jac_rot[:, 3:6] = np.eye(3)
        jacobians.append(jac_rot)
        e, jac = np.concatenate(errors), np.vstack(jacobians)
        if np.abs(e).max() < 1e-13:
            break
        # Minimum-norm step: the posture moves as little as the tasks need.
        q = pin.integrate(model, q, -np.linalg.lstsq(jac, e, rcond=None)[0])
    return q
