"""The ``mujoco_sim`` node's parameters: the core's :class:`SimParams` and
:class:`PacingParams`, and the node's own.

The schema is generated from the dataclasses (``nao_locomotion.parameters``), so the
node's defaults are the core's; the node builds its :class:`SimParams` and
:class:`PacingParams` from the validated values by name, and applies ``profile`` to the
former (``nao_locomotion.sim.profiles.sim_profile``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from nao_locomotion.parameters import Param, param, schema
from nao_locomotion.sim.pacer import PacingParams
from nao_locomotion.sim.profiles import PROFILES
from nao_locomotion.sim.simulator import SimParams
from nao_ros_common.process_priority import NICE_ADJUSTMENT_DOC


@dataclass(frozen=True)
class SimNodeParams:
    """What the node adds to the simulator and its pacing: the profile, publication,
    logging, video."""

    profile: str = param("nao", "", "simulator profile: nao (NAO's motors, play, friction, "
                         "10 ms transport delay, 12-bit encoders, FSR and gyro errors, no yaw "
                         "in the IMU angle; docs/simulator.md: it sets those parameters left "
                         "at their defaults; bringup and the launch file then set the state "
                         "estimator's yaw_source to gyro) or ideal (no drive, delay or sensor "
                         "models)", choices=PROFILES)

    publish_rate: float = param(100.0, "Hz", "rate of /clock, /joint_states, /imu, foot "
                                "wrenches and ground truth (sim time); 100 = NAO's DCM cycle "
                                "(the low level runs every physics step regardless)",
                                1.0, 1000.0)
    stats_period: float = param(5.0, "s", "wall period of the real-time-factor log",
                                0.5, 3600.0)
    video_path: str = param("", "", "render the run to this MP4/GIF file (empty: off)")
    video_fps: float = param(25.0, "Hz", "video frame rate (sim time)", 1.0, 60.0)
    video_width: int = param(640, "px", "video width", 64, 1920)
    video_height: int = param(480, "px", "video height", 64, 1080)
    nice_adjustment: int = param(0, *NICE_ADJUSTMENT_DOC)


SCHEMA: tuple[Param, ...] = schema(SimParams, PacingParams, SimNodeParams)


def check_consistency(p: dict[str, Any]) -> list[str]:
    """Cross-parameter problems of the node (each a message); empty when consistent."""
    errors = []
    dt = p["timestep"]
    for name, period in (("control_period", p["control_period"]),
                         ("1/publish_rate", 1.0 / p["publish_rate"])):
        steps = period / dt
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            errors.append(f"{name} ({period} s) must be a whole number of timesteps ({dt} s)")
    return errors
