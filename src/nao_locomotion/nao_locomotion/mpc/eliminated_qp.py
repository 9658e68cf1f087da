"""The Gauss-Newton QP with the stage equality rows eliminated, solved by HPIPM.

The OCP's path rows are mostly equalities: a stance sole's 6-D velocity is zero, a swinging
sole's v_z follows its reference and ω_x = ω_y = 0. They involve the joint velocities only
(forces do not move the feet in one explicit Euler step), so per stage

    C_e δx + D_e δu = d_e   ⇔   δu_J = P (d_e − C_e δx) + V₀ w

with J the input columns D_e touches (the joint velocities), D_e = U Σ Vᵀ, P = V_r Σ_r⁻¹ U_rᵀ
and V₀ a basis of its null space. Swing corners' multipliers are fixed at zero (λ = 0 is a
bound with equal sides) and leave the QP as well. The stage input of the reduced QP is
``v = [w, δλ_stance]``: none of the 12 joint velocities in double support (12 rows fix them),
3 in single support, plus the multipliers of the stance corners, whose ``λ ≥ 0`` stays a
one-sided box. What was a bound on an eliminated input (the joint velocity limits) becomes
a general inequality row; rows bounded on neither side are dropped; equality rows D_e cannot
satisfy (rank loss) stay as state rows. Node 0 is the pinned estimate: no state variable.

The eliminated QP has the same solution as the full one (same equalities, same cost), in
fewer variables and without equality rows, which an interior-point method treats as two
touching inequalities. Stage sizes follow the schedule, hence the direct HPIPM call
(:mod:`~nao_locomotion.mpc.hpipm_ocp`).
"""

from __future__ import annotations

import time

import numpy as np

from nao_locomotion.mpc.hpipm_ocp import HpipmOcpSolver, Stage
from nao_locomotion.mpc.structured_qp import QpSolution


