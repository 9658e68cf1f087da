"""The eliminated QP (HPIPM C API) against the full OCP QP (CasADi's HPIPM) on real QPs."""

import numpy as np
import pytest
from schedules import single_step

from nao_locomotion.model import load_robot_model
from nao_locomotion.mpc import CentroidalMPC, MpcConfig, Observation
from nao_locomotion.mpc.eliminated_qp import EliminatedQp, equality_factors
from nao_locomotion.mpc.hpipm_library import HASWELL_DIR, casadi_dir, haswell_available
from nao_locomotion.mpc.hpipm_ocp import HpipmOcpSolver
from nao_locomotion.mpc.structured_qp import StructuredQp

N, DT = 25, 0.02


@pytest.fixture(scope="module")
def qps():
    """Gauss-Newton QPs of a stepping tick: the first from rest, then the converging ones."""
    # The seed's hard QP (the default solves it first, through another QP object).
    mpc = CentroidalMPC(MpcConfig(horizon_nodes=N, horizon_dt=DT, soft_constraints=False),
                        load_robot_model())
    captured = []
    solve = mpc.qp.solve_stages

    def capture(blocks, *bounds):
        # The blocks view the linearisation's buffers, which the next iteration overwrites.
        captured.append(({k: v.copy() for k, v in blocks.items()}, *bounds))
        return solve(blocks, *bounds)

    mpc.qp.solve_stages = capture
    q = mpc.standing_configuration()
    q[2] -= 0.004
    v = np.zeros(mpc.robot.nv)
    v[0] = 0.05
    result = mpc.step(Observation(q, v), 0.0, single_step(0.0, N, DT, start=3, length=12),
                      sqp_iterations=3)
    assert result.ok, result.status
    assert len(captured) == 3
    return mpc.ocp, captured


def reference(ocp):
    return StructuredQp(N, ocp.ndx, ocp.nu, ocp.ng, max_iter=200, tol=1e-9, mode="robust")


@pytest.mark.parametrize("lazy", [False, True])
def test_eliminated_qp_has_the_full_qps_solution(qps, lazy):
    ocp, captured = qps
    ref = reference(ocp)
    eliminated = EliminatedQp(N, ocp.ndx, ocp.nu, ocp.ng, tol=1e-9, max_iter=100,
                              lazy_input_rows=lazy)
    for args in captured:
        full, reduced = ref.solve_stages(*args), eliminated.solve_stages(*args)
        assert full.success and reduced.success, (full.status, reduced.status)
        np.testing.assert_allclose(reduced.dx, full.dx, atol=1e-6)
        np.testing.assert_allclose(reduced.du[:, :ocp.nj], full.du[:, :ocp.nj], atol=1e-5)
        # Multipliers of the friction-pyramid edges (N per unit edge): looser.
        np.testing.assert_allclose(reduced.du[:, ocp.nj:], full.du[:, ocp.nj:], atol=1e-3)
    # Double support: no joint velocity left; single support: 3 per stage, plus stance λ.
    assert eliminated.last_sizes[0] < 0.75 * eliminated.nz


@pytest.mark.parametrize("prepared_stages", ["1..N-1", "even"])
def test_a_prepared_reduction_merged_with_the_rest_has_the_full_qps_solution(
        qps, prepared_stages):
    """The real-time iteration reduces some stages ahead and the others at the solve: the
    merged QP is the full one (its batches differ: another factorisation per batch)."""
    ocp, captured = qps
    ref = reference(ocp)
    eliminated = EliminatedQp(N, ocp.ndx, ocp.nu, ocp.ng, tol=1e-9, max_iter=100)
    stages = np.zeros(N + 1, bool)
    if prepared_stages == "even":
        stages[0:N:2] = True
    else:
        stages[1:N] = True
    for blocks, lx, ux, lu, uu, lg, ug in captured:
        part = eliminated.prepare(blocks, lu, uu, lg, ug, stages)
        assert np.all(part.dims["nu"][~stages] == 0) and np.all(part.dims["nu"][stages] > 0)
        full = ref.solve_stages(blocks, lx, ux, lu, uu, lg, ug)
        merged = eliminated.solve_stages(blocks, lx, ux, lu, uu, lg, ug, prepared=part)
        assert full.success and merged.success, (full.status, merged.status)
        np.testing.assert_allclose(merged.dx, full.dx, atol=1e-6)
        np.testing.assert_allclose(merged.du[:, :ocp.nj], full.du[:, :ocp.nj], atol=1e-5)
        np.testing.assert_allclose(merged.du[:, ocp.nj:], full.du[:, ocp.nj:], atol=1e-3)
        # A part less some stages, those reduced at the solve instead: the same QP.
        drop = np.zeros(N + 1, bool)
        drop[np.flatnonzero(stages)[:3]] = True
        again = eliminated.solve_stages(blocks, lx, ux, lu, uu, lg, ug,
                                        prepared=part.without(drop))
        np.testing.assert_allclose(again.dx, merged.dx, atol=1e-8)
        np.testing.assert_allclose(again.du, merged.du, atol=1e-6)


