"""CentroidalMPC: the real-time iteration of the OCP, the API the ROS node wraps.

Each ``step(observation, t, schedule, command)``:

1. maps the estimate to x_0 = [A(q) v, q] of the reduced model,
2. shifts the previous plan by the elapsed nodes (warm start) and pins node 0 to x_0,
3. updates the stage parameters (references, contact flags, bounds) — the problem itself
   is built once in the constructor,
4. linearises dynamics, path rows and residuals at the plan (one compiled, mapped CasADi
   function), solves one structured Gauss-Newton QP with HPIPM and takes the full step
   (``sqp_iterations`` > 1 repeats 4 for a converged solution).

A caller that calls :meth:`CentroidalMPC.prepare` once a plan is sent (the tick's
``real_time_iteration``) splits each tick: 2–4 run for the next tick before its estimate
arrives, and the tick itself redoes only what the estimate and the schedule change
(:mod:`~nao_locomotion.mpc.preparation`).

Failures (bad input, QP failure, non-finite plan) return ``ok=False`` with the previous plan
shifted and a cause (:mod:`~nao_locomotion.mpc.failure`); nothing raises out of ``step``.
With ``soft_constraints`` the rows a measured state can violate carry exact L1 slacks
(:mod:`~nao_locomotion.mpc.soft_constraints`) and the estimate's joint angles are projected
into their limits, so the QP is feasible from any finite state; the result reports the
slacks. The parts: :mod:`~nao_locomotion.mpc.warm_start`
(2), :mod:`~nao_locomotion.mpc.references` and :mod:`~nao_locomotion.mpc.stage_bounds` (3),
:mod:`~nao_locomotion.mpc.linearization` and :mod:`~nao_locomotion.mpc.eliminated_qp` (4,
the QPs from :mod:`~nao_locomotion.mpc.qp_setup`), :mod:`~nao_locomotion.mpc.plan_assembly`
(the result and the fallbacks).
"""

from __future__ import annotations

import time

import casadi as ca
import numpy as np
import pinocchio as pin

