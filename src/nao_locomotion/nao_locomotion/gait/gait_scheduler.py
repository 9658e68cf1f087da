"""The gait scheduler: which sole is in stance when, over the MPC horizon.

A walk alternates double support (both soles loaded) and single support (one sole
swinging). The scheduler is a small state machine driven by time and the filtered
velocity command:

* standing: both soles in stance for as long as the request is zero;
* start: a request becomes non-zero -> a weight-shift double support
  (``start_double_support_duration``), then the first swing, with the foot on the side
  of the motion (left first for leftward or counter-clockwise requests, else right for
  rightward/clockwise, else left);
* walking: swing, double support, swing of the other sole, ...;
* stop: the request returns to zero -> the swing in progress finishes, then
  ``closing_steps`` more steps bring the feet together, then standing. A stop requested
  during the start's weight shift goes straight back to standing.

Measured contact (from the estimator) adapts the timing: a touchdown after
``touchdown_min_progress`` of the swing ends it early (stance now, everything after it
re-planned); a sole still in the air at the nominal touchdown keeps swinging, descending
at ``late_descent_speed``, for at most ``max_swing_extension``; a double support whose
landed sole is measured unloaded when it should end (it struck and bounced off) waits for
it, for at most ``max_double_support_extension``, before the other sole lifts.

Lift-off follows the capture point (``recovery_steps``): a walking double support that
ends with the estimated capture point more than ``lift_off_margin`` outside the sole that
would carry the next swing, and nearer the other sole, swings the other sole instead
(the one the robot is not over: lifting the loaded one would tip the robot towards a sole
still in the air for a whole swing). The walk alternates from there.

Recovery steps (``recovery_steps``): standing or in double support, an estimated capture
point more than ``capture_margin`` outside the polygon of both soles
(:mod:`~nao_locomotion.gait.capture_step`) ends the phase now, or
``recovery_double_support`` after the last touchdown, and the sole it leaves towards
swings (standing: that step and ``closing_steps`` more, then standing again). The MPC
places that swing's foothold from its own measured capture point, as every foothold.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from nao_locomotion.gait.capture_step import (
    BalanceObservation,
    assess,
    capture_point,
    convex_hull,
    outside_distance,
)
from nao_locomotion.gait.command_filter import FilteredCommand
from nao_locomotion.gait.contact_schedule import LEFT, RIGHT, ContactSchedule
from nao_locomotion.gait.swing_profile import SwingProfile
from nao_locomotion.parameters import param, same_param
from nao_locomotion.stack_timing import StackTiming

#: Time tolerance (s): phase boundaries computed by sums of durations meet clock ticks.
_EPS = 1e-9
#: Swing ends kept in ``GaitScheduler.touchdowns`` (a diagnostic; bounded for long runs).
TOUCHDOWN_HISTORY = 8

@dataclass(frozen=True)
class GaitParams:
    """Gait timing, swing shape, touchdown rules and the horizon of the schedules."""

    swing_duration: float = param(0.35, "s", "single-support (swing) duration of a step",
                                  0.1, 2.0)
    double_support_duration: float = param(0.05, "s", "double support between two swings",
                                           0.02, 2.0)
    start_double_support_duration: float = param(
        0.3, "s", "double support that shifts the weight before the first swing of a start",
        0.02, 5.0)
    swing_height: float = param(0.03, "m", "apex height of the swing sole above the floor",
                                0.0, 0.1)
    touchdown_speed: float = param(0.0, "m/s", "downward sole speed at nominal touchdown",
                                   0.0, 1.0)
    closing_steps: int = param(1, "", "steps taken after a stop request to bring the feet "
                               "together, after the swing in progress", 0, 4)
    step_in_place: bool = param(False, "", "keep stepping when the command is zero")
    standing_deadband: float = param(1e-3, "m/s, rad/s", "a requested velocity within this "
                                     "of zero counts as standing", 0.0, 0.1)
    touchdown_min_progress: float = param(0.6, "", "fraction of a swing after which a "
                                          "measured contact ends it early", 0.0, 1.0)
    max_swing_extension: float = param(0.05, "s", "longest a swing waits past its nominal "
                                       "end for a measured touchdown", 0.0, 0.5)
    late_descent_speed: float = param(0.05, "m/s", "downward speed reference of a sole "
                                      "swinging past its nominal end", 0.0, 1.0)
    max_double_support_extension: float = param(
        0.04, "s", "longest a double support waits past its end for the sole that will "
        "carry the next swing to be measured loaded", 0.0, 0.5)
    recovery_steps: bool = param(True, "", "take a recovery step when the estimated "
                                 "capture point leaves the support polygon by more than "
                                 "capture_margin (standing, or in double support)")
    capture_margin: float = param(0.0, "m", "how far the capture point may lie outside "
                                  "the support polygon (convex hull of both soles' "
                                  "corners) before a recovery step", 0.0, 0.3)
    recovery_double_support: float = param(0.05, "s", "least double support after a "
                                           "touchdown before a recovery swing lifts off",
                                           0.0, 1.0)
    lift_off_margin: float = param(0.04, "m", "how far the capture point may lie outside "
                                   "the next stance sole's polygon when a walking double "
                                   "support ends; beyond it, and nearer the other sole, "
                                   "the other sole swings", 0.0, 1.0)
    horizon_nodes: int = same_param(StackTiming, "horizon_nodes")
    horizon_dt: float = same_param(StackTiming, "horizon_dt")


@dataclass(frozen=True)
class Phase:
    """One gait phase on the clock's timeline, [start, end) in s.

    ``kind`` is "stand" (no end), "double_support" or "swing"; ``swing_foot`` is
    LEFT/RIGHT for a swing, else -1. ``nominal_end`` is a swing's planned touchdown
    (its end may be earlier, after an early touchdown, or later, while a late one waits);
    ``extended`` marks a swing waiting past it, ``touched_down`` one ended by contact,
    ``recovery`` a swing the capture point started.
    """

    kind: str
    start: float
    end: float
    swing_foot: int = -1
    nominal_end: float = math.inf
    extended: bool = False  #: a swing or double support waiting past its end
    touched_down: bool = False
    recovery: bool = False


@dataclass(frozen=True)
class GaitObservation:
    """What the scheduler reads each step.

    Attributes:
        command: the filtered velocity command (its target decides walk or stand).
        measured_contact: per sole (left, right), True when the estimator sees the sole
            loaded; None when no measurement is available (then timing is nominal).
        balance: the estimated CoM and soles for the recovery-step trigger; None: no
            recovery steps.
    """

    command: FilteredCommand
    measured_contact: tuple[bool, bool] | None = None
    balance: BalanceObservation | None = None


class GaitScheduler:
    """Turns time and the command into a ContactSchedule over the MPC horizon."""

    def __init__(self, params: GaitParams | None = None):
        self.params = p = params or GaitParams()
        self.profile = SwingProfile(p.swing_height, p.swing_duration, p.touchdown_speed)
        self.reset()

    def reset(self) -> None:
        """Back to standing, forgetting time."""
        self.mode = "standing"
        self.current = Phase("stand", -math.inf, math.inf)
        self._next_foot = LEFT
        self._closing_left = 0
        self._steps_taken = 0
        self._t_last: float | None = None
        #: the phase a recovery step cut short (its end is the step's lift-off)
        self._cut: Phase | None = None
        #: recovery steps started since the reset
        self.recovery_steps = 0
        #: the last TOUCHDOWN_HISTORY swing ends, oldest first: (foot, time s, "early",
        #: "nominal", "late" or "forced" — extended to its bound without a touchdown)
        self.touchdowns: deque[tuple[int, float, str]] = deque(maxlen=TOUCHDOWN_HISTORY)

    # -- public API ------------------------------------------------------------------

    def step(self, observation: GaitObservation, t: float) -> ContactSchedule:
        """Advance to time ``t`` (s) and return the schedule of the horizon from ``t``."""
        if self._t_last is not None and t < self._t_last:
            self.reset()
        self._t_last = t
        measured = observation.measured_contact
        balance = observation.balance if self.params.recovery_steps else None
        self._advance(t, measured, balance)
        self._update_mode(observation.command, t)
        self._advance(t, measured, balance)
        if balance is not None:
            self._recover(balance, measured, t)
            self._advance(t, measured, balance)
        return self._sample(t)

    def touchdown(self, foot: int, t: float) -> bool:
        """Report a measured touchdown of ``foot`` at ``t`` (s).

        Ends the current swing of that foot (and re-plans what follows) when the swing
        is past ``touchdown_min_progress``; returns whether it did.
        """
        cur = self.current
        if cur.kind != "swing" or cur.swing_foot != foot:
            return False
        if self.progress(t) < self.params.touchdown_min_progress:
            return False
        kind = ("early" if t + _EPS < cur.nominal_end else "late" if t - _EPS > cur.nominal_end
                else "nominal")
        self.touchdowns.append((foot, t, kind))
        self.current = replace(cur, end=t, touched_down=True)
        return True

    def progress(self, t: float) -> float:
        """Swing progress of the current phase at ``t`` (0 when not swinging)."""
        cur = self.current
        if cur.kind != "swing":
            return 0.0
        return (t - cur.start) / self.params.swing_duration

    def phases(self, until: float) -> list[Phase]:
        """The current phase and the planned ones up to time ``until`` (s)."""
        out = [self.current]
        foot, closing, mode = self._next_foot, self._closing_left, self.mode
        while out[-1].end <= until + _EPS:
            last = out[-1]
            nxt, foot, closing, mode = self._following(last, foot, closing, mode)
            out.append(nxt)
        return out

    # -- state machine ---------------------------------------------------------------

    def _walk_requested(self, command: FilteredCommand) -> bool:
        return self.params.step_in_place or not command.target.is_zero(
            self.params.standing_deadband)

    def _update_mode(self, command: FilteredCommand, t: float) -> None:
        walk = self._walk_requested(command)
        if self.mode == "standing" and walk:
            self.mode = "walking"
            self._steps_taken = 0
            self._next_foot = self._first_foot(command)
            self.current = Phase("double_support", t,
                                 t + self.params.start_double_support_duration)
        elif self.mode == "walking" and not walk:
            if self._steps_taken == 0 and self.current.kind == "double_support":
                self.mode = "standing"
                self.current = Phase("stand", t, math.inf)
            else:
                self.mode = "stopping"
                self._closing_left = self.params.closing_steps
        elif self.mode == "stopping" and walk:
            self.mode = "walking"

    def _recover(self, balance: BalanceObservation, measured: tuple[bool, bool] | None,
                 t: float) -> None:
        """Start a recovery step when the capture point is beyond the margin.

        Standing or in double support only (a swing is already the step; the MPC's
        foothold follows the capture point). The current phase is cut short so that the
        swing lifts off now, or ``recovery_double_support`` after the last touchdown. No
        step while the sole that would carry the robot is measured off the floor: the
        robot then rolls over the other sole's edge, which cannot lift.
        """
        cur = self.current
        if cur.kind == "swing" or cur is self._cut:
            return
        preferred = None if self.mode == "standing" else self._next_foot
        verdict = assess(balance, preferred)
        if verdict.outside <= self.params.capture_margin:
            return
        if measured is not None and not measured[1 - verdict.foot]:
            return
        if self.mode == "standing":  # the step, the closing steps, then stand again
            self.mode, self._closing_left = "stopping", 1 + self.params.closing_steps
        self._next_foot = verdict.foot
        self.recovery_steps += 1
        lift_off = max(t, cur.start + self.params.recovery_double_support)
        self.current = self._cut = replace(cur, end=min(cur.end, lift_off))

    def _first_foot(self, command: FilteredCommand) -> int:
        deadband = self.params.standing_deadband
        target = command.target
        for value in (target.vy, target.wz):
            if value > deadband:
                return LEFT
            if value < -deadband:
                return RIGHT
        return LEFT

    def _advance(self, t: float, measured: tuple[bool, bool] | None,
                 balance: BalanceObservation | None = None) -> None:
        """Move past every phase that ended by ``t``; apply touchdown and lift-off rules."""
        while True:
            cur = self.current
            extension = self.params.max_swing_extension
            if cur.kind == "swing" and measured is not None and not cur.touched_down:
                if measured[cur.swing_foot] and self.touchdown(cur.swing_foot, t):
                    continue
                if t + _EPS >= cur.nominal_end and not cur.extended and extension > 0.0:
                    self.current = replace(cur, end=cur.nominal_end + extension,
                                           extended=True)
                    continue
            if balance is not None:
                self._choose_lift_off(t, balance, measured)
            if self._wait_for_support(t, measured):
                continue
            if t + _EPS < self.current.end:
                return
            ended = self.current
            if ended.kind == "swing":
                self._steps_taken += 1
                if ended.extended and not ended.touched_down:
                    self.touchdowns.append((ended.swing_foot, ended.end, "forced"))
            self.current, self._next_foot, self._closing_left, self.mode = self._following(
                ended, self._next_foot, self._closing_left, self.mode)
            if ended is self._cut and self.current.kind == "swing":
                self.current = replace(self.current, recovery=True)

    def _swing_next(self) -> bool:
        """Whether the double support in progress ends in a swing."""
        return self.mode != "stopping" or self._closing_left > 0

    def _choose_lift_off(self, t: float, balance: BalanceObservation,
                         measured: tuple[bool, bool] | None) -> None:
        """At the end of a walking double support, swing the other sole when the capture
        point lies beyond ``lift_off_margin`` outside the next stance sole and nearer the
        other one, unless that one is measured off the floor."""
        cur = self.current
        if (cur.kind != "double_support" or cur is self._cut or t + _EPS < cur.end
                or not self._swing_next()):
            return
        swing, stance = self._next_foot, 1 - self._next_foot
        if measured is not None and not measured[swing]:
            return
        xi = capture_point(balance.com, balance.com_velocity)
        off = outside_distance(xi, convex_hull(balance.sole_corners[stance]))
        if off > self.params.lift_off_margin and outside_distance(
                xi, convex_hull(balance.sole_corners[swing])) < off:
            self._next_foot = stance
            self.recovery_steps += 1
            self.current = self._cut = replace(cur)

    def _wait_for_support(self, t: float, measured: tuple[bool, bool] | None) -> bool:
        """Extend a walking double support whose next stance sole is measured unloaded at
        its end, or end an extended one once that sole is loaded; True when it did."""
        cur, wait = self.current, self.params.max_double_support_extension
        if (cur.kind != "double_support" or measured is None or cur is self._cut
                or not self._swing_next() or wait <= 0.0):
            return False
        loaded = measured[1 - self._next_foot]
        if cur.extended and loaded and t + _EPS < cur.end:
            self.current = replace(cur, end=t)
            return True
        if not cur.extended and not loaded and t + _EPS >= cur.end:
            self.current = replace(cur, end=cur.end + wait, extended=True)
            return True
        return False

    def _following(self, last: Phase, foot: int, closing: int, mode: str
                   ) -> tuple[Phase, int, int, str]:
        """The phase after ``last`` and the (next foot, closing steps, mode) after it."""
        p = self.params
        t = last.end
        if last.kind == "swing":
            foot = 1 - last.swing_foot
            if mode == "stopping" and closing == 0:
                return Phase("stand", t, math.inf), foot, 0, "standing"
            return Phase("double_support", t, t + p.double_support_duration), foot, \
                closing, mode
        if mode == "stopping":
            if closing == 0:
                return Phase("stand", t, math.inf), foot, 0, "standing"
            closing -= 1
        end = t + p.swing_duration
        return Phase("swing", t, end, foot, end), foot, closing, mode

    # -- horizon ---------------------------------------------------------------------

    def _sample(self, t: float) -> ContactSchedule:
        n, dt = self.params.horizon_nodes, self.params.horizon_dt
        times = t + dt * np.arange(n + 1)
        phases = self.phases(times[-1])
        contact = np.ones((n + 1, 2))
        vz = np.zeros((n + 1, 2))
        progress = np.zeros((n + 1, 2))
        starts = np.array([ph.start for ph in phases])
        index = np.maximum(np.searchsorted(starts, times + _EPS, side="right") - 1, 0)
        # A horizon spans a few phases: evaluate each swing's nodes at once.
        for i, ph in enumerate(phases):
            if ph.kind != "swing":
                continue
            nodes = np.flatnonzero(index == i)
            if not nodes.size:
                continue
            f = ph.swing_foot
            # A node up to _EPS before lift-off belongs to the swing: its progress is 0.
            s = np.maximum((times[nodes] - ph.start) / self.params.swing_duration, 0.0)
            contact[nodes, f] = 0.0
            progress[nodes, f] = np.minimum(s, 1.0)
            vz[nodes, f] = np.where(s <= 1.0, self.profile.velocity_at(s),
                                    -self.params.late_descent_speed)
        return ContactSchedule(t, dt, contact, vz, progress)
