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

from nao_locomotion.mpc.failure import rows_at_iterate
from nao_locomotion.mpc.hpipm_ocp import HpipmOcpSolver
from nao_locomotion.mpc.soft_constraints import (
    CONTACT,
    JOINT_POSITION,
    JOINT_VELOCITY,
    UNREACHABLE,
    SlackPenalties,
    labels,
    slack_report,
    soft_fields,
)
from nao_locomotion.mpc.stage_reduction import StageReduction
from nao_locomotion.mpc.structured_qp import QpSolution

ACCEPTED = (1, 2)  #: HPIPM statuses (iteration cap, minimum step) whose iterate may be used


def _mv(M, v):
    """Batched matrix-vector product: (G, m, n) @ (G, n) -> (G, m)."""
    return (M @ v[:, :, None])[:, :, 0]


def _tr(M):
    return np.swapaxes(M, 1, 2)


def equality_factors(De, rank_tol):
    """Split a batch of equality blocks by rank and factor each part for the elimination.

    ``De`` (G, ne, nJ): per stage, equality rows on the nJ inputs they touch. Yields
    ``(selection, (P, V0, left))`` with P (g, nJ, ne) the pseudo-inverse (None if nJ = 0),
    V0 (g, nJ, nJ − r) an orthonormal null-space basis and ``left`` (g, ne − r, ne) the row
    combinations the inputs cannot reach, r the numerical rank (singular values above
    ``rank_tol`` times the largest). A batch of full row rank takes a QR factorisation of
    Deᵀ = Q₁ R₁ (P = Q₁ R₁⁻ᵀ, V0 = Q₂), a few times cheaper than the SVD; it is used only
    where ‖R₁‖_F ‖R₁⁻¹‖_F, a bound on the condition number, certifies that the SVD would
    find full rank. Otherwise the SVD decides, as it would have.
    """
    G, ne, nJ = De.shape
    everything = np.ones(G, bool)
    if nJ == 0:
        yield everything, (None, np.zeros((G, 0, 0)), np.broadcast_to(np.eye(ne), (G, ne, ne)))
        return
    if 0 < ne <= nJ:
        Q, R = np.linalg.qr(_tr(De), mode="complete")
        R1 = R[:, :ne]
        with np.errstate(all="ignore"):
            try:
                R1_inv = np.linalg.inv(R1)
            except np.linalg.LinAlgError:
                R1_inv = None
        if R1_inv is not None and np.all(np.isfinite(R1_inv)):
            bound = np.linalg.norm(R1, axis=(1, 2)) * np.linalg.norm(R1_inv, axis=(1, 2))
            if np.all(bound * rank_tol < 1.0):
                yield everything, (Q[:, :, :ne] @ _tr(R1_inv), Q[:, :, ne:],
                                   np.zeros((G, 0, ne)))
                return
    U_, s, Vt = np.linalg.svd(De, full_matrices=True)
    ranks = np.sum(s > rank_tol * s[:, :1], axis=1)
    for rank in np.unique(ranks):
        sel = ranks == rank
        u, sv, vt = U_[sel], s[sel], Vt[sel]
        P = _tr(vt[:, :rank]) @ (_tr(u[:, :, :rank]) / sv[:, :rank, None])
        yield sel, (P, _tr(vt[:, rank:]), _tr(u[:, :, rank:]))