from nao_locomotion.gait.contact_schedule import ContactSchedule, align_schedule
from nao_locomotion.model import SOLE_FRAMES, joint_limits, load_robot_model
from nao_locomotion.mpc.capture_growth import CaptureGrowth
from nao_locomotion.mpc.compiled import BufferedFunction
from nao_locomotion.mpc.config import MpcConfig
from nao_locomotion.mpc.eliminated_qp import EliminatedQp
from nao_locomotion.mpc.failure import VIOLATION_TOL, NonFiniteDataError, qp_cause, row_names
from nao_locomotion.mpc.kinematics import reduced_model
from nao_locomotion.mpc.linearization import Linearization
from nao_locomotion.mpc.ocp import CORNERS, CentroidalOcp, yaw_of
from nao_locomotion.mpc.plan_assembly import PlanAssembler
from nao_locomotion.mpc.preparation import Preparation, copy_reference_state
from nao_locomotion.mpc.qp_setup import build_qps
from nao_locomotion.mpc.references import ReferenceGenerator
from nao_locomotion.mpc.result import MpcResult, Observation
from nao_locomotion.mpc.stage_bounds import StageBounds
from nao_locomotion.mpc.standing_pose import balanced_standing_configuration
from nao_locomotion.mpc.warm_start import shifted_plan, standing_guess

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
        N = cfg.horizon_nodes
        self.linearization = Linearization(ocp, N, compile)
        self._add = BufferedFunction(ocp.f_add.map(N + 1))
        qps = build_qps(cfg, ocp, N)
        self.qp, self.qp_note, self.penalties = qps.qp, qps.note, qps.penalties
        self._hard_qp, self._diagnostic_qp = qps.hard, qps.diagnostic
        self.bounds = StageBounds(ocp, N, cfg.bound_inf)
        self.assembler = PlanAssembler(ocp, cfg, names, self.bounds, compile)
        self.references = self._reference_generator(q_nominal)
        self.startup_time = time.perf_counter() - start
        self.reset()

    # ---- construction helpers --------------------------------------------------------
    def compiled_functions(self) -> tuple[ca.Function, ...]:
        """The per-stage functions compiled to C (for ``build_cache``)."""
        return (self.ocp.f_linearize, *self.assembler.sources)

    def _reference_generator(self, q_nominal) -> ReferenceGenerator:
        cfg = self.config
        outline = self.ocp.sole_outline
        corner_centre = outline.mean(axis=0)
        sole_y = 0.5 * cfg.stance_width
        offsets = np.array([[-corner_centre[0], sole_y], [-corner_centre[0], -sole_y]])
        cmm = pin.computeCentroidalMap(self.model, self.data, q_nominal)
        yaw_inertia = float(cmm[5, 5])
        return ReferenceGenerator(
            self.ocp.mass, yaw_inertia, float(q_nominal[2]), offsets, corner_centre,
            toe_length=float(outline[:, 0].max()), foothold_window=cfg.foothold_window,
            capture_gain=cfg.capture_gain, capture_position_gain=cfg.capture_position_gain,
            position_mean_time=cfg.capture_position_mean_time,
            position_sway_time=cfg.capture_position_sway_time, slack=cfg.com_reference_slack,
            yaw_slack=cfg.yaw_reference_slack, relax_time=cfg.com_relax_time,
            max_step_length=cfg.max_step_length, min_width_fraction=cfg.min_width_fraction,
            max_extra_width=cfg.max_extra_width, max_foot_yaw=cfg.max_foot_yaw,
            z_gain=cfg.swing_z_gain, tilt_gain=cfg.swing_tilt_gain,
            node0_height=cfg.node0_height_correction, node0_tilt=cfg.node0_tilt_correction,
            side_step_lead=cfg.side_step_lead,
            side_momentum_weights=(cfg.w_linear_momentum, cfg.w_lateral_momentum),
            side_momentum_speed=cfg.lateral_momentum_speed,
            arm_velocity_weights=(cfg.w_arm_velocity, cfg.w_arm_velocity_walking),
            arm_swing_speed=cfg.arm_swing_speed,
            growth=CaptureGrowth(cfg.capture_growth_gain, cfg.capture_growth_deadband,
                                 cfg.capture_growth_max, cfg.capture_growth_bias_time,
                                 cfg.capture_growth_sway_time, cfg.capture_growth_trigger,
                                 cfg.capture_growth_onset, cfg.capture_growth_hold,
                                 cfg.capture_growth_decay)
            if cfg.capture_growth_gain > 0.0 else None, floor_time=cfg.floor_time,
            path_weight=cfg.swing_path_weight, path_lift=cfg.swing_path_lift,
            path_side_speed=cfg.swing_path_side_speed,
            clearance=cfg.w_sole_clearance > 0.0)

    # ---- API -------------------------------------------------------------------------
    def reset(self):
        """Forget the plan and the references (next step starts from the observation)."""
        self._X = None
        self._U = None
        self._t_plan = None
        self._last = None
        self._contact = None
        self._prep: Preparation | None = None
        self._last_command: np.ndarray | None = None  # of the last plan
        self.references.reset()

    def snapshot(self):
        """The controller's memory (plan, warm start, references), for :meth:`restore`."""
        return (self._X, self._U, self._t_plan, self._last,
                copy_reference_state(self.references.state), self._prep, self._last_command)

    def restore(self, snapshot):
        """Return to a :meth:`snapshot` (e.g. to solve one tick twice)."""
        self._X, self._U, self._t_plan, self._last, ref, self._prep, self._last_command = snapshot
        self.references.state = copy_reference_state(ref)

    def standing_configuration(self, full: bool = True) -> np.ndarray:
        """The balanced standing pose the MPC regulates to (full or reduced model q)."""
        q_reduced = self.ocp.q_nominal
        if not full:
            return q_reduced.copy()
        q = self.robot.nominal_configuration()
        q[:7] = q_reduced[:7]
        q[self._full_q] = q_reduced[7:]
        return q

    def full_observation(self, q: np.ndarray, v: np.ndarray) -> Observation:
        """The full-model Observation of a reduced-model (q, v): the joints the MPC does
        not move at their standing angle, still."""
        q_full = self.standing_configuration()
        q_full[:7] = q[:7]
        q_full[self._full_q] = q[7:]
        v_full = np.zeros(self.robot.nv)
        v_full[:6] = v[:6]
        v_full[self._full_v] = v[6:]
        return Observation(q_full, v_full)

    @property
    def plan(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(X (N+1, nx), U (N, nu), stage parameters (N+1, N_PARAM)) of the last solved
        tick, the next tick's warm start; None before one (or after :meth:`reset`)."""
        if self._X is None or self._U is None:
            return None
        return self._X, self._U, self._params

    def initial_state(self, observation: Observation) -> np.ndarray:
        """x_0 = [h_com = A(q) v, q] of the reduced model from a full or reduced estimate."""
        q = np.asarray(observation.q, dtype=float).ravel()
        v = np.asarray(observation.v, dtype=float).ravel()
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise NonFiniteDataError("observation is not finite")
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
            cfg = self.config
            if schedule.horizon != cfg.horizon_nodes or abs(schedule.dt - cfg.horizon_dt) > 1e-9:
                raise ValueError(f"schedule N={schedule.horizon}, dt={schedule.dt} does not "
                                 f"match the MPC's N={cfg.horizon_nodes}, dt={cfg.horizon_dt}")
            command = np.asarray(command, dtype=float).ravel()
            if command.size != 3:
                raise ValueError(f"bad command {command}")
            if not np.all(np.isfinite(command)):
                raise NonFiniteDataError(f"command {command} is not finite")
            x0 = self.initial_state(observation)
        except (ValueError, TypeError) as exc:
            cause = "non_finite_data" if isinstance(exc, NonFiniteDataError) else "bad_input"
            return self._failure(t, f"bad input: {exc}", start, cause=cause)
        try:
            return self._solve(x0, t, schedule, command, sqp_iterations, start)
        except (RuntimeError, ValueError, np.linalg.LinAlgError) as exc:
            return self._failure(t, f"solver error: {exc}", start, cause="solver_error")

    # ---- internals -------------------------------------------------------------------
    def _warm_start(self, x0, t, params):
        if self._X is None or self._U is None:
            return standing_guess(self.ocp, x0, params, self.config.horizon_nodes)
        return shifted_plan(self._X, self._U, t - self._t_plan, self.config.horizon_dt, x0)

    def _projected(self, x0):
        """(x0 with its joint angles in their limits, the largest move (rad))."""
        qj = x0[13:]
        inside = np.clip(qj, self.ocp.joint_lower, self.ocp.joint_upper)
        x0 = x0.copy()
        x0[13:] = inside
        return x0, float(np.max(np.abs(inside - qj), initial=0.0))

    def _qp_failure(self, t, sol, blocks, bounds, x0, start, iterations):
        """The flagged fallback of a failed QP, with its cause and rows."""
        violated, active = (self.qp.row_report(VIOLATION_TOL) if hasattr(self.qp, "row_report")
                            else ((), ()))
        reach = self.config.horizon_dt * self.ocp.joint_velocity
        if not all(np.all(np.isfinite(b)) for b in (*blocks.values(), *bounds)):
            cause = "non_finite_data"
        elif np.any((x0[13:] < self.ocp.joint_lower - reach)
                    | (x0[13:] > self.ocp.joint_upper + reach)):
            cause = "state_outside_joint_limits"
        else:
            slack_rows = ()
            if self._diagnostic_qp is not None:
                again = self._diagnostic_qp.solve_stages(blocks, *bounds)
                slack_rows = again.slack_rows if again.success else ()
            cause = qp_cause(sol.code, slack_rows, self._contact)
        return self._failure(t, f"failed: {cause} ({sol.status})", start, iterations, cause,
                             violated, active)

    def _measurement(self, x0):
        """(com, com velocity, yaw, soles) of x0 that the references are made from."""
        com, _, rot, pos = self.assembler.node_geometry(x0[6:])
        rot, pos = rot.reshape(2, 3, 3), pos.reshape(2, 3)  # rot[sole] = R^T
        sole_yaws = np.arctan2(rot[:, 0, 1], rot[:, 0, 0])
        return (np.array(com).ravel(), x0[0:3] / self.ocp.mass, yaw_of(x0[9:13]),
                (pos.copy(), sole_yaws, rot[:, 2, :].copy()))

    def _qps(self):
        return [qp for qp in (self._hard_qp, self.qp) if qp is not None]

    def prepare(self, t: float) -> float:
        """Preparation phase of the tick at ``t`` (s) from the last plan (see
        :mod:`~nao_locomotion.mpc.preparation`): call it once the plan is sent. Does
        nothing before a plan, or with the full QP (``qp_solver: structured``). Returns
        its wall time (s)."""
        self._prep = None
        cfg, refs = self.config, self.references
        if (self._X is None or self._U is None
                or self._t_plan is None or self._last_command is None
                or not all(isinstance(qp, EliminatedQp) for qp in self._qps())):
            return 0.0
        start = time.perf_counter()
        before = copy_reference_state(refs.state)
        try:
            schedule = align_schedule(self._schedule, t, cfg.horizon_dt, cfg.horizon_nodes)
            X, U = shifted_plan(self._X, self._U, t - self._t_plan, cfg.horizon_dt, None)
            # The state the plan predicts at t, as the references' estimate: the last one
            # would put a CoM reference held within its slack one tick behind.
            command, measurement = self._last_command, self._measurement(X[0])
            params = refs.stage_references(t, schedule, command, *measurement)
            after, footholds = copy_reference_state(refs.state), refs.footholds.copy()
            blocks, _ = self.linearization.horizon(X, U, params)
            stage_bounds = self.bounds.of_schedule(schedule)
            lg, ug, _, _, lu, uu = self.bounds.for_step(stage_bounds, X, U)
            stages = np.r_[False, np.ones(cfg.horizon_nodes - 1, bool), False]
            # Only the first QP's: elastic, the slacked one is needed on ~1 % of the ticks
            # and is then reduced in full (preparing it too doubled the elimination).
            first = self._qps()[0]
            reductions = {id(first): first.prepare(blocks, lu, uu, lg, ug, stages)}
        except (RuntimeError, ValueError, np.linalg.LinAlgError):
            return time.perf_counter() - start  # the tick is then solved in full
        finally:
            refs.state = copy_reference_state(before)
        self._prep = Preparation(t, X, U, schedule, params, stage_bounds, blocks, reductions,
                                 (before, after), footholds, command, measurement)
        self._prep.time = time.perf_counter() - start
        return self._prep.time

    def _prepared_tick(self, x0, t, schedule, measurement, sqp_iterations):
        """(params, X, U, stage bounds, blocks, prepared reductions, preparation time,
        stages redone) of a tick that uses the preparation, or None (then it is solved in
        full). Its references are those of the prepared time, which is t to within
        ``TIME_TOL``."""
        prep, self._prep = self._prep, None
        if prep is None or not prep.matches(t, sqp_iterations):
            return None
        refs = self.references
        stage_bounds = prep.stage_bounds
        if prep.expected(schedule):
            params = prep.params.copy()
            redo, terminal = np.zeros(len(params), bool), False
            redo[0] = True
            refs.state, refs.footholds = copy_reference_state(prep.reference_states[1]), \
                prep.footholds.copy()
        else:
            refs.state = copy_reference_state(prep.reference_states[0])
            params = refs.stage_references(prep.t, schedule, prep.command, *prep.measurement)
            redo, terminal = prep.changed_stages(params)
            stage_bounds = self.bounds.of_schedule(schedule)
        soles = measurement[3]
        refs.node0_feedback(params[0], soles[0], soles[2])
        X = prep.X.copy()
        X[0] = x0
        blocks = prep.blocks
        if prep.per_stage(redo):
            self.linearization.stages(blocks, X, prep.U, params, redo, terminal)
        else:  # (the unchanged stages come out as prepared)
            blocks, _ = self.linearization.horizon(X, prep.U, params)
        parts = {key: part.without(redo) for key, part in prep.reductions.items()}
        return params, X, prep.U, stage_bounds, blocks, parts, prep.time, int(redo.sum())

    def _solve(self, x0, t, schedule, command, sqp_iterations, start):
        projection = 0.0
        if self.config.soft_constraints:
            x0, projection = self._projected(x0)
        measurement = self._measurement(x0)
        prepared = self._prepared_tick(x0, t, schedule, measurement, sqp_iterations)
        parts: dict = {}
        prepare_time, redone = 0.0, 0
        if prepared is not None:
            params, X, U, stage_bounds, blocks, parts, prepare_time, redone = prepared
        else:
            params = self.references.update(t, schedule, command, *measurement)
            X, U = self._warm_start(x0, t, params)
            stage_bounds = self.bounds.of_schedule(schedule)
        self._contact = schedule.contact
        for qp in (self.qp, self._diagnostic_qp):
            if isinstance(qp, EliminatedQp):
                qp.stage_contact = schedule.contact
        iterations = 0
        timing = dict.fromkeys(("linearize_time", "qp_time", "qp_total_time"), 0.0)
        for _ in range(max(1, sqp_iterations)):
            lin_start = time.perf_counter()
            if not parts:
                blocks, _ = self.linearization.horizon(X, U, params)
            timing["linearize_time"] += time.perf_counter() - lin_start
            lg, ug, lx, ux, lu, uu = self.bounds.for_step(stage_bounds, X, U)
            for qp in self._qps():  # (elastic: the slacks only if needed)
                part = parts.get(id(qp))  # (the full QP takes no reduction)
                sol = (qp.solve_stages(blocks, lx, ux, lu, uu, lg, ug) if part is None
                       else qp.solve_stages(blocks, lx, ux, lu, uu, lg, ug, part))
                iterations += sol.iterations
                timing["qp_time"] += sol.solve_time
                timing["qp_total_time"] += sol.total_time
                if sol.success:
                    break
            if not sol.success:
                return self._qp_failure(t, sol, blocks, (lx, ux, lu, uu, lg, ug), x0, start,
                                        iterations)
            if sol.slack > self.config.slack_limit:  # a plan far off the seed's constraints
                return self._failure(t, f"failed: excessive_slack ({sol.slack:.3g})", start,
                                     iterations, "excessive_slack", sol.slack_rows)
            X = self._add(X.T, sol.dx.T)[0].reshape(-1, self.ocp.nx).copy()
            U = U + sol.du
            parts = {}
            if max(np.max(np.abs(sol.dx)), np.max(np.abs(sol.du))) < 1e-9:
                break
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(U))):
            return self._failure(t, "failed: non-finite plan", start, iterations,
                                 "non_finite_plan")
        self._X, self._U, self._t_plan = X, U, t
        self._schedule, self._params = schedule, params
        self._last_command = command
        footholds = getattr(self.references, "footholds", np.full((2, 3), np.nan)).copy()
        result = self.assembler.result(t, X, U, params, stage_bounds, iterations, start,
                                       footholds)
        result.extras.update(timing, qp_accepted=sol.accepted, prepared=prepared is not None,
                             prepare_time=prepare_time, redone_stages=redone)
        if sol.accepted:
            result.status = f"ok: last iterate accepted ({sol.status.split(' (')[0]})"
        result.slack, result.projection = sol.slack, projection
        result.slack_rows = row_names(sol.slack_rows, self.joint_names, self._contact)
        self._last = result
        return result

    def evaluate(self, X, U, params, schedule):
        """(cost, max constraint violation) of a plan for given stage parameters.

        ``schedule`` is a ContactSchedule or the stage bounds already derived from one.
        """
        if isinstance(schedule, ContactSchedule):
            schedule = self.bounds.of_schedule(schedule)
        return self.assembler.evaluate(X, U, params, schedule)

    def _failure(self, t, reason, start, iterations=0, cause="", violated=(),
                 active=()) -> MpcResult:
        """The previous plan shifted to t (or an empty hold) flagged as failed."""
        result = self.assembler.failure(t, reason, start, self._last, iterations)
        result.cause = cause
        result.violated_rows = row_names(violated, self.joint_names, self._contact)
        result.active_rows = row_names(active, self.joint_names, self._contact)
        return result
