"""The 25 drives between the low level's torque commands and the joints, and their figures.

``ideal`` (no motor model, no play): the commanded torques, already clipped to the URDF
effort limits by the low level, reach the joints. With the NAO models: the motor model
(:mod:`motor_model`: speed envelope, heat, stiffness cut) delivers what the motors can,
and the gearbox play (:mod:`joint_play`) decides when it reaches the joint.

Figures accumulated since :meth:`Drives.reset_stats` (for the scenario tables):
the share of (leg joint, step) samples at a torque limit, the largest true joint speed
and the share of leg samples above the no-load speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.model.nao_description import LEG_JOINTS, MOTOR_JOINTS
from nao_locomotion.parameters import param
from nao_locomotion.sim.joint_play import JointPlay
from nao_locomotion.sim.motor_model import MotorModel, MotorParams

#: The joints B-Human measured the play of (1.0–1.4° on a good robot while walking).
PITCH_JOINTS = tuple(f"{s}{j}" for s in "LR" for j in ("HipPitch", "KneePitch", "AnklePitch"))


@dataclass(frozen=True)
class PlayParams:
    """Gearbox play (units, ranges and meanings on the fields)."""

    play: float = param(0.0, "rad", "gearbox play of each of play_joints (1.2 deg = "
                        "0.0209 rad; B-Human: 1.0-1.4 deg on a good robot)", 0.0, 0.2)
    play_joints: tuple[str, ...] = param(PITCH_JOINTS, "", "the motor joints with play")


class Drives:
    """``reset()``, ``step(tau_cmd, v, a, dt) -> joint torques`` (MOTOR_JOINTS order).

    ``figures=False`` skips accumulating the figures (a node that never reports them);
    :meth:`figures` then raises.
    """

    def __init__(self, motor: MotorParams, play: PlayParams, effort: np.ndarray,
                 armature: np.ndarray, figures: bool = True):
        self.keeps_figures = figures
        self.motor = MotorModel(motor) if motor.motor_model else None
        self.play = None
        if play.play > 0.0:
            gaps = np.array([play.play if n in play.play_joints else 0.0 for n in MOTOR_JOINTS])
            self.play = JointPlay(gaps, armature)
        self.no_load_speed = (self.motor.no_load_speed if self.motor is not None
                              else np.full(len(MOTOR_JOINTS), np.nan))
        self.effort = effort
        self._legs = np.array([n in LEG_JOINTS for n in MOTOR_JOINTS])
        self.motor_torque = np.zeros(len(MOTOR_JOINTS))
        self.reset()

    @property
    def ideal(self) -> bool:
        return self.motor is None and self.play is None

    @property
    def temperature(self) -> np.ndarray:
        """(25,) winding temperatures (°C); NaN without the motor model."""
        if self.motor is None:
            return np.full(len(MOTOR_JOINTS), np.nan)
        return self.motor.temperature.copy()

    def reset(self) -> None:
        for part in (self.motor, self.play):
            if part is not None:
                part.reset()
        self.reset_stats()

    def reset_stats(self) -> None:
        self._steps = 0
        self._saturated = np.zeros(len(MOTOR_JOINTS), dtype=int)
        self._over_no_load = np.zeros(len(MOTOR_JOINTS), dtype=int)
        self.speed_max = np.zeros(len(MOTOR_JOINTS))

    def step(self, tau_cmd: np.ndarray, clipped: np.ndarray, v: np.ndarray,
             a: np.ndarray | None, dt: float) -> np.ndarray:
        """Joint torques (N·m) from the commands ``tau_cmd`` (``clipped``: the low level
        clipped them) at true joint speeds ``v`` and accelerations ``a`` (only the play
        needs them; None without play)."""
        tau = tau_cmd if self.motor is None else self.motor.step(tau_cmd, v, dt)
        self.motor_torque = tau
        if self.keeps_figures:
            speed = np.abs(v)
            if self.motor is None:
                self._saturated += clipped
            else:
                self._saturated += clipped | self.motor.saturated
                self._over_no_load += speed > self.motor.no_load_speed
            self._steps += 1
            np.maximum(self.speed_max, speed, out=self.speed_max)
        if self.play is not None:
            assert a is not None, "the play needs the joint accelerations"
            tau = self.play.step(tau, a, dt)
        return tau

    def figures(self) -> dict[str, float]:
        """Torque-saturation share and speed figures of the legs since the last reset."""
        if not self.keeps_figures:
            raise RuntimeError("these drives keep no figures (figures=False)")
        n = max(1, self._steps * int(self._legs.sum()))
        ratio = self.speed_max[self._legs] / self.no_load_speed[self._legs]
        over = self._over_no_load[self._legs].sum() / n
        return {"torque_saturation_share": self._saturated[self._legs].sum() / n,
                "over_no_load_share": over if self.motor else float("nan"),
                "leg_speed_max": float(self.speed_max[self._legs].max()),
                "leg_speed_over_no_load_max": float(np.nanmax(ratio))
                if self.motor else float("nan")}
