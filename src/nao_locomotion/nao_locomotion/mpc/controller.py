"""CentroidalMPC: the real-time iteration of the OCP, the API the ROS node wraps.

Each ``step(observation, t, schedule, command)``:

1. maps the estimate to x_0 = [A(q) v, q] of the reduced model,
2. shifts the previous plan by the elapsed nodes (warm start) and pins node 0 to x_0,
3. updates the stage parameters (references, contact flags, bounds) — the problem itself
   is built once in the constructor,
4. linearises dynamics, path rows and residuals at the plan (one compiled, mapped CasADi
   function), solves one structured Gauss-Newton QP with HPIPM and takes the full step
   (``sqp_iterations`` > 1 repeats 4 for a converged solution).

Failures (bad input, QP failure, non-finite plan) return ``ok=False`` with the previous plan
shifted; nothing raises out of ``step``.
"""

from __future__ import annotations

import subprocess
import time

import casadi as ca
import numpy as np
import pinocchio as pin

from nao_locomotion.gait.contact_schedule import ContactSchedule
from nao_locomotion.model import SOLE_FRAMES, joint_limits, load_robot_model
from nao_locomotion.mpc.compiled import BufferedFunction, compiled_map
from nao_locomotion.mpc.config import MpcConfig
from nao_locomotion.mpc.eliminated_qp import EliminatedQp
from nao_locomotion.mpc.kinematics import reduced_model
from nao_locomotion.mpc.ocp import CORNERS, CentroidalOcp, yaw_of
from nao_locomotion.mpc.references import ReferenceGenerator
from nao_locomotion.mpc.result import MpcResult, Observation
from nao_locomotion.mpc.standing_pose import balanced_standing_configuration
from nao_locomotion.mpc.structured_qp import StructuredQp

__all__ = ["CentroidalMPC", "MpcResult", "Observation"]


