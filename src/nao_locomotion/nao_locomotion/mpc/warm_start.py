"""The initial guess of a tick: the previous plan read at the new node times, node 0 pinned.

Ticks need not fall on whole nodes (the control period may differ from the node spacing):
the plan is interpolated linearly between nodes at ``t + k dt`` (clamped to its horizon,
quaternions renormalised) and its inputs are held piecewise constant. Without a plan the
guess is the estimate held over the horizon with the schedule's even vertical forces.
"""

from __future__ import annotations

import numpy as np

from nao_locomotion.mpc.ocp import P_FORCE_Z


def standing_guess(ocp, x0: np.ndarray, params: np.ndarray, horizon: int):
    """(X (N+1, nx), U (N, nu)): x0 held, zero joint velocities, forces of ``params``."""
    fz = np.repeat(params[:horizon, P_FORCE_Z], ocp.nc // 2, axis=1)
    forces = np.zeros((ocp.nc, 3))
    U = np.zeros((horizon, ocp.nu))
    for k in range(horizon):
        forces[:, 2] = fz[k]
        U[k] = ocp.input_from_forces(np.zeros(ocp.nj), forces)
    return np.tile(x0, (horizon + 1, 1)), U


def shifted_plan(X: np.ndarray, U: np.ndarray, elapsed: float, dt: float,
                 x0: np.ndarray | None):
    """(X, U) of a plan made ``elapsed`` s ago (nodes ``dt`` s apart) at the new nodes,
    node 0 pinned to ``x0`` (None: the plan's own prediction there)."""
    N = U.shape[0]
    s = np.clip(elapsed / dt + np.arange(N + 1), 0.0, N)
    lo = np.minimum(np.floor(s).astype(int), N - 1)
    w = (s - lo)[:, None]
    X = (1 - w) * X[lo] + w * X[lo + 1]
    X[:, 9:13] /= np.linalg.norm(X[:, 9:13], axis=1, keepdims=True)
    if x0 is not None:
        X[0] = x0
    return X, U[lo[:N]].copy()
