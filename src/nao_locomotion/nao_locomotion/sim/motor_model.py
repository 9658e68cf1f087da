"""NAO's joint drives as DC motors behind gearboxes: speed envelope, heat, stiffness cut.

Per motor joint (vectorised over the 25 motors, MOTOR_JOINTS order), from the motor
figures and the reduction ratio ``N`` of each drive (:data:`mujoco_model.GEARBOX`):

* **Torque–speed line.** A brushed DC motor at full voltage gives ``tau_s (1 - w / w_0)``
  at speed ``w``; at the joint ``tau_s = eta N tau_stall`` (gear efficiency ``eta``) and
  ``w_0 = w_noload / N``. The drive delivers at most that in the direction of motion
  and at most the stall torque (the current limit) either way::

      tau in [max(-s tau_s, -tau_s (1 + w / w_0)), min(s tau_s, tau_s (1 - w / w_0))]

  with ``s`` the stiffness (NAO's torque limit, 0..1). At ``w >= w_0`` the drive can no
  longer push forwards, so no joint exceeds its no-load speed under its own power.
* **Heat** (SimSpark-SPL's motor model): winding current ``I = tau / (eta N k_t)``,
  ``dT/dt = (I² R - C_t (T - T_env)) / C_h``, integrated (forward Euler) every
  ``thermal_period`` with the mean I² R of its steps (thermal time constants are
  tens of minutes; the stiffness cut follows at that period).
* **Stiffness cut when hot.** ``s = stiffness * derate(T)``: 1 below
  ``derate_start``, falling linearly to ``derate_min`` at ``derate_end`` and beyond, as
  NAO's motor boards cut stiffness automatically when a joint overheats.

Only the leg drives (Maxon RE-max 24, :data:`LEG_MOTOR`) heat up here; arm, wrist and hand
drives keep the ambient temperature (no published thermal figures; they carry little
load while walking).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.model.nao_description import LEG_JOINTS, MOTOR_JOINTS
from nao_locomotion.parameters import ParameterError, param
from nao_locomotion.sim.mujoco_model import GEARBOX

RPM = 2.0 * np.pi / 60.0  #: rad/s per rpm

#: No-load speed (rpm) and stall torque (N·m) of the arm, wrist and hand motors:
#: Aldebaran, "H25 - Motors - V 3.2" (doc.aldebaran.com/1-14/family/nao_h25/motors_h25_v32).
OTHER_MOTORS: dict[str, tuple[float, float]] = {
    "RE-max 17": (11900.0, 15.1e-3), "A-max 12": (12300.0, 1.52e-3), "GM20": (13206.0, 0.08e-3)}
LEG_MOTOR = "RE-max 24"


@dataclass(frozen=True)
class MotorParams:
    """The drive figures (legs: NAO V5/V6 motor types 1/5, Maxon RE-max 24); sources in
    the descriptions and docs/simulator.md. ``thermal_conductance`` and
    ``heat_capacity`` hold the (201.3, 130.85) drive figures."""

    motor_model: bool = param(False, "", "model the drives: torque-speed line, heat and "
                              "stiffness cut (false: the URDF effort limit at every speed)")
    leg_no_load_speed: float = param(8300.0, "rpm", "leg motor no-load speed (8,300-8,700 "
                                     "published for V5/V6)", 100.0, 50000.0)
    leg_stall_torque: float = param(0.065, "N·m", "leg motor stall torque (65-68 mNm "
                                    "published)", 0.001, 1.0)
    torque_constant: float = param(0.0214, "N·m/A", "leg motor torque per winding current "
                                   "(SimSpark-SPL's joint constants over the ratios)",
                                   0.001, 1.0)
    winding_resistance: float = param(6.44, "Ohm", "leg motor winding resistance "
                                      "(SimSpark-SPL)", 0.01, 100.0)
    gear_efficiency: float = param(0.8, "", "torque out / torque in of a gearbox (not "
                                   "published; an assumption)", 0.05, 1.0)
    thermal_conductance: tuple[float, ...] = param((0.0158, 0.0198), "W/K", "C_t of the "
                                                   "201.3 and 130.85 leg drives "
                                                   "(SimSpark-SPL)", 1e-5, 10.0)
    heat_capacity: tuple[float, ...] = param((27.2, 43.6), "J/K", "C_h of the 201.3 and "
                                             "130.85 leg drives (SimSpark-SPL)", 0.01, 1e4)
    ambient_temperature: float = param(27.0, "degC", "ambient temperature T_env "
                                       "(SimSpark-SPL)", -20.0, 60.0)
    initial_temperature: float = param(27.0, "degC", "leg motor temperature at reset",
                                       -20.0, 150.0)
    derate_start: float = param(70.0, "degC", "temperature at which the stiffness starts "
                                "to fall", 0.0, 200.0)
    derate_end: float = param(80.0, "degC", "temperature at and beyond which the "
                              "stiffness is derate_min", 0.0, 200.0)
    derate_min: float = param(0.3, "", "stiffness factor at and beyond derate_end",
                              0.0, 1.0)
    stiffness: float = param(1.0, "", "commanded stiffness of every joint, NAO's torque "
                             "limit", 0.0, 1.0)
    thermal_period: float = param(0.01, "s", "period of the motor temperature update",
                                  0.001, 10.0)

    def __post_init__(self):
        if len(self.thermal_conductance) != 2 or len(self.heat_capacity) != 2:
            raise ParameterError("thermal_conductance and heat_capacity need 2 values")
        if not self.derate_start < self.derate_end:
            raise ParameterError("derate_start must be below derate_end")


def _drive(name: str) -> tuple[str, float]:
    return GEARBOX[name[1:] if name[0] in "LR" and name[1:] in GEARBOX else name]


class MotorModel:
    """The 25 drives; ``reset()``, ``step(tau_cmd, w, dt)``; temperatures in °C.

    Attributes:
        peak_torque: (25,) stall torque at the joint ``eta N tau_stall`` (N·m).
        no_load_speed: (25,) joint no-load speed ``w_noload / N`` (rad/s).
        temperature: (25,) winding temperatures (°C).
        saturated: (25,) bool, the last command was outside the envelope.
    """

    def __init__(self, params: MotorParams, joint_names=MOTOR_JOINTS):
        self.params = p = params
        drives = [_drive(n) for n in joint_names]
        ratio = np.array([r for _, r in drives])
        no_load = np.array([p.leg_no_load_speed if m == LEG_MOTOR else OTHER_MOTORS[m][0]
                            for m, _ in drives]) * RPM
        stall = np.array([p.leg_stall_torque if m == LEG_MOTOR else OTHER_MOTORS[m][1]
                          for m, _ in drives])
        self.peak_torque = p.gear_efficiency * ratio * stall
        self.no_load_speed = no_load / ratio
        self._heats = np.array([n in LEG_JOINTS for n in joint_names])
        fast = ratio < 150.0  # the 130.85 leg drives; the 201.3 ones are the slow kind
        self._ct = np.where(fast, p.thermal_conductance[1], p.thermal_conductance[0])
        self._ch = np.where(fast, p.heat_capacity[1], p.heat_capacity[0])
        self._amps_per_nm = 1.0 / (p.gear_efficiency * ratio * p.torque_constant)
        self._line = self.peak_torque / self.no_load_speed
        self._neg_peak = -self.peak_torque
        self.reset()

    def reset(self) -> None:
        p = self.params
        self.temperature = np.where(self._heats, p.initial_temperature,
                                    p.ambient_temperature).astype(float)
        self.saturated = np.zeros(len(self.peak_torque), dtype=bool)
        self._tau_sq = np.zeros(len(self.peak_torque))
        self._elapsed = 0.0
        self._set_cap()

    def _set_cap(self) -> None:
        self._cap = self.stiffness() * self.peak_torque
        self._neg_cap = -self._cap

    def stiffness(self) -> np.ndarray:
        """(25,) effective stiffness: the command times the thermal cut (0..1)."""
        p = self.params
        hot = np.clip((self.temperature - p.derate_start) / (p.derate_end - p.derate_start),
                      0.0, 1.0)
        return p.stiffness * (1.0 - (1.0 - p.derate_min) * hot)

    def limits(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) (25,) joint torque bounds (N·m) at joint speeds ``w`` (rad/s)."""
        line = self._line * w
        # -peak - line is -(peak + line) exactly (IEEE rounding is symmetric).
        return (np.maximum(self._neg_cap, self._neg_peak - line),
                np.minimum(self._cap, self.peak_torque - line))

    def step(self, tau_cmd: np.ndarray, w: np.ndarray, dt: float) -> np.ndarray:
        """Joint torques (25,) delivered for the command at speeds ``w``; heats over ``dt``."""
        lower, upper = self.limits(w)
        tau = np.minimum(np.maximum(tau_cmd, lower), upper)
        self.saturated = tau != tau_cmd
        self._tau_sq += tau * tau
        self._elapsed += dt
        if self._elapsed >= self.params.thermal_period - 1e-12:
            self.heat(self._tau_sq * (dt / self._elapsed), self._elapsed)
            self._tau_sq[:] = 0.0
            self._elapsed = 0.0
        return tau

    def heat(self, tau_sq: np.ndarray, dt: float) -> None:
        """Integrate the temperatures over ``dt`` (s) at mean squared torques ``tau_sq``."""
        p = self.params
        power = tau_sq * self._amps_per_nm**2 * p.winding_resistance
        cooling = self._ct * (self.temperature - p.ambient_temperature)
        self.temperature += np.where(self._heats, dt * (power - cooling) / self._ch, 0.0)
        self._set_cap()
