"""Named walking scenarios (command profiles, pushes) and their figures.

A :class:`Scenario` is a piecewise-constant velocity request (the ``/cmd_vel`` a user or
script would send, before the command filter's clamping and ramp) and torso pushes, on a
timeline starting at the first control tick. :meth:`Scenario.with_seed` varies a run:
the IMU noise seed and a start phase (all command and push times shifted by up to
0.4 s). :func:`evaluate` turns the records of a run into the figures of the walking
issues; :func:`run_scenario` runs one in-process on :class:`StackLoop`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from nao_locomotion.gait import CommandFilterParams
from nao_locomotion.loop import metrics
from nao_locomotion.loop.stack_loop import LoopParams, StackLoop, TickRecord

Command = tuple[float, float, float]


@dataclass(frozen=True)
class Scenario:
    """One scenario; times in s from the start of the run (before the phase shift).

    Attributes:
        segments: (start time, (vx, vy, wz)) requests, each holding until the next.
        pushes: (time, (fx, fy, fz)) torso pushes (N, world) of the sim's push duration.
        steady: window (s) of the steady-walk figures; None = no speed figures.
        stop_at: time of a zero request whose stop-to-standing time is measured.
        gait / command_filter: overrides of those parameter sets.
        offset: start phase (s) added to every segment and push time.
        seed: IMU noise seed.
        draw: when set, :meth:`with_seed` draws the whole scenario from the seed and the
            command filter's limits of the run (``draw(seed, limits)``) instead of
            shifting this one's start phase.
    """

    name: str
    duration: float
    segments: tuple[tuple[float, Command], ...] = ()
    pushes: tuple[tuple[float, tuple[float, float, float]], ...] = ()
    steady: tuple[float, float] | None = None
    stop_at: float | None = None
    gait: dict = field(default_factory=dict)
    command_filter: dict = field(default_factory=dict)
    offset: float = 0.0
    seed: int = 0
    draw: Callable[[int, CommandFilterParams], Scenario] | None = None

    def with_seed(self, seed: int, limits: CommandFilterParams | None = None) -> Scenario:
        """This scenario with IMU noise ``seed`` and a start phase drawn from it (or, with
        ``draw``, the scenario drawn from it within ``limits``, the defaults if None)."""
        if self.draw is not None:
            return replace(self.draw(seed, limits or CommandFilterParams()), seed=seed,
                           draw=self.draw)
        offset = 0.0 if seed == 0 else float(np.random.default_rng(seed).uniform(0.0, 0.4))
        return replace(self, seed=seed, offset=offset)

    def request(self, t: float) -> Command:
        """The requested (unfiltered) command at time ``t`` (s)."""
        current: Command = (0.0, 0.0, 0.0)
        for start, command in self.segments:
            if t + 1e-9 >= start + self.offset:
                current = command
        return current

    def shortened(self, duration: float) -> Scenario:
        """The same scenario cut to ``duration`` s (a quick look; steady window clipped)."""
        steady = None if self.steady is None else (
            min(self.steady[0], duration / 4), min(self.steady[1], duration))
        return replace(self, duration=duration, steady=steady)

    def push_times(self) -> dict[float, tuple[float, float, float]]:
        return {t + self.offset: f for t, f in self.pushes}

    def loop_params(self, base: LoopParams | None = None) -> LoopParams:
        """Loop parameters with this scenario's overrides and IMU noise seed."""
        base = base or LoopParams()
        sim = replace(base.sim, imu=replace(base.sim.imu, noise_seed=self.seed))
        return replace(base, sim=sim, gait=replace(base.gait, **self.gait),
                       command_filter=replace(base.command_filter, **self.command_filter))


def _walk(name, command, duration=20.0, **kw) -> Scenario:
    return Scenario(name, duration, ((0.0, command),), steady=(duration / 4, duration), **kw)


def _push(name, force, walk: Command | None, at: float) -> Scenario:
    segments = ((0.0, walk),) if walk else ()
    return Scenario(name, at + 3.0, segments, ((at, force),))


def random_profile(seed: int, duration: float = 60.0, hold: float = 3.0) -> Scenario:
    """Seeded random requests, one per ``hold`` s, a fifth of them zero (stand)."""
    rng = np.random.default_rng(1000 + seed)
    segments: list[tuple[float, Command]] = []
    for k in range(int(duration / hold)):
        if rng.uniform() < 0.2:
            command = (0.0, 0.0, 0.0)
        else:
            command = (float(rng.uniform(-0.1, 0.25)), float(rng.uniform(-0.08, 0.08)),
                       float(rng.uniform(-0.4, 0.4)))
        vx, vy, wz = (round(c, 3) for c in command)
        segments.append((k * hold, (vx, vy, wz)))
    return Scenario(f"random_{duration:g}s", duration, tuple(segments))


