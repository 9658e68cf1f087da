"""A recorded command log replays its run: the same physics, step for step."""

import numpy as np

from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.sim import Simulator
from nao_locomotion.sim.command_log import CommandLog
from nao_locomotion.sim.profiles import sim_profile


def test_a_saved_log_replays_the_recorded_run_exactly(tmp_path):
    params = sim_profile("nao")
    sim = Simulator(params)
    log = CommandLog()
    log.record(sim)
    times = np.arange(8) * 0.025
    knee = MOTOR_JOINTS.index("LKneePitch")
    trace = []
    for tick in range(15):
        q = np.tile(sim.controller.nominal, (8, 1))
        q[:, knee] += 0.2 * np.sin(4.0 * (sim.time + times))
        sim.controller.accept_plan(sim.time, MOTOR_JOINTS, times, q, np.zeros_like(q),
                                   [[]] * 8, sim.time)
        for sole, fz in (("l_sole", 20.0 + tick), ("r_sole", 32.0 - tick)):
            sim.controller.accept_wrench(sole, sole, sim.time, [0, 0, fz, 0, 0, 0], sim.time)
        for _ in range(2):
            sim.step(10)
            trace.append((sim.observation().fsr["l_sole"], sim.data.qpos.copy()))
    assert len(log.plans) == 15 and len(log.wrenches) == 30 and log.last_step == 280
    log.save(tmp_path / "log.npz")

    replayed = Simulator(params)
    again = []

    def after_step(s):
        if s.step_count % 10 == 0:
            again.append((s.observation().fsr["l_sole"], s.data.qpos.copy()))

    CommandLog.load(tmp_path / "log.npz").replay(replayed, 300, after_step)
    assert replayed.step_count == sim.step_count
    for (fsr, qpos), (fsr_again, qpos_again) in zip(trace, again, strict=True):
        assert np.array_equal(qpos, qpos_again) and np.array_equal(fsr, fsr_again)
