"""NAO's low level: plans and sole wrenches in, motor torques out, at the physics rate.

Modes (``LowLevelParams.control_mode``):

* ``torque``: ``tau = Kp (q_plan(t) - q) + Kd (v_plan(t) - v) + tau_ff`` with the plan
  sampled at the current sim time on its own timeline, and ``tau_ff`` the whole-body
  feed-forward (:mod:`feedforward`) at the planned q, v, a minus Jᵀ of the commanded
  sole wrenches (the static weight split when no fresh wrench command exists).
* ``position``: stiff NAO-like servos ``tau = Kp_s (q_target - q) - Kd_s v`` tracking
  ``q_target = q_plan(t) + tau_ff / Kp_s`` (the feed-forward as a target offset).
* ``stiffness``: NAO's own interface: position targets only (no torque feed-forward),
  refreshed every ``dcm_period`` (the DCM cycle) and held in between; the torque limit
  is the motors' stiffness. ``stiffness_offset`` says what the targets are:
  ``none``, the planned positions; ``static``, the planned positions offset by the
  torques that hold the planned posture still on the lever-rule weight split (gravity
  and support) over the servo's stiffness; ``planned``, offset by the plan's whole-body
  feed-forward (its motion and sole wrenches, as ``position`` mode) over the servo's
  stiffness. The offsets are what a robot-side client that knows its servo gains can
  send in position targets. Why: the MPC plans from the measured joint angles, so a target
  equal to the plan sits where gravity has already pushed the joint and holds no load;
  every tick the joints give way a little more and the robot sinks (docs/simulator.md).

Feed-forward rate: with ``feedforward_period`` > 0 the whole-body feed-forward is
recomputed on that grid of sim time and held in between, as NAO's motor boards take a
command per DCM cycle while their servo loop runs faster; the PD terms still follow the
plan at every physics step. 0 recomputes it every step (the ``ideal`` profile).

Transport delay: the motor boards apply what the low level computed
``transport_delay`` s earlier (gains, targets, feed-forward; a whole number of steps),
to the joint state they measure now.

Plan timing: a plan or wrench stamped later than its arrival (a real-time MPC stamps it at
the time it expects it to take effect, see ``loop.latency_compensation``) waits until
its stamp while the current one keeps running; one stamped at or before its arrival
takes effect at once (lockstep).

Hold: before any plan the servos hold the nominal standing pose; when the watchdog trips
(no valid plan for ``command_timeout`` s of sim time) the onboard fallback
(:mod:`onboard_fallback`) takes them from the measured posture to a standing one over
``fallback_settle_time``; both with the static gravity-compensating feed-forward. Gains
are per unit of each motor's torque limit (``Kp_j = kp * effort_j``), so one number suits
big leg and small arm motors. Every
torque is clipped to ``torque_limit`` (the URDF effort limit unless the simulator's
motor model sets its stall torques; that model then limits by speed and heat).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.model.nao_description import MOTOR_JOINTS, SOLE_FRAMES
from nao_locomotion.model.robot_model import NOMINAL_JOINT_ANGLES, RobotModel, joint_limits
from nao_locomotion.parameters import param
from nao_locomotion.sim.commands import (
    CommandError,
    JointPlan,
    SoleWrenchCommand,
    joint_plan,
    sole_wrench_command,
)
from nao_locomotion.sim.feedforward import WholeBodyFeedforward
from nao_locomotion.sim.onboard_fallback import FALLBACK_MODES, OnboardFallback
from nao_locomotion.sim.step_down_posture import StepDownPosture

MODES = ("torque", "position", "stiffness")
STIFFNESS_OFFSETS = ("none", "static", "planned")


@dataclass(frozen=True)
class LowLevelParams:
    """Low-level parameters (gains per N·m of the motor's torque limit; units, ranges and
    meanings on the fields)."""

    control_mode: str = param("torque", "", "low level: torque (PD + whole-body "
                              "feed-forward), position (stiff servos, feed-forward as "
                              "target offset) or stiffness (NAO's interface: position "
                              "targets at the DCM rate, no feed-forward)", choices=MODES)
    torque_kp: float = param(4.0, "1/rad", "torque-mode stiffness per N·m of motor limit",
                             0.0, 100.0)
    torque_kd: float = param(0.1, "s/rad", "torque-mode damping per N·m of motor limit",
                             0.0, 10.0)
    servo_kp: float = param(20.0, "1/rad", "position-servo (and hold) stiffness per N·m of "
                            "motor limit", 0.1, 200.0)
    servo_kd: float = param(0.25, "s/rad", "position-servo damping per N·m of motor limit",
                            0.0, 10.0)
    position_feedforward: bool = param(True, "", "position mode: offset the target by "
                                       "tau_ff / Kp")
    command_timeout: float = param(0.2, "s", "watchdog: sim time without a valid plan "
                                   "before the onboard fallback takes over", 0.005, 60.0)
    fallback: str = param("step_down", "", "onboard fallback when the watchdog trips: "
                          "step_down (swing sole straight down, torso level over both "
                          "soles), stand (servo to the standing pose), crouch (to a lower "
                          "one) or hold (freeze the measured posture)",
                          choices=FALLBACK_MODES)
    fallback_settle_time: float = param(0.4, "s", "time the fallback takes from the "
                                        "measured posture to its safe one", 0.01, 10.0)
    fallback_centering: float = param(0.0, "", "step_down fallback: how far the torso "
                                      "moves from where it is toward over the soles' "
                                      "midpoint (0: stays, 1: centred)", 0.0, 1.0)
    fallback_crouch_knee: float = param(0.2, "rad", "crouch fallback: knee bend added to "
                                        "the standing pose", 0.0, 1.0)
    max_sole_force: float = param(150.0, "N", "commanded sole forces beyond this are "
                                  "scaled down", 1.0, 1000.0)
    transport_delay: float = param(0.0, "s", "time from the low level's command to the "
                                   "motor boards applying it (a whole number of physics "
                                   "steps)", 0.0, 0.1)
    dcm_period: float = param(0.01, "s", "stiffness mode: period at which the position "
                              "targets are refreshed (NAO's DCM cycle)", 0.001, 0.1)
    feedforward_period: float = param(0.0, "s", "the whole-body feed-forward is recomputed "
                                      "this often and held in between (0: every physics "
                                      "step; the nao profile: the DCM cycle)", 0.0, 0.1)
    stiffness_offset: str = param("planned", "", "stiffness mode: position targets = the "
                                  "plan (none), or the plan offset, over the servo "
                                  "stiffness, by the torques holding its posture still on "
                                  "the lever-rule weight split (static) or by the plan's "
                                  "whole-body feed-forward (planned)",
                                  choices=STIFFNESS_OFFSETS)


@dataclass(frozen=True)
class MotorState:
    """Measured state the low level sees: 25 motors (rad, rad/s), torso orientation."""

    q: np.ndarray
    v: np.ndarray
    base_quat_xyzw: np.ndarray


class LowLevelController:
    """Turns the latest plan and wrench commands into motor torques (MOTOR_JOINTS order).

    Use: ``accept_plan`` / ``accept_wrench`` when commands arrive (they raise
    :class:`CommandError` when refused and return clamp warnings), ``step(state, t)``
    every physics step. ``events`` collects one-off reports (watchdog) for the caller.
    """

    def __init__(self, robot: RobotModel, params: LowLevelParams | None = None,
                 dt: float = 0.001):
        self.params = params or LowLevelParams()
        if self.params.control_mode not in MODES:
            raise ValueError(f"control_mode must be one of {MODES}")
        self.ff = WholeBodyFeedforward(robot)
        limits = joint_limits(robot)
        idx = [robot.joint_names.index(n) for n in MOTOR_JOINTS]
        self.lower, self.upper = limits.lower[idx], limits.upper[idx]
        self.vmax, self.effort = limits.velocity[idx], limits.effort[idx]
        self.nominal = np.array([NOMINAL_JOINT_ANGLES.get(n, 0.0) for n in MOTOR_JOINTS])
        self.events: list[str] = []
        self.torque_limit = self.effort.copy()  # the property: also keeps its negative
        #: (25,) bool: the last step's torque was clipped
        self.saturated = np.zeros(len(self.effort), dtype=bool)
        self._delay_steps = round(self.params.transport_delay / dt)
        self._dcm_steps = max(1, round(self.params.dcm_period / dt))
        self._queue = np.zeros((self._delay_steps + 1, 5, len(MOTOR_JOINTS)))
        self._direct = self._delay_steps == 0 and self.params.control_mode != "stiffness"
        self._direct_command = np.zeros((5, len(MOTOR_JOINTS)))
        self._work = np.zeros((2, len(MOTOR_JOINTS)))  # scratch of step()
        self._servo_gains = np.array([self.params.servo_kp, self.params.servo_kd])[:, None]
        self._torque_gains = np.array([self.params.torque_kp, self.params.torque_kd])[:, None]
        p = self.params
        self.fallback = OnboardFallback(
            self.nominal, p.fallback, p.fallback_settle_time, p.fallback_crouch_knee,
            StepDownPosture(robot, self.nominal, p.fallback_centering)
            if p.fallback == "step_down" else None)
        self.reset()

    def reset(self) -> None:
        """Forget commands; hold the nominal standing pose."""
        self.plan: JointPlan | None = None
        self.plan_received = -np.inf
        self.wrenches: dict[str, SoleWrenchCommand] = {}
        self.wrench_received: dict[str, float] = {}
        #: received ahead of their stamps, in stamp order
        self.pending_plans: list[JointPlan] = []
        self.pending_wrenches: dict[str, list[SoleWrenchCommand]] = {s: [] for s in SOLE_FRAMES}
        self.hold_q = self.nominal.copy()
        self.watchdog_tripped = False
        self.fallback.reset()
        self._settled_reported = False
        self._steps = 0
        self._head = 0
        # The whole-body feed-forward held: torques (N·m), when computed, while holding?
        self._ff_tau = np.zeros(len(MOTOR_JOINTS))
        self._ff_time: float | None = None
        self._ff_holding = False

    def accept_plan(self, t0: float, joint_names, times, positions, velocities,
                    accelerations, t_now: float) -> list[str]:
        """Validate and take a plan received at sim time ``t_now``; returns warnings."""
        plan = joint_plan(t0, joint_names, times, positions, velocities, accelerations,
                          self.nominal, self.lower, self.upper, self.vmax)
        latest = self.pending_plans[-1] if self.pending_plans else self.plan
        if latest is not None and plan.t0 < latest.t0:
            raise CommandError(f"plan stamped {plan.t0:.3f} s is older than the current one")
        self.plan_received = t_now
        if plan.start > t_now + 1e-9 and not self.holding:
            self.pending_plans.append(plan)
            return plan.warnings
        self.pending_plans.clear()
        self.plan = plan
        if self.watchdog_tripped:
            self.events.append(f"valid plan again at t = {t_now:.3f} s: leaving the "
                               "onboard fallback")
            self.watchdog_tripped = False
            self.fallback.reset()
        return plan.warnings

    def accept_wrench(self, sole: str, frame_id: str, stamp: float, wrench,
                      t_now: float) -> list[str]:
        """Validate and take a sole wrench command; returns warnings."""
        cmd, warnings = sole_wrench_command(sole, frame_id, stamp, wrench,
                                            self.params.max_sole_force)
        self.wrench_received[sole] = t_now
        pending = self.pending_wrenches[sole]
        if stamp > t_now + 1e-9 and sole in self.wrenches:
            pending.append(cmd)
        else:
            pending.clear()
            self.wrenches[sole] = cmd
        return warnings

    def _promote(self, t: float) -> None:
        """Let the plans and wrenches whose stamps have come take effect."""
        while self.pending_plans and self.pending_plans[0].start <= t + 1e-9:
            self.plan = self.pending_plans.pop(0)
        for sole, pending in self.pending_wrenches.items():
            while pending and pending[0].stamp <= t + 1e-9:
                self.wrenches[sole] = pending.pop(0)

    @property
    def holding(self) -> bool:
        return self.plan is None or self.watchdog_tripped

    def _check_watchdog(self, state: MotorState, t: float) -> None:
        """Trip the fallback from the measured posture when the plan went stale."""
        if self.plan is None:
            return
        if self.watchdog_tripped:
            if not self._settled_reported and self.fallback.settled(t):
                self._settled_reported = True
                self.events.append(f"fallback: {self.params.fallback} posture reached at "
                                   f"t = {t:.3f} s")
            return
        if t - self.plan_received > self.params.command_timeout:
            self.fallback.trip(state.q, state.base_quat_xyzw, t)
            self.watchdog_tripped = True
            self._settled_reported = False
            self.events.append(
                f"watchdog: no valid plan for {t - self.plan_received:.3f} s "
                f"(> {self.params.command_timeout} s) at t = {t:.3f} s: onboard fallback "
                f"'{self.params.fallback}' over {self.params.fallback_settle_time} s")

    def _fresh_wrenches(self, t: float) -> dict[str, np.ndarray] | None:
        timeout = self.params.command_timeout
        fresh = {s: c.wrench for s, c in self.wrenches.items()
                 if t - self.wrench_received[s] <= timeout}
        return fresh if len(fresh) == len(SOLE_FRAMES) else None

    @property
    def torque_limit(self) -> np.ndarray:
        """(25,) N·m every torque is clipped to."""
        return self._torque_limit

    @torque_limit.setter
    def torque_limit(self, value: np.ndarray) -> None:
        self._torque_limit = np.asarray(value, dtype=float)
        self._neg_torque_limit = -self._torque_limit

    def step(self, state: MotorState, t: float) -> np.ndarray:
        """Motor torques (25,) in N·m for the measured ``state`` at sim time ``t`` (s)."""
        if self._direct:
            command = self._direct_command
            self._command(state, t, command)
        else:
            command = self._delayed(state, t)
        kp, kd, target, v_ref, tau_ff = command
        # effort * (kp (target - q) + kd (v_ref - v)) + tau_ff, in place.
        tau, damping = self._work
        np.subtract(target, state.q, out=tau)
        np.multiply(kp, tau, out=tau)
        np.subtract(v_ref, state.v, out=damping)
        np.multiply(kd, damping, out=damping)
        np.add(tau, damping, out=tau)
        np.multiply(self.effort, tau, out=tau)
        np.add(tau, tau_ff, out=tau)
        self.saturated = np.abs(tau) > self._torque_limit
        return np.minimum(np.maximum(tau, self._neg_torque_limit), self._torque_limit)

    def _delayed(self, state: MotorState, t: float) -> np.ndarray:
        """The command the boards hold now: computed ``transport_delay`` ago, refreshed
        every DCM cycle in ``stiffness`` mode. The queue holds (5, 25) commands: kp, kd,
        q target, v target, feed-forward."""
        refresh = (self.params.control_mode != "stiffness"
                   or self._steps % self._dcm_steps == 0)
        newest = self._head
        self._head = (self._head + 1) % len(self._queue)
        if refresh:
            self._command(state, t, self._queue[self._head])
        else:
            self._queue[self._head] = self._queue[newest]
        if self._steps == 0:
            self._queue[:] = self._queue[self._head]
        self._steps += 1
        return self._queue[(self._head + 1) % len(self._queue)]

    def _command(self, state: MotorState, t: float, out: np.ndarray) -> None:
        """Write (kp, kd, q target, v target, feed-forward) into the rows of ``out``
        (5, 25): gains per N·m of limit (1/rad, s/rad), targets (rad, rad/s) and torque
        (N·m)."""
        self._promote(t)
        self._check_watchdog(state, t)
        p = self.params
        if self.holding:
            q_ref = self.fallback.step(state.q, t) if self.watchdog_tripped else self.hold_q
            if self._feedforward_due(t, True):
                self._hold_feedforward(
                    self._static_feedforward(q_ref, state.base_quat_xyzw), t, True)
            self._servo(q_ref + self._ff_tau / (p.servo_kp * self.effort), out)
            return
        assert self.plan is not None  # not holding
        offset = p.stiffness_offset if p.control_mode == "stiffness" else "planned"
        if offset == "none" or (p.control_mode == "position" and not p.position_feedforward):
            self._servo(self.plan.evaluate(t).q, out)
            return
        if self._feedforward_due(t, False):
            sample = self.plan.evaluate(t)
            self._hold_feedforward(
                self._plan_feedforward(sample, state.base_quat_xyzw, t, offset), t, False)
            out[2], out[3] = sample.q, sample.v
        else:
            self.plan.evaluate_into(t, out[2:4])
        if p.control_mode != "torque":
            self._servo(out[2] + self._ff_tau / (p.servo_kp * self.effort), out)
            return
        out[:2] = self._torque_gains
        out[4] = self._ff_tau

    def _feedforward_due(self, t: float, holding: bool) -> bool:
        """Whether the whole-body feed-forward is recomputed at ``t``: on the
        ``feedforward_period`` grid and when hold starts or ends (else the torques
        computed last are held)."""
        period = self.params.feedforward_period
        return (self._ff_time is None or self._ff_holding != holding or period <= 0.0
                or t >= self._ff_time + period - 1e-9)

    def _hold_feedforward(self, tau: np.ndarray, t: float, holding: bool) -> None:
        self._ff_tau, self._ff_time, self._ff_holding = tau, t, holding

    def _static_feedforward(self, q: np.ndarray, base_quat_xyzw) -> np.ndarray:
        wrenches = self.ff.static_wrenches(q, base_quat_xyzw)
        zero = np.zeros_like(q)
        return self.ff.torques(q, zero, zero, base_quat_xyzw, wrenches)

    def _plan_feedforward(self, sample, base_quat_xyzw, t: float, offset: str) -> np.ndarray:
        """The plan's whole-body feed-forward (``planned``), or the torques holding its
        posture still on the lever-rule weight split (``static``)."""
        fresh = self._fresh_wrenches(t)
        if offset == "static" or fresh is None:
            wrenches = self.ff.static_wrenches(sample.q, base_quat_xyzw)
        else:
            wrenches = fresh
        zero = np.zeros_like(sample.q)
        v, a = (zero, zero) if offset == "static" else (sample.v, sample.a)
        return self.ff.torques(sample.q, v, a, base_quat_xyzw, wrenches)

    def _servo(self, target: np.ndarray, out: np.ndarray) -> None:
        out[:2] = self._servo_gains
        out[2] = target
        out[3:] = 0.0
