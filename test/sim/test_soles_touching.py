"""The simulator reports when the two feet touch each other (MuJoCo ground truth)."""

import mujoco

from nao_locomotion.model import MOTOR_JOINTS
from nao_locomotion.sim import SimParams, Simulator

#: Hip roll (rad) that swings each leg inwards: the soles, 10 cm apart standing, then
#: overlap by several centimetres (legs about 0.3 m long).
INWARD_ROLL = 0.3


def test_standing_soles_do_not_touch_and_rolled_in_legs_do():
    sim = Simulator(SimParams(settle_time=0.05))
    sim.step(10)
    assert not sim.observation().soles_touching
    qpos = sim.data.qpos
    qpos[sim.mj.motor_qpos[MOTOR_JOINTS.index("LHipRoll")]] = -INWARD_ROLL
    qpos[sim.mj.motor_qpos[MOTOR_JOINTS.index("RHipRoll")]] = INWARD_ROLL
    mujoco.mj_forward(sim.model, sim.data)
    feet = set(sim.mj.foot_geoms.values())
    pairs = {frozenset((int(c.geom1), int(c.geom2))) for c in sim.data.contact[:sim.data.ncon]}
    assert frozenset(feet) in pairs  # MuJoCo itself has the feet in contact
    assert sim.observation().soles_touching