class EliminatedQp:
    """QP of horizon N with stage sizes (ndx, nu, ng), stage equalities eliminated.

    Args:
        horizon / ndx / nu / ng: as for :class:`~nao_locomotion.mpc.structured_qp.StructuredQp`.
        inf: a bound at or beyond ±inf is absent. mode / max_iter / tol: HPIPM settings.
        rank_tol: relative singular value below which an equality row set is rank deficient.
        lazy_input_rows: add the bounds of eliminated inputs as rows only where violated.
            Off by default: on estimated states in closed loop the joint velocity limits
            bind at most ticks, and the lazy scheme then solved three QPs instead of one
            (walking at 0.2 m/s in MuJoCo: 3 QPs on 208 of 250 ticks, 20 ms median per tick
            against 8.8 ms with all rows). It pays only where the limits never bind.
        penalties: exact L1 slacks (:mod:`~nao_locomotion.mpc.soft_constraints`): stage 0's
            path rows stay rows, soft, and every general row and state bound is soft. None:
            the hard QP.
        mu0: HPIPM's initial barrier parameter (None: the preset's).
        accept_tol: an iterate HPIPM stops at with status 1 or 2 is used when all four
            residuals are at most this (None: never).
    """

    def __init__(self, horizon: int, ndx: int, nu: int, ng: int, *, max_iter=50, tol=1e-6,
                 inf=1e4, mode="balance", rank_tol=1e-9, lazy_input_rows=False,
                 penalties: SlackPenalties | None = None, accept_tol: float | None = None,
                 mu0: float | None = None):
        self.N, self.ndx, self.nu, self.ng = horizon, ndx, nu, ng
        self.nz = horizon * (ndx + nu) + ndx
        self.na = horizon * (ndx + ng)
        self.inf, self.rank_tol = inf, rank_tol
        self.solver = HpipmOcpSolver(horizon, mode=mode, max_iter=max_iter, tol=tol, mu0=mu0)
        self.last_sizes = (0, 0)  # (variables, general rows) of the last reduced QP
        self.lazy_input_rows = lazy_input_rows
        self.resolves = 0  # QPs solved again for violated input bounds
        self.penalties, self.accept_tol = penalties, accept_tol
        #: inputs whose box bounds are soft where kept as inputs (stage 0: joint speeds),
        #: and the schedule's contact flags (N+1, 2) of the next solve (swing row weights)
        self.soft_inputs = np.zeros(nu, bool)
        self.stage_contact = None
        #: unit of each input in the reduced QP (δu_K = scale v_K for the inputs kept as
        #: such): edge multipliers in tens of N, like joint speeds in rad/s, took fewer
        #: interior-point iterations (walking in place: p95 14 instead of 16, max 16 not 22)
        self.input_scale = np.ones(nu)
        self._slack_table: np.ndarray | None = None
        self._row_batches: list = []
        self._bx_batches: list = []
        self._last_iterate: tuple[np.ndarray, np.ndarray] | None = None

    def _finite(self, a):
        a = np.asarray(a, dtype=float)
        return np.where(np.abs(a) >= self.inf, np.copysign(np.inf, a), a)

    @staticmethod
    def _groups(masks):
        """Stages sharing one pattern of (fixed inputs, equality rows, …): batches."""
        keys = np.packbits(np.concatenate(masks, axis=1), axis=1)
        groups: dict[bytes, list[int]] = {}
        for k, key in enumerate(keys):
            groups.setdefault(key.tobytes(), []).append(k)
        for ks in groups.values():
            yield np.array(ks), [m[ks[0]] for m in masks]

    def reduce(self, blocks, lu, uu, lg, ug, stages=None, input_rows=None) -> StageReduction:
        """The reduced QP of stages 0 … N-1 (or those ``stages`` (N+1,) marks) as batches.

        ``input_rows`` (N, nu) marks the inputs whose bounds become rows if eliminated
        (default: all). Bounds are finite or ±inf (see :meth:`solve_stages`).
        """
        N = self.N
        if stages is None:
            stages = np.r_[np.ones(N, bool), False]
        if input_rows is None:
            input_rows = np.ones(lu.shape, bool)
        part = StageReduction.empty(N, stages)
        lo, hi = lg - blocks["c"], ug - blocks["c"]  # bounds of C δx + D δu
        fixed = uu <= lu
        eq = (hi - lo <= 0) & np.isfinite(lo)
        if self.penalties is not None:
            eq[0] = False  # stage 0's rows stay (soft) rows: the measured state may break them
        ineq = ~eq & (np.isfinite(lo) | np.isfinite(hi))
        bounded = np.isfinite(lu) | np.isfinite(uu)
        for ks, (fixed_k, eq_k, ineq_k, bounded_k, rows_k) in self._groups(
                (fixed, eq, ineq, bounded, input_rows & bounded)):
            ks = ks[stages[ks]]
            if not ks.size:
                continue
            De = blocks["D"][ks][:, eq_k]
            touched = ~fixed_k & (np.abs(De).max(axis=(0, 1), initial=0.0) > 0)
            for sel, factors in equality_factors(De[:, :, touched], self.rank_tol):
                self._reduce_group(ks[sel], factors, blocks, lu, uu, lo, hi, fixed_k, eq_k,
                                   ineq_k, bounded_k, rows_k, touched, part)
        return part

    def _reduce_group(self, ks, factors, blocks, lu, uu, lo, hi, fixed, eq, ineq, bounded,
                      input_rows, touched, part: StageReduction):
        """One batch of stages sharing a pattern: the reduced stage QP and its map to δu.

        δu = M δx + T v + t where M is non-zero only on the rows J of the inputs the
        equalities touch (M_J = −P C_e) and T = [V0 on rows J | unit columns on rows K]:
        the products below use that structure (J and K blocks) rather than dense M and T.
        """
        G, nu, ndx = len(ks), self.nu, self.ndx
        B, b, C, D = blocks["B"][ks], blocks["b"][ks], blocks["C"][ks], blocks["D"][ks]
        R, S, qu = blocks["R"][ks], blocks["S"][ks], blocks["qu"][ks]
        lu, uu, lo, hi = lu[ks], uu[ks], lo[ks], hi[ks]
        t = np.where(fixed, lu, 0.0)
        De, Ce = D[:, eq], C[:, eq]
        de = lo[:, eq] - _mv(De, t)
        J, K = np.flatnonzero(touched), np.flatnonzero(~fixed & ~touched)
        P, V0, left = factors
        if P is not None:
            MJ = -P @ Ce
            t[:, J] = _mv(P, de)
        else:
            MJ = np.zeros((G, len(J), ndx))
        M = np.zeros((G, nu, ndx))
        M[:, J] = MJ
        nw = V0.shape[2]
        nv = nw + len(K)
        T = np.zeros((G, nu, nv))
        T[:, J, :nw] = V0
        sK = self.input_scale[K]  # δu_K = sK v_K: QP variables of order one
        T[:, K, nw + np.arange(len(K))] = sK
        V0t = _tr(V0)

        def times_T(X):  # X (G, m, nu) @ T
            return np.concatenate([X[:, :, J] @ V0, X[:, :, K] * sK], axis=2)

        def T_times(X, stages=slice(None)):  # Tᵀ @ X, X (stages, nu, m)
            return np.concatenate([V0t[stages] @ X[:, J], X[:, K] * sK[:, None]], axis=1)

        rows = []  # (C, D, lower, upper, labels) of the reduced stage's general rows
        if left.shape[1]:  # equalities the inputs cannot meet: rows on the state
            rhs = _mv(left, de)
            rows.append((left @ Ce, np.zeros((G, left.shape[1], nv)), rhs, rhs,
                         labels(UNREACHABLE, np.arange(left.shape[1]))))
        if ineq.any():
            Di = D[:, ineq]
            Dt = _mv(Di, t)
            rows.append((C[:, ineq] + Di[:, :, J] @ MJ, times_T(Di), lo[:, ineq] - Dt,
                         hi[:, ineq] - Dt, labels(CONTACT, np.flatnonzero(ineq))))
        Jb = J[input_rows[J]]
        if len(Jb):  # bounds of eliminated inputs become rows
            rows.append((M[:, Jb], T[:, Jb], lu[:, Jb] - t[:, Jb], uu[:, Jb] - t[:, Jb],
                         labels(JOINT_VELOCITY, Jb)))
        if not rows:
            rows.append((np.zeros((G, 0, ndx)), np.zeros((G, 0, nv)), np.zeros((G, 0)),
                         np.zeros((G, 0)), np.zeros(0, np.int64)))
        Cg, Dg, lg, ug = (np.concatenate([r[i] for r in rows], axis=1) for i in range(4))
        row_labels = np.concatenate([r[4] for r in rows])
        RMS = R[:, :, J] @ MJ + S  # ∂²/∂u∂x of the stage cost after the substitution
        Rt = _mv(R, t) + qu
        add, dims = part.add, part.dims
        # Node 0 is the pinned estimate (no state variable); stages come sorted.
        first = 1 if ks[0] == 0 else 0
        x = slice(first, None)
        if first < G:
            kx, MJx = ks[x], MJ[x]
            MJt = _tr(MJx)
            add("Q", kx, blocks["Q"][kx] + MJt @ RMS[x][:, J] + _tr(MJt @ S[x][:, J]))
            add("q", kx, blocks["qx"][kx] + _mv(MJt, Rt[x][:, J]) + _mv(_tr(S[x]), t[x]))
            add("S", kx, T_times(RMS[x], x))
            add("A", kx, blocks["A"][kx] + B[x][:, :, J] @ MJx)
            if Dg.shape[1]:  # (empty fields are not passed to HPIPM at all)
                add("C", kx, Cg[x])
                add("D", kx, Dg[x])
                add("lg", kx, lg[x])
                add("ug", kx, ug[x])
                part.row_batches.append((kx, Cg[x], Dg[x], lg[x], ug[x], row_labels))
            dims["nx"][kx], dims["ng"][kx] = ndx, Dg.shape[1]
            for k in kx:
                part.g_labels[k] = row_labels
        if first and Dg.shape[1]:  # node 0: rows on its fixed state alone are met or dropped
            keep = np.abs(Dg[0]).sum(axis=1) > 0
            add("D", ks[:1], Dg[:1, keep])
            add("lg", ks[:1], lg[:1, keep])
            add("ug", ks[:1], ug[:1, keep])
            dims["ng"][0] = int(keep.sum())
            part.g_labels[0] = row_labels[keep]
            part.row_batches.append((ks[:1], None, Dg[:1, keep], lg[:1, keep], ug[:1, keep],
                                      row_labels[keep]))
        add("R", ks, times_T(T_times(R)))
        add("r", ks, np.concatenate([_mv(V0t, Rt[:, J]), Rt[:, K] * sK], axis=1))
        add("B", ks, times_T(B))
        add("b", ks, b + _mv(B, t))
        ob = np.flatnonzero(bounded[K])
        add("idxbu", ks, np.broadcast_to(nw + ob, (G, len(ob))))
        add("lbu", ks, lu[:, K[ob]] / sK[ob])
        add("ubu", ks, uu[:, K[ob]] / sK[ob])
        dims["nu"][ks], dims["nbu"][ks] = nv, len(ob)
        bu = np.where(self.soft_inputs[K[ob]], labels(JOINT_VELOCITY, K[ob]), -1)
        for k in ks:
            part.bu_labels[k] = bu
        part.maps.append((ks, M, T, t))

    def prepare(self, blocks, lu, uu, lg, ug, stages) -> StageReduction:
        """The reduction of the stages ``stages`` (N+1,) marks, from blocks and bounds as
        :meth:`solve_stages` takes them: the part of a later solve that does not change."""
        finite = self._finite
        return self.reduce(blocks, finite(lu), finite(uu), finite(lg), finite(ug), stages)

    def solve_stages(self, blocks, lx, ux, lu, uu, lg, ug,
                     prepared: StageReduction | None = None) -> QpSolution:
        """Solve from stage blocks (see ``StructuredQp.solve``) and per-stage bounds.

        ``lx``/``ux`` (N+1, ndx) bound δx (row 0 must be zero: the pinned estimate),
        ``lu``/``uu`` (N, nu) bound δu, ``lg``/``ug`` (N, ng) the path rows.
        ``prepared``: a reduction from :meth:`prepare` whose stages are the same in
        ``blocks`` and the bounds; the other stages are reduced now.

        With ``lazy_input_rows`` the bounds of eliminated inputs (joint velocity limits) are
        first left out; the QP is solved again with the rows of the inputs that violate them.
        A convex QP's solution that meets the left-out bounds solves the bounded QP too, so
        the result is exact either way.
        """
        start = time.perf_counter()
        lu, uu, lg, ug = (self._finite(a) for a in (lu, uu, lg, ug))
        lazy = self.lazy_input_rows and prepared is None
        rows = np.zeros(lu.shape, bool) if lazy else np.ones(lu.shape, bool)
        iterations, qp_time = 0, 0.0
        for attempt in range(3):
            if prepared is None:
                part = self.reduce(blocks, lu, uu, lg, ug, input_rows=rows)
            else:
                now = np.r_[np.ones(self.N, bool), False] & ~prepared.stages
                part = prepared.merged(self.reduce(blocks, lu, uu, lg, ug, now))
            dX, dU, sol, t_qp = self._solve_reduced(blocks, lx, ux, part)
            iterations, qp_time = iterations + sol.iterations, qp_time + t_qp
            tol = 10 * self.solver.tol
            violated = ~rows & ((dU < lu - tol) | (dU > uu + tol))
            if sol.status != 0 or not violated.any():
                break
            # Add the violated rows; if that is not enough, all of them.
            rows = rows | violated if attempt == 0 else np.ones(lu.shape, bool)
            self.resolves += 1
        finite = bool(np.all(np.isfinite(dX)) and np.all(np.isfinite(dU)))
        accepted = (sol.status in ACCEPTED and self.accept_tol is not None and finite
                    and max(sol.residuals.values()) <= self.accept_tol)
        slack, slack_rows = ((0.0, ()) if self._slack_table is None else
                             slack_report(self._slack_table, sol.SL, sol.SU))
        status = f"hpipm status {sol.status}" + (" (last iterate accepted)" if accepted else "")
        success = (sol.status == 0 and finite) or accepted
        return QpSolution(dX, dU, success, iterations, status,
                          qp_time, time.perf_counter() - start, code=sol.status,
                          accepted=accepted, residuals=sol.residuals, slack=slack,
                          slack_rows=slack_rows)

    def _solve_reduced(self, blocks, lx, ux, part: StageReduction):
        N = self.N
        data = {name: list(batches) for name, batches in part.data.items()}
        dims = {name: sizes.copy() for name, sizes in part.dims.items()}
        data.setdefault("Q", []).append((np.array([N]), blocks["Q"][N:]))
        data.setdefault("q", []).append((np.array([N]), blocks["qx"][N:]))
        dims["nx"][N] = self.ndx
        lo, hi = self._finite(lx), self._finite(ux)
        bounded = np.isfinite(lo) | np.isfinite(hi)
        bounded[0] = False
        bx_labels = [np.zeros(0, np.int64)] * (N + 1)
        self._bx_batches = []
        for ks, (mask,) in self._groups((bounded[1:],)):
            ks = ks + 1
            idx = np.flatnonzero(mask)
            data.setdefault("idxbx", []).append((ks, np.broadcast_to(idx, (len(ks), len(idx)))))
            data.setdefault("lbx", []).append((ks, lo[ks][:, idx]))
            data.setdefault("ubx", []).append((ks, hi[ks][:, idx]))
            dims["nbx"][ks] = len(idx)
            bx = labels(JOINT_POSITION, idx - 12)  # only joint angles have bounds
            self._bx_batches.append((ks, idx, lo[ks][:, idx], hi[ks][:, idx], bx))
            for k in ks:
                bx_labels[k] = bx
        self._row_batches = part.row_batches
        self._slack_table = None
        if self.penalties is not None:
            self._slack_table = soft_fields(self.penalties, dims, part.g_labels, bx_labels,
                                            part.bu_labels, data, self.stage_contact)
        self.last_sizes = (int(dims["nx"].sum() + dims["nu"].sum()), int(dims["ng"].sum()))
        qp_start = time.perf_counter()
        sol = self.solver.solve(dims, data)
        qp_time = time.perf_counter() - qp_start
        dX = sol.X[:, :self.ndx].copy()
        dX[0] = 0.0
        dU = np.zeros((N, self.nu))
        for ks, M, T, t in part.maps:
            dU[ks] = _mv(M, dX[ks]) + _mv(T, sol.U[ks, :T.shape[2]]) + t
        self._last_iterate = (sol.X, sol.U)
        return dX, dU, sol, qp_time

    def row_report(self, tol: float):
        """Rows of the last QP at HPIPM's last iterate: (violated, active), see
        :func:`~nao_locomotion.mpc.failure.rows_at_iterate`."""
        if self._last_iterate is None:
            return (), ()
        X, V = self._last_iterate
        return rows_at_iterate(self._row_batches, self._bx_batches, X[:, :self.ndx], V, tol)
