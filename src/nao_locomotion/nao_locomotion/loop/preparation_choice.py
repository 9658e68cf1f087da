"""Whether to prepare the MPC's next tick now, from how long its phases have been taking.

A prepared tick (``real_time_iteration``) answers its estimate after the feedback phase
alone, T_fb; an unprepared one after the whole tick, T_whole. A preparation that takes
T_prep with only ``time_left`` (s, wall) until the next estimate arrives holds that
estimate back by max(0, T_prep − time_left), so preparing sends the next plan after

    max(0, T_prep − time_left) + T_fb        against T_whole without it.

The choice takes the shorter. Skipping every preparation that overruns is a trap on a
slow host: the unprepared tick leaves less time than a preparation takes, so every later
tick is unprepared too, with T_whole ≈ 2 T_fb of latency (docs/realtime.md, "A tick that
stays unprepared"). Until an unprepared tick has been measured, T_whole is taken as
T_fb: a preparation is then skipped whenever it would overrun. An estimate is only
measured by the branch it belongs to, so after :data:`PROBE_AFTER` skips in a row one
preparation is made regardless, which measures T_fb again: the slow first prepared ticks
of a process would otherwise decide every later tick.
"""

from __future__ import annotations

#: Weight of the newest time in each running estimate.
SMOOTHING = 0.1
#: Skipped preparations in a row after which the next one is made to re-measure T_fb
#: (0.5 s of 20 ms ticks).
PROBE_AFTER = 25


class PreparationChoice:
    """Running wall-time estimates (s) of the tick's phases, and the choice they give."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Forget every measured time."""
        self.preparation = self.prepared_feedback = self.whole_tick = 0.0
        self.skipped_in_a_row = 0

    @staticmethod
    def _smoothed(estimate: float, took: float) -> float:
        return took if estimate <= 0.0 else estimate + SMOOTHING * (took - estimate)

    def record_preparation(self, took: float) -> None:
        """A preparation took ``took`` (s, wall)."""
        if took > 0.0:
            self.preparation = self._smoothed(self.preparation, took)

    def record_tick(self, took: float, prepared: bool) -> None:
        """A tick's solve took ``took`` (s, wall), from a preparation or whole."""
        if took <= 0.0:
            return
        if prepared:
            self.prepared_feedback = self._smoothed(self.prepared_feedback, took)
        else:
            self.whole_tick = self._smoothed(self.whole_tick, took)

    def choose(self, time_left: float | None) -> bool:
        """Whether to prepare now: True when it sends the next plan no later than not
        preparing, or to re-measure after :data:`PROBE_AFTER` skips. ``time_left`` (s,
        wall) until the next estimate is due; None: unbounded (always prepare)."""
        prepare = (time_left is None or self.skipped_in_a_row >= PROBE_AFTER
                   or self.preparation - time_left < self._saving())
        self.skipped_in_a_row = 0 if prepare else self.skipped_in_a_row + 1
        return prepare

    def _saving(self) -> float:
        """How much sooner (s) a prepared tick answers than a whole one, at least 0."""
        return max(0.0, self.whole_tick - self.prepared_feedback)