def random_push_profile(seed: int, limits: CommandFilterParams,
                        duration: float = 60.0, pushed: bool = True) -> Scenario:
    """Issue 13's seeded random profile: requests within the command filter's per-axis
    ``limits`` (uniform in their box; the filter scales the combinations beyond its joint
    limit), each held 2-4 s (a fifth of them zero), and 0.1 s torso pushes of up to 15 N
    in a random horizontal direction every 3-6 s (none when not ``pushed``: the same
    requests alone). The same seed draws the same random numbers whatever the limits."""
    rng = np.random.default_rng(2000 + seed)
    segments: list[tuple[float, Command]] = []
    t = 0.0
    while t < duration:
        command = (0.0, 0.0, 0.0) if rng.uniform() < 0.2 else (
            float(rng.uniform(-limits.max_backward_speed, limits.max_forward_speed)),
            float(rng.uniform(-limits.max_lateral_speed, limits.max_lateral_speed)),
            float(rng.uniform(-limits.max_yaw_rate, limits.max_yaw_rate)))
        vx, vy, wz = (round(c, 3) for c in command)
        segments.append((round(t, 3), (vx, vy, wz)))
        t += float(rng.uniform(2.0, 4.0))
    pushes = []
    t = float(rng.uniform(3.0, 6.0))
    while t < duration - 1.0:
        force, heading = float(rng.uniform(0.0, 15.0)), float(rng.uniform(-np.pi, np.pi))
        pushes.append((round(t, 3), (round(force * float(np.cos(heading)), 2),
                                     round(force * float(np.sin(heading)), 2), 0.0)))
        t += float(rng.uniform(3.0, 6.0))
    if not pushed:
        return Scenario(f"random_requests_{duration:g}s", duration, tuple(segments))
    return Scenario(f"random_push_{duration:g}s", duration, tuple(segments), tuple(pushes))


def _library() -> dict[str, Scenario]:
    out: list[Scenario] = [
        Scenario("stand_60s", 60.0),
        Scenario("step_in_place_30s", 30.0, gait={"step_in_place": True}, steady=(5.0, 30.0)),
    ]
    directions = {"fwd": (1, 0), "back": (-1, 0), "left": (0, 1), "right": (0, -1)}
    # Push limits are measured in 5 N steps (issue 13): standing to 100 N, walking to 60 N.
    for d, (ux, uy) in directions.items():
        for f in range(5, 105, 5):
            out.append(_push(f"push_stand_{d}_{f}N", (f * ux, f * uy, 0.0), None, 2.0))
        for f in range(5, 65, 5):
            out.append(_push(f"push_walk_{d}_{f}N", (f * ux, f * uy, 0.0), (0.2, 0.0, 0.0),
                             6.0))
    for v in (0.1, 0.2):
        out.append(_walk(f"walk_fwd_{v:g}", (v, 0.0, 0.0)))
    out += [
        _walk("walk_back_0.1", (-0.1, 0.0, 0.0)),
        _walk("walk_left_0.1", (0.0, 0.1, 0.0)),
        _walk("walk_right_0.1", (0.0, -0.1, 0.0)),
        _walk("turn_spot_left_0.5", (0.0, 0.0, 0.5), duration=12.0),
        _walk("turn_spot_right_0.5", (0.0, 0.0, -0.5), duration=12.0),
        _walk("turn_walk_left_0.5", (0.1, 0.0, 0.5), duration=12.0),
        _walk("turn_walk_right_0.5", (0.1, 0.0, -0.5), duration=12.0),
        Scenario("stop_from_0.2", 9.0, ((0.0, (0.2, 0.0, 0.0)), (6.0, (0.0, 0.0, 0.0))),
                 steady=(3.0, 6.0), stop_at=6.0),
        random_profile(0),
        # --seeds 0 .. 19: twenty different profiles (issue 13's fall count).
        replace(random_push_profile(0, CommandFilterParams()), draw=random_push_profile),
        replace(random_push_profile(0, CommandFilterParams(), pushed=False),
                draw=partial(random_push_profile, pushed=False)),
    ]
    # Beyond the command filter's forward limit: the limit raised to the request.
    for v in (0.22, 0.25, 0.3, 0.35, 0.4):
        out.append(_walk(f"walk_fwd_{v:g}", (v, 0.0, 0.0),
                         command_filter={"max_forward_speed": v}))
    # Issue 13's speed targets (20 s; the filter's limits raised to the request).
    fast = {"max_forward_speed": 0.35, "max_backward_speed": 0.2, "max_lateral_speed": 0.15,
            "max_yaw_rate": 1.0}
    out += [_walk(name, command, command_filter=fast) for name, command in (
        ("walk_back_0.2", (-0.2, 0.0, 0.0)),
        ("walk_left_0.15", (0.0, 0.15, 0.0)),
        ("walk_right_0.15", (0.0, -0.15, 0.0)),
        ("turn_spot_left_1.0", (0.0, 0.0, 1.0)),
        ("turn_spot_right_1.0", (0.0, 0.0, -1.0)),
        ("walk_fwd_turn_left", (0.25, 0.0, 0.5)),
        ("walk_fwd_turn_right", (0.25, 0.0, -0.5)),
        ("walk_fwd_left", (0.25, 0.1, 0.0)),
        ("walk_fwd_right", (0.25, -0.1, 0.0)))]
    # teleop_twist_keyboard's diagonal keys at its default speeds (0.5 m/s, 1.0 rad/s),
    # u / o and, holonomic, U / O: beyond the limits on two axes, so the command filter
    # scales them onto its joint limit (the figures' ratios are to what it passes on).
    out += [_walk(name, command) for name, command in (
        ("teleop_fwd_turn_left", (0.5, 0.0, 1.0)),
        ("teleop_fwd_turn_right", (0.5, 0.0, -1.0)),
        ("teleop_fwd_left", (0.5, 0.5, 0.0)),
        ("teleop_fwd_right", (0.5, -0.5, 0.0)))]
    return {s.name: s for s in out}