class EliminatedQp:
    """QP of horizon N with stage sizes (ndx, nu, ng), stage equalities eliminated.

    Args:
        horizon / ndx / nu / ng: as for :class:`~nao_locomotion.mpc.structured_qp.StructuredQp`.
        inf: a bound at or beyond ±inf is absent. mode / max_iter / tol: HPIPM settings.
        rank_tol: relative singular value below which an equality row set is rank deficient.
    """

    def __init__(self, horizon: int, ndx: int, nu: int, ng: int, *, max_iter=50, tol=1e-6,
                 inf=1e4, mode="balance", rank_tol=1e-9):
        self.N, self.ndx, self.nu, self.ng = horizon, ndx, nu, ng
        self.nz = horizon * (ndx + nu) + ndx
        self.na = horizon * (ndx + ng)
        self.inf, self.rank_tol = inf, rank_tol
        self.solver = HpipmOcpSolver(horizon, mode=mode, max_iter=max_iter, tol=tol)
        self.last_sizes = (0, 0)  # (variables, general rows) of the last reduced QP

    def _finite(self, a):
        a = np.asarray(a, dtype=float)
        return np.where(np.abs(a) >= self.inf, np.copysign(np.inf, a), a)

    def _groups(self, lu, uu, lo, hi):
        """Stages sharing one pattern of fixed inputs, equality and inequality rows."""
        fixed = uu <= lu
        eq = (hi - lo <= 0) & np.isfinite(lo)
        ineq = ~eq & (np.isfinite(lo) | np.isfinite(hi))
        bounded = np.isfinite(lu) | np.isfinite(uu)
        keys = np.concatenate([fixed, eq, ineq, bounded], axis=1)
        _, inverse = np.unique(keys, axis=0, return_inverse=True)
        for g in range(inverse.max() + 1):
            ks = np.flatnonzero(inverse.ravel() == g)
            yield ks, fixed[ks[0]], eq[ks[0]], ineq[ks[0]], bounded[ks[0]]

    def _reduce(self, blocks, lu, uu, lg, ug):
        """Reduced stages 0 … N-1 (state bounds not yet set) and their input maps."""
        N = self.N
        lo, hi = lg - blocks["c"], ug - blocks["c"]  # bounds of C δx + D δu
        stages, maps = [None] * N, [None] * N
        for ks, fixed, eq, ineq, bounded in self._groups(lu, uu, lo, hi):
            for sub, rank in self._by_rank(ks, blocks["D"], fixed, eq):
                self._reduce_group(sub, rank, blocks, lu, uu, lo, hi, fixed, eq, ineq, bounded,
                                   stages, maps)
        return stages, maps

    def _by_rank(self, ks, D, fixed, eq):
        """Split stages by the rank of their equality block (full rank is the rule)."""
        touched = ~fixed & (np.abs(D[ks][:, eq]).max(axis=(0, 1), initial=0.0) > 0)
        if not eq.any() or not touched.any():
            yield ks, 0
            return
        s = np.linalg.svd(D[ks][:, eq][:, :, touched], compute_uv=False)
        ranks = np.sum(s > self.rank_tol * s[:, :1], axis=1)
        for rank in np.unique(ranks):
            yield ks[ranks == rank], int(rank)

    def _reduce_group(self, ks, rank, blocks, lu, uu, lo, hi, fixed, eq, ineq, bounded,
                      stages, maps):
        G, nu, ndx = len(ks), self.nu, self.ndx
        A, B, b = blocks["A"][ks], blocks["B"][ks], blocks["b"][ks]
        C, D = blocks["C"][ks], blocks["D"][ks]
        Q, S, R = blocks["Q"][ks], blocks["S"][ks], blocks["R"][ks]
        qx, qu = blocks["qx"][ks], blocks["qu"][ks]
        lu, uu, lo, hi = lu[ks], uu[ks], lo[ks], hi[ks]
        t = np.where(fixed, lu, 0.0)
        De, Ce = D[:, eq], C[:, eq]
        de = lo[:, eq] - np.einsum("gij,gj->gi", De, t)
        touched = ~fixed & (np.abs(De).max(axis=(0, 1), initial=0.0) > 0)
        J, K = np.flatnonzero(touched), np.flatnonzero(~fixed & ~touched)
        M = np.zeros((G, nu, ndx))
        ne = int(eq.sum())
        if len(J):
            U_, s, Vt = np.linalg.svd(De[:, :, J], full_matrices=True)
            P = np.swapaxes(Vt[:, :rank], 1, 2) @ (np.swapaxes(U_[:, :, :rank], 1, 2)
                                                   / s[:, :rank, None])
            M[:, J] = -P @ Ce
            t[:, J] = np.einsum("gij,gj->gi", P, de)
            V0, left = np.swapaxes(Vt[:, rank:], 1, 2), np.swapaxes(U_[:, :, rank:], 1, 2)
        else:
            V0, left = np.zeros((G, 0, 0)), np.broadcast_to(np.eye(ne), (G, ne, ne))
        nw = V0.shape[2]
        nv = nw + len(K)
        T = np.zeros((G, nu, nv))
        T[:, J, :nw] = V0
        T[:, K, nw + np.arange(len(K))] = 1.0
        rows_C, rows_D, rows_lo, rows_hi = [], [], [], []
        if left.shape[1]:  # equalities the inputs cannot meet: rows on the state
            rhs = np.einsum("gij,gj->gi", left, de)
            rows_C.append(left @ Ce), rows_D.append(np.zeros((G, left.shape[1], nv)))
            rows_lo.append(rhs), rows_hi.append(rhs)
        if ineq.any():
            Dt = np.einsum("gij,gj->gi", D[:, ineq], t)
            rows_C.append(C[:, ineq] + D[:, ineq] @ M), rows_D.append(D[:, ineq] @ T)
            rows_lo.append(lo[:, ineq] - Dt), rows_hi.append(hi[:, ineq] - Dt)
        Jb = J[bounded[J]]
        if len(Jb):  # bounds of eliminated inputs become rows
            rows_C.append(M[:, Jb]), rows_D.append(T[:, Jb])
            rows_lo.append(lu[:, Jb] - t[:, Jb]), rows_hi.append(uu[:, Jb] - t[:, Jb])
        RM = R @ M
        Rt = np.einsum("gij,gj->gi", R, t) + qu
        Tt, Mt = np.swapaxes(T, 1, 2), np.swapaxes(M, 1, 2)
        St = np.swapaxes(S, 1, 2)
        Qr = Q + Mt @ RM + Mt @ S + St @ M
        qr = qx + np.einsum("gji,gj->gi", M, Rt) + np.einsum("gji,gj->gi", S, t)
        Rr, Sr, rr = Tt @ R @ T, Tt @ (RM + S), np.einsum("gji,gj->gi", T, Rt)
        Ar, Br, br = A + B @ M, B @ T, b + np.einsum("gij,gj->gi", B, t)
        if rows_C:
            Cg, Dg = np.concatenate(rows_C, axis=1), np.concatenate(rows_D, axis=1)
            lg_, ug_ = np.concatenate(rows_lo, axis=1), np.concatenate(rows_hi, axis=1)
        else:
            Cg, Dg = np.zeros((G, 0, ndx)), np.zeros((G, 0, nv))
            lg_ = ug_ = np.zeros((G, 0))
        ob = np.flatnonzero(bounded[K])
        idxbu = (nw + ob).astype(np.int32)
        for i, k in enumerate(ks):
            if k == 0:  # δx_0 = 0: no state; rows on it alone are met or dropped
                keep = np.abs(Dg[i]).sum(axis=1) > 0
                stage = Stage(Q=np.zeros((0, 0)), q=np.zeros(0), R=Rr[i], r=rr[i],
                              A=np.zeros((ndx, 0)), B=Br[i], b=br[i], C=np.zeros((keep.sum(), 0)),
                              D=Dg[i][keep], lg=lg_[i][keep], ug=ug_[i][keep])
            else:
                stage = Stage(Q=Qr[i], q=qr[i], R=Rr[i], S=Sr[i], r=rr[i], A=Ar[i], B=Br[i],
                              b=br[i], C=Cg[i], D=Dg[i], lg=lg_[i], ug=ug_[i])
            stage.idxbu, stage.lbu, stage.ubu = idxbu, lu[i, K[ob]], uu[i, K[ob]]
            stages[k], maps[k] = stage, (M[i], T[i], t[i])

    def solve_stages(self, blocks, lx, ux, lu, uu, lg, ug) -> QpSolution:
        """Solve from stage blocks (see ``StructuredQp.solve``) and per-stage bounds.

        ``lx``/``ux`` (N+1, ndx) bound δx (row 0 must be zero: the pinned estimate),
        ``lu``/``uu`` (N, nu) bound δu, ``lg``/``ug`` (N, ng) the path rows.
        """
        start = time.perf_counter()
        N = self.N
        stages, maps = self._reduce(blocks, *(self._finite(a) for a in (lu, uu, lg, ug)))
        stages.append(Stage(Q=blocks["Q"][N], q=blocks["qx"][N]))
        for k in range(1, N + 1):
            lo, hi = self._finite(lx[k]), self._finite(ux[k])
            idx = np.flatnonzero(np.isfinite(lo) | np.isfinite(hi))
            stages[k].idxbx, stages[k].lbx, stages[k].ubx = idx.astype(np.int32), lo[idx], hi[idx]
        self.last_sizes = (sum(s.nx + s.nu for s in stages), sum(len(s.lg) for s in stages))
        qp_start = time.perf_counter()
        xs, vs, status, iterations = self.solver.solve(stages)
        qp_time = time.perf_counter() - qp_start
        dX = np.zeros((N + 1, self.ndx))
        dX[1:] = np.array(xs[1:])
        dU = np.array([M @ dX[k] + T @ vs[k] + t for k, (M, T, t) in enumerate(maps)])
        success = status == 0 and bool(np.all(np.isfinite(dX)) and np.all(np.isfinite(dU)))
        return QpSolution(dX, dU, success, iterations, f"hpipm status {status}", qp_time,
                          time.perf_counter() - start)