def test_lazy_joint_velocity_rows_are_exact_when_limits_bind(qps):
    ocp, captured = qps
    blocks, lx, ux, lu, uu, lg, ug = captured[0]
    free = reference(ocp).solve_stages(*captured[0])
    # Joint velocity steps limited to 60 % of the free step's peak from node 1 on (node 0's
    # velocities are fixed by the measured state in double support), so some limits bind.
    limit = 0.6 * np.abs(free.du[1:, :ocp.nj]).max()
    lu, uu = lu.copy(), uu.copy()
    lu[1:, :ocp.nj] = np.maximum(lu[1:, :ocp.nj], -limit)
    uu[1:, :ocp.nj] = np.minimum(uu[1:, :ocp.nj], limit)
    args = (blocks, lx, ux, lu, uu, lg, ug)
    full = reference(ocp).solve_stages(*args)
    lazy = EliminatedQp(N, ocp.ndx, ocp.nu, ocp.ng, tol=1e-9, max_iter=100,
                        lazy_input_rows=True)
    reduced = lazy.solve_stages(*args)
    assert full.success and reduced.success, (full.status, reduced.status)
    assert lazy.resolves >= 1  # the step without the rows broke a limit
    assert np.abs(full.du[1:, :ocp.nj]).max() == pytest.approx(limit, rel=1e-4)
    np.testing.assert_allclose(reduced.du[:, :ocp.nj], full.du[:, :ocp.nj], atol=1e-5)
    np.testing.assert_allclose(reduced.dx, full.dx, atol=1e-6)


@pytest.mark.skipif(not haswell_available(), reason="AVX2 HPIPM not installed (build_cache)")
def test_avx2_and_generic_hpipm_builds_agree_in_one_process(qps):
    ocp, captured = qps
    builds = [EliminatedQp(N, ocp.ndx, ocp.nu, ocp.ng, tol=1e-9, max_iter=100)
              for _ in range(2)]
    builds[0].solver = HpipmOcpSolver(N, tol=1e-9, max_iter=100, directory=HASWELL_DIR)
    builds[1].solver = HpipmOcpSolver(N, tol=1e-9, max_iter=100, directory=casadi_dir())
    for args in captured:
        fast, generic = (b.solve_stages(*args) for b in builds)
        assert fast.success and generic.success
        np.testing.assert_allclose(fast.dx, generic.dx, atol=1e-7)


def test_equality_factors_match_the_svd_and_fall_back_on_rank_loss():
    rng = np.random.default_rng(1)
    full = rng.normal(size=(6, 9, 12))
    deficient = full.copy()
    deficient[2, 8] = deficient[2, 0] - 2.0 * deficient[2, 3]  # one stage loses a row
    for De in (full, deficient):
        parts = list(equality_factors(De, 1e-9))
        covered = np.zeros(len(De), int)
        for sel, (P, V0, left) in parts:
            covered += sel
            A = De[sel]
            np.testing.assert_allclose(P, np.linalg.pinv(A, rcond=1e-9), atol=1e-10)
            rank = V0.shape[1] - V0.shape[2]
            assert rank == np.linalg.matrix_rank(A[0]) and left.shape[1] == A.shape[1] - rank
            np.testing.assert_allclose(A @ V0, 0.0, atol=1e-12)  # null space, orthonormal
            np.testing.assert_allclose(np.swapaxes(V0, 1, 2) @ V0,
                                       np.broadcast_to(np.eye(V0.shape[2]), V0.shape[:1]
                                                       + (V0.shape[2],) * 2), atol=1e-12)
            np.testing.assert_allclose(left @ A, 0.0, atol=1e-12)  # rows no input reaches
        np.testing.assert_array_equal(covered, 1)
    assert len(list(equality_factors(deficient, 1e-9))) == 2  # ranks 9 and 8 apart