class CentroidalMPC:
    """Centroidal MPC of NAO (see the package docs for the OCP).

    Args:
        config: problem and solver settings.
        robot: the full NAO model (loaded if None).
        compile: generate C for the linearisation and compile it (cached under
            ``~/.cache/nao_mpc``); False evaluates it in CasADi's virtual machine.
    """

    def __init__(self, config: MpcConfig | None = None, robot=None, compile: bool = True):
        start = time.perf_counter()
        self.config = cfg = config or MpcConfig()
        self.robot = robot or load_robot_model()
        q_full = self.robot.nominal_configuration()
        self.model = reduced_model(self.robot.model, cfg.joints, q_full)
        self.data = self.model.createData()
        names = tuple(self.model.names[2:])
        self._full_q = [self.robot.q_index[n] for n in names]
        self._full_v = [self.robot.v_index[n] for n in names]
        limits = joint_limits(self.robot)
        sel = [self.robot.joint_names.index(n) for n in names]
        q_nominal = balanced_standing_configuration(
            self.model, np.r_[q_full[:7], q_full[self._full_q]], SOLE_FRAMES, CORNERS)
        bounds = (limits.lower[sel], limits.upper[sel], limits.velocity[sel])
        self.ocp = ocp = CentroidalOcp(cfg, self.model, q_nominal, bounds)
        self.joint_names = names
        N = cfg.horizon
        self._sources = (ocp.f_linearize, self._evaluation_function(),
                         self._geometry_function_of(ocp))
        self._lin = BufferedFunction(compiled_map(self._sources[0], N, compile))
        self._lin_terminal = BufferedFunction(ocp.f_linearize_terminal)
        self._add_map = ocp.f_add.map(N + 1)
        self._eval = BufferedFunction(compiled_map(self._sources[1], N, compile))
        self.qp = self._qp_solver(N)
        self._sole_fun = self._sole_function()
        self._geometry = BufferedFunction(compiled_map(self._sources[2], N + 1, compile))
        self._bounds_cache = {}
        self.references = self._reference_generator(q_nominal)
        self.startup_time = time.perf_counter() - start
        self.reset()

    # ---- construction helpers --------------------------------------------------------
    def _qp_solver(self, N):
        """The configured QP; the full one if HPIPM's C API cannot be set up (no gcc, …)."""
        cfg, ocp = self.config, self.ocp
        options = {"max_iter": cfg.qp_max_iter, "tol": cfg.qp_tol, "inf": cfg.bound_inf,
                   "mode": cfg.qp_mode}
        self.qp_note = cfg.qp_solver
        if cfg.qp_solver == "eliminated":
            try:
                return EliminatedQp(N, ocp.ndx, ocp.nu, ocp.ng, **options)
            except (OSError, subprocess.CalledProcessError) as exc:
                self.qp_note = f"structured (eliminated unavailable: {exc})"
        return StructuredQp(N, ocp.ndx, ocp.nu, ocp.ng, **options)

    def _sole_function(self) -> ca.Function:
        kin = self.ocp.kin
        rot = [kin.frame_placement(s)[0] for s in SOLE_FRAMES]
        pos = [kin.frame_placement(s)[1] for s in SOLE_FRAMES]
        return ca.Function("soles", [kin.q], [ca.horzcat(*rot), ca.horzcat(*pos)])

    def _evaluation_function(self) -> ca.Function:
        """Per stage: squared residual norm, dynamics gap (tangent) and path rows."""
        ocp = self.ocp
        x, xn = ca.SX.sym("x", ocp.nx), ca.SX.sym("xn", ocp.nx)
        u, p = ca.SX.sym("u", ocp.nu), ca.SX.sym("p", ocp.f_residual.size1_in(2))
        return ca.Function("evaluate", [x, u, xn, p], [
            ca.sumsqr(ocp.f_residual(x, u, p)), ocp.f_diff(ocp.f_step(x, u), xn),
            ocp.f_path(x, u, p)])

    def _geometry_function_of(self, ocp) -> ca.Function:
        """Per node: CoM, contact corners and sole rotations/origins (world) at q."""
        q = ocp.kin.q
        com, corners = ocp.dyn.f_points(q)
        rot = [ocp.kin.frame_placement(s)[0] for s in SOLE_FRAMES]
        pos = [ocp.kin.frame_placement(s)[1] for s in SOLE_FRAMES]
        return ca.Function("geometry", [q], [com, corners, ca.horzcat(*rot), ca.horzcat(*pos)])

    def compiled_functions(self) -> tuple[ca.Function, ...]:
        """The per-stage functions compiled to C (for ``build_cache``)."""
        return self._sources

    def _reference_generator(self, q_nominal) -> ReferenceGenerator:
        cfg = self.config
        pin.framesForwardKinematics(self.model, self.data, q_nominal)
        com = pin.centerOfMass(self.model, self.data, q_nominal)
        corners = np.array([pin.SE3(self.data.oMf[self.model.getFrameId(SOLE_FRAMES[0])])
                            .actInv(self.data.oMf[self.model.getFrameId(c)].translation)
                            for c in self.ocp.dyn.contact_frames[:4]])
        corner_centre = corners.mean(axis=0)[:2]
        sole_y = 0.5 * cfg.stance_width
        offsets = np.array([[-corner_centre[0], sole_y], [-corner_centre[0], -sole_y]])
        cmm = pin.computeCentroidalMap(self.model, self.data, q_nominal)
        yaw_inertia = float(cmm[5, 5])
        del com
        return ReferenceGenerator(
            self.ocp.mass, yaw_inertia, float(q_nominal[2]), offsets, corner_centre,
            cfg.foothold_window, cfg.capture_gain, cfg.com_reference_slack)

    # ---- API -------------------------------------------------------------------------
    def reset(self):
        """Forget the plan and the references (next step starts from the observation)."""
        self._X = None
        self._U = None
        self._t_plan = None
        self._last = None
        self.references.reset()

    def snapshot(self):
        """The controller's memory (plan, warm start, references), for :meth:`restore`."""
        ref = self.references.state
        ref = None if ref is None else type(ref)(ref.com_xy.copy(), ref.yaw, ref.t)
        return (self._X, self._U, self._t_plan, self._last, ref)

    def restore(self, snapshot):
        """Return to a :meth:`snapshot` (e.g. to solve one tick twice)."""
        self._X, self._U, self._t_plan, self._last, ref = snapshot
        self.references.state = None if ref is None else type(ref)(ref.com_xy.copy(), ref.yaw,
                                                                   ref.t)

    def standing_configuration(self, full: bool = True) -> np.ndarray:
        """The balanced standing pose the MPC regulates to (full or reduced model q)."""
        q_reduced = self.ocp.q_nominal
        if not full:
            return q_reduced.copy()
        q = self.robot.nominal_configuration()
        q[:7] = q_reduced[:7]
        q[self._full_q] = q_reduced[7:]
        return q

    def initial_state(self, observation: Observation) -> np.ndarray:
        """x_0 = [h_com = A(q) v, q] of the reduced model from a full or reduced estimate."""
        q = np.asarray(observation.q, dtype=float).ravel()
        v = np.asarray(observation.v, dtype=float).ravel()
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise ValueError("observation is not finite")
        if q.size == self.robot.nq and v.size == self.robot.nv:
            q = np.r_[q[:7], q[self._full_q]]
            v = np.r_[v[:6], v[self._full_v]]
        if q.size != self.model.nq or v.size != self.model.nv:
            raise ValueError(f"observation sizes q {q.size}, v {v.size} fit no model")
        norm = np.linalg.norm(q[3:7])
        if not 0.5 < norm < 1.5:
            raise ValueError(f"base quaternion norm {norm:.3f}")
        q[3:7] /= norm
        h = pin.computeCentroidalMap(self.model, self.data, q) @ v
        return np.r_[h, q]

    def step(self, observation: Observation, t: float, schedule: ContactSchedule,
             command=(0.0, 0.0, 0.0), sqp_iterations: int = 1) -> MpcResult:
        """One MPC tick at time t (s) from an estimate; never raises on bad data."""
        start = time.perf_counter()
        try:
            if schedule.horizon != self.config.horizon or abs(schedule.dt - self.config.dt) > 1e-9:
                raise ValueError(f"schedule N={schedule.horizon}, dt={schedule.dt} does not "
                                 f"match the MPC's N={self.config.horizon}, dt={self.config.dt}")
            command = np.asarray(command, dtype=float).ravel()
            if command.size != 3 or not np.all(np.isfinite(command)):
                raise ValueError(f"bad command {command}")
            x0 = self.initial_state(observation)
        except (ValueError, TypeError) as exc:
            return self._failure(t, f"bad input: {exc}", start)
        try:
            return self._solve(x0, t, schedule, command, sqp_iterations, start)
        except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
            return self._failure(t, f"solver error: {exc}", start)

    # ---- internals -------------------------------------------------------------------
    def _warm_start(self, x0, t, params):
        N = self.config.horizon
        if self._X is None:
            fz = np.repeat(params[:N, 24:26], self.ocp.nc // 2, axis=1)
            forces = np.zeros((self.ocp.nc, 3))
            U = np.zeros((N, self.ocp.nu))
            for k in range(N):
                forces[:, 2] = fz[k]
                U[k] = self.ocp.input_from_forces(np.zeros(self.ocp.nj), forces)
            return np.tile(x0, (N + 1, 1)), U
        # The previous plan read at the new node times (ticks need not be whole nodes).
        s = np.clip((t - self._t_plan) / self.config.dt + np.arange(N + 1), 0.0, N)
        lo = np.minimum(np.floor(s).astype(int), N - 1)
        w = (s - lo)[:, None]
        X = (1 - w) * self._X[lo] + w * self._X[lo + 1]
        X[:, 9:13] /= np.linalg.norm(X[:, 9:13], axis=1, keepdims=True)
        U = self._U[np.minimum(lo[:N], N - 1)].copy()
        X[0] = x0
        return X, U

    def _stage_bounds(self, schedule):
        """(lg, ug, lu, uu) of all stages for the schedule's contact flags, unshifted."""
        cache, rows = self._bounds_cache, []
        for k in range(self.config.horizon):
            # A gait repeats its (flags, swing velocity) pairs: look them up, exactly.
            key = (schedule.contact[k].tobytes(), schedule.swing_vz[k].tobytes())
            if key not in cache:
                if len(cache) > 4096:
                    cache.clear()
                cache[key] = self.ocp.stage_bounds(schedule.contact[k], schedule.swing_vz[k])
            rows.append(cache[key])
        return tuple(np.array(a) for a in zip(*rows, strict=True))

    def _bounds(self, stage_bounds, X, U_ref):
        ocp, N = self.ocp, self.config.horizon
        lg, ug, lu, uu = stage_bounds
        lx_raw, ux_raw = ocp.state_bounds()
        big = self.config.bound_inf
        lx = np.full((N + 1, ocp.ndx), -big)
        ux = np.full((N + 1, ocp.ndx), big)
        lx[:, 12:] = lx_raw[13:] - X[:, 13:]
        ux[:, 12:] = ux_raw[13:] - X[:, 13:]
        lx[0] = ux[0] = 0.0
        # Shift the finite bounds to the step; ±big keeps meaning "no bound".
        lu = np.where(np.abs(lu) >= big, lu, lu - U_ref)
        uu = np.where(np.abs(uu) >= big, uu, uu - U_ref)
        return lg, ug, lx, ux, lu, uu

    def _linearize(self, X, U, P):
        N = self.config.horizon
        out = self._lin(X[:N].T, U.T, X[1:].T, P[:N].T)
        blocks = {}
        for i, name in enumerate(self._lin.function.name_out()):
            rows = self._lin.function.size1_out(i)
            # Column-major (rows, N * cols) -> (N, rows, cols).
            blocks[name] = out[i].reshape(N, -1, rows).transpose(0, 2, 1).copy()
        for name in ("b", "c", "qx", "qu", "cost"):
            blocks[name] = blocks[name].reshape(N, -1)
        q_n, qx_n, cost_n = self._lin_terminal(X[N], P[N])
        ndx = self.ocp.ndx
        blocks["Q"] = np.concatenate([blocks["Q"], q_n.reshape(1, ndx, ndx)], axis=0)
        blocks["qx"] = np.vstack([blocks["qx"], qx_n])
        cost = float(blocks["cost"].sum() + cost_n[0])
        return blocks, cost

    def _solve(self, x0, t, schedule, command, sqp_iterations, start):
        cfg = self.config
        quat = x0[9:13]
        rot, pos = (np.asarray(a) for a in self._sole_fun(x0[6:]))
        sole_yaws = np.array([np.arctan2(rot[1, 3 * f], rot[0, 3 * f]) for f in range(2)])
        com, _ = self.ocp.dyn.f_points(x0[6:])
        com = np.asarray(com).ravel()
        params = self.references.update(t, schedule, command, com, x0[0:3] / self.ocp.mass,
                                        yaw_of(quat), (pos.T, sole_yaws))
        X, U = self._warm_start(x0, t, params)
        stage_bounds = self._stage_bounds(schedule)
        iterations = 0
        timing = dict.fromkeys(("linearize_time", "qp_time", "qp_total_time"), 0.0)
        for _ in range(max(1, sqp_iterations)):
            lin_start = time.perf_counter()
            blocks, _ = self._linearize(X, U, params)
            timing["linearize_time"] += time.perf_counter() - lin_start
            lg, ug, lx, ux, lu, uu = self._bounds(stage_bounds, X, U)
            sol = self.qp.solve_stages(blocks, lx, ux, lu, uu, lg, ug)
            iterations += sol.iterations
            timing["qp_time"] += sol.solve_time
            timing["qp_total_time"] += sol.total_time
            if not sol.success:
                return self._failure(t, f"failed: QP {sol.status}", start, iterations)
            X = np.asarray(self._add_map(X.T, sol.dx.T)).T
            U = U + sol.du
            if max(np.max(np.abs(sol.dx)), np.max(np.abs(sol.du))) < 1e-9:
                break
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(U))):
            return self._failure(t, "failed: non-finite plan", start, iterations)
        self._X, self._U, self._t_plan = X, U, t
        self._schedule, self._params = schedule, params
        result = self._result(t, X, U, params, stage_bounds, "ok", True, iterations, start)
        result.extras.update(timing)
        self._last = result
        del cfg
        return result

    def evaluate(self, X, U, params, schedule):
        """(cost, max constraint violation) of a plan for given stage parameters.

        ``schedule`` is a ContactSchedule or the stage bounds already derived from one.
        """
        N = self.config.horizon
        if isinstance(schedule, ContactSchedule):
            schedule = self._stage_bounds(schedule)
        residuals, gaps, rows = self._eval(X[:N].T, U.T, X[1:].T, params[:N].T)
        terminal = np.asarray(self.ocp.f_terminal(X[N], params[N]))
        cost = float(np.sum(residuals) + np.sum(terminal**2))
        rows = rows.reshape(N, -1)
        lg, ug, lx, ux, lu, uu = self._bounds(schedule, X, np.zeros_like(U))
        viol = [np.abs(gaps).max(), np.max(rows - ug, initial=0.0),
                np.max(lg - rows, initial=0.0),
                np.max(U - uu, initial=0.0), np.max(lu - U, initial=0.0),
                np.max(lx[1:, 12:], initial=0.0), np.max(-ux[1:, 12:], initial=0.0)]
        return cost, float(max(viol))

    def _result(self, t, X, U, params, schedule, status, ok, iterations, start):
        N, nj, nc = self.config.horizon, self.ocp.nj, self.ocp.nc
        cost, violation = self.evaluate(X, U, params, schedule)
        com, corners, rot, pos = self._geometry(X[:, 6:].T)
        coms = com.reshape(N + 1, 3).copy()
        corners = corners.reshape(N + 1, nc, 3)[:N]  # (N, nc, 3)
        rot = rot.reshape(N + 1, 2, 3, 3)[:N].transpose(3, 0, 1, 2)  # [row, node, sole, col]
        pos = pos.reshape(N + 1, 2, 3)[:N]  # (N, 2, 3)
        forces = self.ocp.corner_forces(U)
        wrenches = np.zeros((N, 2, 6))
        per_foot = nc // 2
        for f in range(2):
            fc = forces[:, f * per_foot:(f + 1) * per_foot]
            lever = corners[:, f * per_foot:(f + 1) * per_foot] - pos[:, f, None]
            r_t = rot[:, :, f].transpose(1, 2, 0)  # (N, col, row) = R^T
            wrenches[:, f, :3] = np.einsum("kij,kj->ki", r_t, fc.sum(axis=1))
            wrenches[:, f, 3:] = np.einsum("kij,kj->ki", r_t, np.cross(lever, fc).sum(axis=1))
        return MpcResult(
            ok=ok, status=status, t0=t, dt=self.config.dt,
            solve_time=time.perf_counter() - start, qp_iterations=iterations, cost=cost,
            constraint_violation=violation, joint_names=self.joint_names, q=X[:, 6:].copy(),
            joint_velocities=U[:, :nj].copy(), corner_forces=forces.copy(),
            sole_wrenches=wrenches, com=coms, momentum=X[:, :6].copy(),
            footholds=self.references.footholds.copy()
            if hasattr(self.references, "footholds") else np.full((2, 3), np.nan))

    def _failure(self, t, reason, start, iterations=0) -> MpcResult:
        """The previous plan shifted to t (or an empty hold) flagged as failed."""
        last = self._last
        if last is None:
            nj, nc, N = self.ocp.nj, self.ocp.nc, self.config.horizon
            q = np.tile(self.ocp.q_nominal, (N + 1, 1))
            return MpcResult(False, reason, t, self.config.dt, time.perf_counter() - start,
                             iterations, float("nan"), float("nan"), self.joint_names, q,
                             np.zeros((N, nj)), np.zeros((N, nc, 3)), np.zeros((N, 2, 6)),
                             np.full((N + 1, 3), np.nan), np.zeros((N + 1, 6)),
                             np.full((2, 3), np.nan))
        shift = min(max(round((t - last.t0) / last.dt), 0), self.config.horizon)

        def shifted(a):
            return np.concatenate([a[shift:], np.repeat(a[-1:], shift, axis=0)], axis=0)

        return MpcResult(False, reason, t, last.dt, time.perf_counter() - start, iterations,
                         last.cost, last.constraint_violation, last.joint_names, shifted(last.q),
                         shifted(last.joint_velocities), shifted(last.corner_forces),
                         shifted(last.sole_wrenches), shifted(last.com), shifted(last.momentum),
                         last.footholds)
