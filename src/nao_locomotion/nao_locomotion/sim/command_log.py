"""The commands a simulator's low level took, by physics step: record, save, replay.

A run's plans and sole wrenches, each with the step count at which the low level took
it (:attr:`Simulator.step_count`), replay the run in another :class:`Simulator` of the
same parameters: the physics is deterministic, so the replayed run is the recorded one
(the sensor-noise draws too, when the observations are read at the same steps). Used
to benchmark and test the simulator on a walking closed loop without the MPC.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable

import numpy as np

from nao_locomotion.model.nao_description import SOLE_FRAMES
from nao_locomotion.sim.simulator import Simulator


class CommandLog:
    """Plans and sole wrenches in the order the low level took them.

    ``plans``: (step, t0, joint names, times (k,), positions (k, n), velocities (k, n),
    t_now); ``wrenches``: (step, sole, stamp, wrench (6,), t_now); steps are the
    simulator's step counts, times in s of sim time. Accelerations are not kept (the
    stack sends none).
    """

    def __init__(self):
        self.plans: list[tuple] = []
        self.wrenches: list[tuple] = []

    def record(self, sim: Simulator) -> None:
        """Log every plan and wrench ``sim``'s low level takes from now on."""
        controller = sim.controller
        accept_plan, accept_wrench = controller.accept_plan, controller.accept_wrench

        def plan(t0, names, times, positions, velocities, accelerations, t_now):
            if any(len(a) for a in accelerations):
                raise ValueError("the command log keeps no accelerations")
            out = accept_plan(t0, names, times, positions, velocities, accelerations, t_now)
            self.plans.append((sim.step_count, float(t0), tuple(names),
                               np.array(times, float), np.array(positions, float),
                               np.array(velocities, float), float(t_now)))
            return out

        def wrench(sole, frame_id, stamp, value, t_now):
            out = accept_wrench(sole, frame_id, stamp, value, t_now)
            self.wrenches.append((sim.step_count, sole, float(stamp),
                                  np.array(value, float), float(t_now)))
            return out

        # Instance attributes shadow the methods: every caller's commands pass the log.
        setattr(controller, "accept_plan", plan)  # noqa: B010
        setattr(controller, "accept_wrench", wrench)  # noqa: B010

    @property
    def last_step(self) -> int:
        return max([p[0] for p in self.plans] + [w[0] for w in self.wrenches] + [0])

    def replay(self, sim: Simulator, n_steps: int,
               after_step: Callable[[Simulator], None] | None = None) -> None:
        """Step ``sim`` ``n_steps`` times from its current step count, handing it each
        logged command at its step; ``after_step(sim)`` runs after every step (before
        that step's commands, as the recording loop observes before it delivers)."""
        plans = sorted(self.plans, key=lambda p: p[0])
        wrenches = sorted(self.wrenches, key=lambda w: w[0])
        ip = iw = 0
        end = sim.step_count + n_steps
        while True:
            now = sim.step_count
            while ip < len(plans) and plans[ip][0] <= now:
                _, t0, names, times, q, v, t_now = plans[ip]
                sim.controller.accept_plan(t0, names, times, q, v, [[]] * len(times), t_now)
                ip += 1
            while iw < len(wrenches) and wrenches[iw][0] <= now:
                _, sole, stamp, value, t_now = wrenches[iw]
                sim.controller.accept_wrench(sole, sole, stamp, value, t_now)
                iw += 1
            if now >= end:
                return
            sim.step(1)
            if after_step is not None:
                after_step(sim)

    def save(self, path: str | pathlib.Path) -> None:
        names = sorted({p[2] for p in self.plans})
        np.savez_compressed(
            path, names=np.array(names, dtype=str).reshape(len(names), -1),
            plan_step=np.array([p[0] for p in self.plans], int),
            plan_t0=np.array([p[1] for p in self.plans]),
            plan_names=np.array([names.index(p[2]) for p in self.plans], int),
            plan_points=np.array([len(p[3]) for p in self.plans], int),
            plan_times=np.concatenate([p[3] for p in self.plans]),
            plan_q=np.concatenate([p[4] for p in self.plans]),
            plan_v=np.concatenate([p[5] for p in self.plans]),
            plan_now=np.array([p[6] for p in self.plans]),
            wrench_step=np.array([w[0] for w in self.wrenches], int),
            wrench_sole=np.array([SOLE_FRAMES.index(w[1]) for w in self.wrenches], int),
            wrench_stamp=np.array([w[2] for w in self.wrenches]),
            wrench=np.array([w[3] for w in self.wrenches]).reshape(-1, 6),
            wrench_now=np.array([w[4] for w in self.wrenches]))

    @classmethod
    def load(cls, path: str | pathlib.Path) -> CommandLog:
        d = np.load(path)
        log = cls()
        names = [tuple(str(n) for n in row) for row in d["names"]]
        ends = np.cumsum(d["plan_points"])
        for i, end in enumerate(ends):
            rows = slice(end - d["plan_points"][i], end)
            log.plans.append((int(d["plan_step"][i]), float(d["plan_t0"][i]),
                              names[d["plan_names"][i]], d["plan_times"][rows],
                              d["plan_q"][rows], d["plan_v"][rows], float(d["plan_now"][i])))
        for i in range(len(d["wrench_step"])):
            log.wrenches.append((int(d["wrench_step"][i]), SOLE_FRAMES[d["wrench_sole"][i]],
                                 float(d["wrench_stamp"][i]), d["wrench"][i],
                                 float(d["wrench_now"][i])))
        return log
