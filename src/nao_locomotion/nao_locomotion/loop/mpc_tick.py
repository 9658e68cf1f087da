"""One tick of the centroidal MPC, ROS-free: what ``centroidal_mpc`` and StackLoop both run.

From the newest inputs at the tick time t (s, clock in use: the stamp of the estimate
answered) a tick either plans or commands a safe posture, in this order:

* no estimate yet → the balanced standing pose with the weight split over both soles;
* a stale estimate (older than ``estimate_timeout`` on the clock and, where given, on the
  wall clock) → no command at all: the robot's onboard fallback (the low level's
  watchdog) finishes a step and stands, which a standing pose sent mid-swing would not;
* an estimated tilt beyond ``fall_tilt`` → fallen: the measured posture, zero wrenches;
* stale joint states → no command either (the MPC never extrapolates);
* a schedule older than ``schedule_timeout`` → a standing schedule is solved; a command
  older than ``command_timeout`` → zero;
* otherwise the start state is predicted over the measured latency (``compensate_latency``,
  :mod:`latency_compensation`), the schedule aligned to the plan's nodes and
  ``CentroidalMPC.step`` solved. A failed step is the previous plan shifted; only
  successful plans are committed to the latency compensator.

Every safe posture and every tick without a command makes the MPC and the compensator
forget their plans: they start afresh from the measured state when the inputs return.
The deadline: the caller reports each plan's measured latency (state stamp → plan out,
clock in use) with :meth:`MpcTick.record_latency`; a plan later than one
``control_period`` is late.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.gait.contact_schedule import ContactSchedule, align_schedule
from nao_locomotion.loop.latency_compensation import (
    LatencyCompensator,
    LatencyEstimate,
    compensated_start,
    constant_velocity,
)
from nao_locomotion.loop.mpc_observation import mpc_observation
from nao_locomotion.loop.preparation_choice import PreparationChoice
from nao_locomotion.loop.tick_io import Level, Posture, TickInputs, TickOutcome
from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.model.standing_wrench import even_sole_wrenches
from nao_locomotion.mpc import CentroidalMPC, Observation
from nao_locomotion.parameters import param, same_param
from nao_locomotion.stack_timing import StackTiming


@dataclass(frozen=True)
class MpcTickParams:
    """Staleness and fall limits of a tick, its period and latency compensation."""

    control_period: float = same_param(StackTiming, "control_period")
    estimate_timeout: float = param(0.1, "s", "no estimate for this long (clock in use): "
                                    "no command, the robot's fallback acts", 0.001, 10.0)
    joint_state_timeout: float = param(0.05, "s", "joint states older than this at a tick: "
                                       "no command, the robot's fallback acts", 0.001, 10.0)
    schedule_timeout: float = param(0.1, "s", "a schedule older than this at a tick is "
                                    "replaced by standing", 0.001, 10.0)
    command_timeout: float = param(0.5, "s", "a filtered command older than this at a tick "
                                   "is replaced by zero", 0.001, 60.0)
    fall_tilt: float = param(0.8, "rad", "estimated torso tilt beyond which the robot is "
                             "taken as fallen", 0.1, 3.2)
    compensate_latency: bool = param(
        True, "", "plan from the state the plans already sent lead to over the measured "
        "latency (upper quartile of the clock time from the estimate's stamp to the plan's "
        "publication, at most 40 ms), the plan starting there; on for the wall clock, off in "
        "lockstep (bringup and the launch file turn it off), where there is none")
    real_time_iteration: bool = param(
        True, "", "prepare each tick once the previous plan is sent (the shifted plan "
        "linearised and stages 1 … N-1 eliminated, references from the state that plan "
        "predicts), so that only the stages the estimate and the schedule change and HPIPM "
        "are left when the estimate arrives (docs/mpc.md); on for the wall clock, off in "
        "lockstep (bringup turns it off), where the tick takes no time")


#: Start-state predictions of ``compensate_latency``: the committed plans (the nodes'),
#: or q ⊕ v δ (a comparison, in-process only).
PREDICTIONS = ("committed_plan", "constant_velocity")
#: Longest latency the plan is predicted over (s): in-process, full compensation beyond
#: 40 ms fell (docs/walking.md, real time).
MAX_LAG = 0.04
#: Steps of the compensated latency (s): held within them, consecutive plans start one
#: period apart, as the MPC's preparation of the next tick assumes.
LATENCY_RESOLUTION = 0.002
#: Standing ticks solved before the first real one: a process's first solves are several
#: times slower, and in real time a slow first tick leaves the robot on a stale plan.
WARM_UP_TICKS = 5


def tilt(quat_xyzw: np.ndarray) -> float:
    """Angle (rad) between the torso's z axis and the world's, from x y z w."""
    x, y, _, _ = np.asarray(quat_xyzw, dtype=float) / np.linalg.norm(quat_xyzw)
    return float(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))


class MpcTick:
    """The MPC's tick with its memory: compensator, latency estimate, fall state, counts.

    Args:
        mpc: the controller (warmed up here, then reset).
        params: the tick's parameters (defaults: :class:`MpcTickParams`).
        prediction: one of :data:`PREDICTIONS`.

    ``stats`` counts ticks (plans), failures, overruns (solve longer than a period),
    safe stances, ticks without a command (``no_command``: stale inputs) and late ticks.
    """

    def __init__(self, mpc: CentroidalMPC, params: MpcTickParams | None = None,
                 prediction: str = "committed_plan"):
        if prediction not in PREDICTIONS:
            raise ValueError(f"prediction must be one of {PREDICTIONS}")
        self.params = params or MpcTickParams()
        self.mpc = mpc
        self.robot = mpc.robot
        self.prediction = prediction
        standing = mpc.standing_configuration()
        self.standing = Posture({n: float(standing[self.robot.q_index[n]]) for n in MOTOR_JOINTS},
                                even_sole_wrenches(self.robot, standing))
        self.compensator = LatencyCompensator(mpc.model)
        self.preparation = PreparationChoice()
        self.latency = LatencyEstimate(window=50, quantile=0.75, max_latency=MAX_LAG,
                                       resolution=LATENCY_RESOLUTION)
        self._warm_up(standing)
        self.reset()

    def reset(self) -> None:
        """Forget plans, latencies, the fall and the counts."""
        self.mpc.reset()
        self.compensator.reset()
        self.latency.reset()
        self.fallen = False
        self._next_plan: float | None = None
        self.preparation.reset()
        self.stats = {"ticks": 0, "failures": 0, "overruns": 0, "safe_stance": 0,
                      "no_command": 0, "late_ticks": 0, "preparations_skipped": 0}

    def _warm_up(self, standing: np.ndarray) -> None:
        cfg = self.mpc.config
        v = np.zeros(self.robot.nv)
        for k in range(WARM_UP_TICKS):
            t = k * cfg.horizon_dt
            self.mpc.step(Observation(standing, v), t,
                          ContactSchedule.standing(t, cfg.horizon_dt, cfg.horizon_nodes))
        self.mpc.reset()

    def estimate_stale(self, inputs: TickInputs, t: float) -> bool:
        """Whether the newest estimate is too old at ``t`` (and on the wall, if known)."""
        est, timeout = inputs.estimate, self.params.estimate_timeout
        if est is None or t - est.stamp <= timeout:
            return False
        return inputs.estimate_wall_age is None or inputs.estimate_wall_age > timeout

    def step(self, inputs: TickInputs, t: float) -> TickOutcome:
        """Answer the tick at ``t`` (s): a plan or a safe posture; never raises."""
        p, est, joints = self.params, inputs.estimate, inputs.joints
        if est is None:
            return self._safe_stance(t, "no state estimate")
        if self.estimate_stale(inputs, t):
            return self._no_command(est.stamp, "stale estimate")
        if tilt(est.orientation) > p.fall_tilt:
            self.fallen = True
            return self._hold_measured(t, joints)
        self.fallen = False
        if joints is None or t - joints.stamp > p.joint_state_timeout:
            return self._no_command(t, "stale joint states")
        cfg, notes, schedule = self.mpc.config, [], inputs.schedule
        if schedule is None or t - schedule.t0 > p.schedule_timeout:
            notes.append("no recent contact schedule: standing")
            schedule = ContactSchedule.standing(t, cfg.horizon_dt, cfg.horizon_nodes)
        command = inputs.command
        if t - inputs.command_stamp > p.command_timeout:
            notes.append("no recent command: zero")
            command = (0.0, 0.0, 0.0)
        q, v = mpc_observation(self.robot, est.position, est.orientation, est.linear_velocity,
                               est.angular_velocity, joints.positions, joints.velocities)
        q, v, t_plan = self._start(q, v, t)
        schedule = align_schedule(schedule, t_plan, cfg.horizon_dt, cfg.horizon_nodes)
        result = self.mpc.step(Observation(q, v), t_plan, schedule, command)
        self._next_plan = t_plan + p.control_period
        if result.ok:
            self.preparation.record_tick(result.solve_time,
                                         bool(result.extras.get("prepared", False)))
            self.compensator.commit(result, t_plan)
        self.stats["ticks"] += 1
        self.stats["failures"] += not result.ok
        if not result.ok:  # counted by cause too (nao_locomotion.mpc.failure)
            key = f"failures_{result.cause or 'unknown'}"
            self.stats[key] = self.stats.get(key, 0) + 1
        self.stats["overruns"] += result.solve_time > p.control_period
        return TickOutcome(t_plan, t, Level.OK if result.ok else Level.WARN, result.status,
                           result=result, notes=tuple(notes))

    def prepare_next(self, time_left: float | None = None) -> float:
        """Prepare the MPC's next tick (``CentroidalMPC.prepare``), one period after the
        last plan; call it once that plan is sent. ``time_left``: wall time (s) until the
        next estimate is due; a preparation is skipped when, as long as the recent ones
        took, it would hold that estimate back longer than it saves the tick
        (:mod:`~nao_locomotion.loop.preparation_choice`; ``stats["preparations_skipped"]``).
        Returns the wall time it took (s)."""
        t, self._next_plan = self._next_plan, None
        if t is None or not self.params.real_time_iteration:
            return 0.0
        if not self.preparation.choose(time_left):
            self.stats["preparations_skipped"] += 1
            return 0.0
        took = self.mpc.prepare(t)
        self.preparation.record_preparation(took)
        return took

    def record_latency(self, latency: float) -> bool:
        """Report a plan's latency (s, clock in use: its state's stamp to its sending);
        it feeds the compensation's estimate. Returns whether the plan is late."""
        self.latency.update(latency)
        late = bool(latency > self.params.control_period + 1e-9)
        self.stats["late_ticks"] += late
        return late

    # ---- internals -------------------------------------------------------------------
    def _start(self, q: np.ndarray, v: np.ndarray, t: float):
        """(q, v, t_plan): the plan takes effect a latency after the measurement, the plans
        already sent running until then: start from the state they lead to, stamped there."""
        ahead = self.latency.value if self.params.compensate_latency else 0.0
        if ahead <= 0.0:
            return q, v, t
        if self.prediction == "constant_velocity":
            return (*constant_velocity(self.robot.model, q, v, ahead), t + ahead)
        return compensated_start(self.mpc, self.compensator, q, v, t, ahead)

    def _forget(self) -> None:
        self._next_plan = None
        self.mpc.reset()
        self.compensator.reset()

    def _safe_stance(self, t: float, reason: str) -> TickOutcome:
        self.stats["safe_stance"] += 1
        self._forget()
        return TickOutcome(t, t, Level.WARN, f"safe stance: {reason}", posture=self.standing)

    def _no_command(self, t: float, reason: str) -> TickOutcome:
        self.stats["no_command"] += 1
        self._forget()
        return TickOutcome(t, t, Level.WARN, f"no command: {reason} (the robot's fallback "
                                             "acts)")

    def _hold_measured(self, t: float, joints) -> TickOutcome:
        self._forget()
        posture = None if joints is None else Posture(
            {n: float(joints.positions.get(n, 0.0)) for n in MOTOR_JOINTS}, np.zeros((2, 6)))
        return TickOutcome(t, t, Level.ERROR, "fallen: holding the measured posture",
                           posture=posture)