SCENARIOS: dict[str, Scenario] = _library()


def steady_command(scenario: Scenario) -> Command | None:
    """The request over the steady window, when it is constant there."""
    if scenario.steady is None:
        return None
    lo, hi = (t + scenario.offset for t in scenario.steady)
    commands = {scenario.request(t) for t in np.linspace(lo, hi - 1e-3, 50)}
    return commands.pop() if len(commands) == 1 else None


def evaluate(scenario: Scenario, records: list[TickRecord]) -> dict:
    """The figures of one run of ``scenario`` (see :mod:`metrics`)."""
    out: dict = {"scenario": scenario.name, "seed": scenario.seed,
                 "offset": round(scenario.offset, 3), "duration": scenario.duration}
    out.update(metrics.run_figures(records))
    out["recovery_steps"] = records[-1].recovery_steps if records else 0
    out.update(metrics.stance_slip(records))
    out.update(metrics.stance_width(records))
    out.update(metrics.soles_touching(records))
    out.update(metrics.estimator_error(records))
    if scenario.steady is not None:
        start, end = scenario.steady
        window = (start + scenario.offset, end + scenario.offset)
        command = steady_command(scenario)
        filtered = metrics.steady_filtered_command(records, window)
        out["command"] = command
        out["filtered_command"] = filtered
        # Ratios to what the command filter passed on (the request, unless beyond limits).
        out.update(metrics.walking_figures(records, window,
                                           filtered if command is not None else None))
    if scenario.stop_at is not None:
        out["stop_time"] = metrics.stop_time(records, scenario.stop_at + scenario.offset)
    if scenario.pushes:
        out["survived"] = not out["fell"]
        out["push_excursion_mm"] = metrics.push_excursion(
            records, min(scenario.push_times()))
    return out


def run_scenario(scenario: Scenario, params: LoopParams | None = None
                 ) -> tuple[dict, list[TickRecord]]:
    """Run ``scenario`` in-process from ``params`` (the nodes' defaults with the
    simulator's sensor noise if None); returns (figures, records), the figures with the
    drives' (:meth:`Drives.figures`) and the hottest motor (°C, NaN without the model)."""
    loop = StackLoop(scenario.loop_params(params))
    records = loop.run(scenario.duration + scenario.offset,
                       lambda t: scenario.request(t), pushes=scenario.push_times())
    figures = evaluate(scenario, records)
    figures.update(loop.sim.drives.figures())
    temperature = loop.sim.drives.temperature
    figures["motor_temperature_max"] = (float(temperature.max())
                                        if np.isfinite(temperature).all() else float("nan"))
    return figures, records
