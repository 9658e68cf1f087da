"""Simulator profiles: ``ideal`` (the simulator as it was, every NAO model off) and ``nao``.

``nao`` switches on, with the figures documented in ``docs/simulator.md``:

* drives: the RE-max 24 leg motors' torque–speed line, heat and stiffness cut
  (:class:`MotorParams` defaults), gearbox friction 3.3 % of the effort limit (0.1 N·m
  on the legs), 1.2° play at the hip, knee and ankle pitch joints;
* timing: a 10 ms transport delay from the low level to the motor boards, which take
  the whole-body feed-forward once per 10 ms DCM cycle;
* sensors: 12-bit encoders, velocities differentiated over the 10 ms DCM cycle, FSR
  noise/offset/nonlinearity, gyro bias drift, an IMU angle without yaw.

The plant errors (:mod:`plant_errors`) and the ``stiffness`` interface are separate
settings on top of either profile.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from nao_locomotion.parameters import build, parameter_values
from nao_locomotion.sim.simulator import SimParams

PROFILES = ("ideal", "nao")

#: B-Human's ~36 ms from command to measured effect are 3 frames of 12 ms: the frame
#: the command is computed in, the cycle that takes it to the motor boards and the one
#: bringing the measurement back. The middle one is this delay; the stack's control
#: tick and the sensor publishing are the other two.
TRANSPORT_DELAY = 0.01  #: s
DCM_PERIOD = 0.01  #: s, NAO's DCM cycle (nao_facts.md)
JOINT_PLAY = float(np.radians(1.2))  #: rad, B-Human: 1.0–1.4° on a good robot
GEAR_FRICTION = 0.033  #: of the effort limit: 0.1 N·m on the legs (SimSpark-SPL)
NAO_GYRO_BIAS_STD = 0.001  #: rad/s, turn-on bias per axis after calibration
NAO_GYRO_BIAS_WALK = 2e-4  #: rad/s/sqrt(s)

#: The simulator parameters (by name, see :class:`SimParams`) the ``nao`` profile sets.
NAO: dict[str, Any] = {
    "gear_friction": GEAR_FRICTION,
    "transport_delay": TRANSPORT_DELAY,
    "feedforward_period": DCM_PERIOD,
    "motor_model": True,
    "play": JOINT_PLAY,
    "encoder_bits": 12,
    "fsr_noise_std": 0.1,
    "fsr_offset_std": 0.3,
    "fsr_nonlinearity": -0.1,
    "gyro_bias_std": NAO_GYRO_BIAS_STD,
    "gyro_bias_walk": NAO_GYRO_BIAS_WALK,
    "measures_yaw": False,
}


def sim_profile(name: str, base: SimParams | None = None) -> SimParams:
    """``base`` (default :class:`SimParams`) with the profile ``name`` applied: each of
    the profile's parameters that ``base`` leaves at its default takes the profile's
    value; one set to another value keeps it."""
    base = base or SimParams()
    if name == "ideal":
        return base
    if name != "nao":
        raise ValueError(f"profile must be one of {PROFILES}, not {name!r}")
    values, defaults = parameter_values(base), parameter_values(SimParams())
    for key, value in NAO.items():
        if values[key] == defaults[key]:
            values[key] = value
    return build(SimParams, values)
