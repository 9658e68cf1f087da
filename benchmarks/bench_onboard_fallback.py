"""Benchmark of the low level's onboard fallback: the planner goes silent mid-walk.

In-process (:class:`StackLoop`, sim-time lockstep, MPC on the estimate): walk at
``--speed`` m/s, then the MPC stops answering at one of ``--phases`` points spread over
one gait cycle (left and right swings, double support); the simulator, estimator and
gait scheduler go on. After ``--down`` s of sim time a fresh MPC (reset, as a respawned
node) takes over again and the walk goes on for ``--after`` s. Per fallback mode and
settle time it prints one JSON line: falls, the time from the last plan to the safe
state (the watchdog's ``command_timeout`` plus the settle time, and the time until the
torso's horizontal speed is below 0.02 m/s with both soles loaded), and whether the
walk resumed (distance walked in the ``--after`` s).

    python benchmarks/bench_onboard_fallback.py --modes hold stand:0.4 step_down:0.4:0
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np

from nao_locomotion.loop.stack_loop import LoopParams, StackLoop
from nao_locomotion.sim import SimParams
from nao_locomotion.sim.profiles import PROFILES, sim_profile

#: Gait cycle: two swings of 0.3 s and two double supports of 0.1 s.
CYCLE = 0.8
#: A sole carries its share when its FSRs read more than this (N).
LOADED = 5.0
STILL = 0.02  # m/s


def silent_tick(loop: StackLoop, profile) -> tuple[float, bool, np.ndarray, float]:
    """One control period with the MPC down: the simulator, estimator and gait go on.
    Returns (time, fallen, soles' normal forces, torso horizontal speed)."""
    for _ in range(loop._samples_per_tick):
        loop.sim.step(loop._sensor_steps)
        loop._feed_estimator()
    obs, t = loop.last_observation, loop.sim.time
    loop.command_filter.request(*profile(t), t)
    est = loop.estimate
    contact = (bool(est.contact[0]), bool(est.contact[1])) if est.valid else None
    from nao_locomotion.gait import GaitObservation
    loop.gait.step(GaitObservation(loop.command_filter.step(t), contact), t)
    forces = np.array([obs.true_sole_wrench[s][2] for s in ("l_sole", "r_sole")])
    speed = float(np.linalg.norm(obs.base_lin_vel[:2]))
    return t, obs.fallen, forces, speed


def run_case(mode: str, settle: float, centering: float, kill_at: float, args) -> dict:
    base = SimParams()
    low = dataclasses.replace(base.low_level, fallback=mode,
                              fallback_settle_time=settle, fallback_centering=centering)
    sim = sim_profile(args.profile, dataclasses.replace(base, low_level=low))
    loop_params = LoopParams(sim=sim)
    if not sim.imu.measures_yaw:  # an IMU without yaw: the estimator integrates it
        loop_params = dataclasses.replace(loop_params, estimator=dataclasses.replace(
            loop_params.estimator, yaw_source="gyro"))
    loop = StackLoop(loop_params)
    def profile(t):
        return (args.speed if t >= 0.5 else 0.0, 0.0, 0.0)
    records = loop.run(kill_at, profile)
    if records[-1].fallen:
        return {"fell": True, "fell_before_kill": True}
    t_kill = records[-1].t
    swing = [not c for c in records[-1].schedule_contact]
    safe_at, fell_at = None, None
    while loop.sim.time < t_kill + args.down - 1e-9:
        t, fallen, forces, speed = silent_tick(loop, profile)
        if fallen:
            fell_at = t
            break
        if safe_at is None and speed < STILL and np.all(forces > LOADED):
            safe_at = t
    out = {"kill_phase": round((kill_at % CYCLE) / CYCLE, 3), "swinging": swing,
           "fell": fell_at is not None,
           "fell_after": None if fell_at is None else round(fell_at - t_kill, 3),
           "still_after": None if safe_at is None else round(safe_at - t_kill, 3)}
    if fell_at is not None:
        return out
    loop.mpc_tick.reset()  # a respawned MPC knows nothing of the previous plans
    x0 = loop.last_observation.base_pos[0]
    after = loop.run(args.after, profile)
    out["fell_after_resume"] = after[-1].fallen
    out["walked_after_resume"] = round(float(after[-1].true_position[0] - x0), 3)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--modes", nargs="+", default=["hold", "stand:0.4"],
                        help="fallback[:settle_time[:centering]]")
    parser.add_argument("--speed", type=float, default=0.2)
    parser.add_argument("--profile", choices=sorted(PROFILES), default="ideal",
                        help="simulator profile")
    parser.add_argument("--walk", type=float, default=3.0, help="walk before the kill (s)")
    parser.add_argument("--phases", type=int, default=8)
    parser.add_argument("--down", type=float, default=2.0, help="MPC down (s of sim time)")
    parser.add_argument("--after", type=float, default=3.0, help="walk after it is back (s)")
    args = parser.parse_args()
    for spec in args.modes:
        mode, settle, centering = [*spec.split(":"), "", ""][:3]
        settle_time, centre = float(settle or 0.4), float(centering or 1.0)
        cases = [run_case(mode, settle_time, centre, args.walk + k * CYCLE / args.phases,
                          args) for k in range(args.phases)]
        falls = sum(c["fell"] for c in cases)
        still = [c["still_after"] for c in cases if c.get("still_after") is not None]
        resumed = [c for c in cases if not c["fell"]]
        print(json.dumps({
            "fallback": mode, "settle_time": settle_time, "centering": centre,
            "profile": args.profile,
            "speed": args.speed,
            "cases": len(cases), "falls": falls,
            "still_after_median_s": float(np.median(still)) if still else None,
            "still_after_max_s": max(still) if still else None,
            "falls_after_resume": sum(c.get("fell_after_resume", False) for c in resumed),
            "walked_after_resume_min_m": min((c["walked_after_resume"] for c in resumed
                                              if "walked_after_resume" in c), default=None),
            "per_case": cases}), flush=True)


if __name__ == "__main__":
    main()
