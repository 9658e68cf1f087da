"""The velocity command filter: what a `/cmd_vel` request becomes before the gait uses it.

A request (vx, vy forward/left in m/s, wz yaw rate in rad/s, all in the torso's heading
frame) is refused whole when any component is NaN or infinite. Otherwise a request beyond
the robot's limits is scaled down along its own direction, so the robot still goes where
it was pointed (a path's curvature wz/vx is kept), onto the limit surface
``‖(‖(c_x, c_y)‖_q, c_z)‖_p = 1`` of its components c normalised by their axis limits
(vx by the forward or the backward limit; an axis whose limit is 0 is dropped first;
``‖a‖_p = (Σ |a_i|^p)^(1/p)``). For p = 2 and q = 2 that is an ellipsoid; each axis alone
still reaches its limit, but the swing leg's joint speed is shared by the step's length,
width and turn, so full speed on two axes at once asks for more than the motors give
(forward 0.25 m/s with 0.5 rad/s fell where each alone walks, docs/walking.md), and
forward with sideways reaches less still (0.25 m/s with 0.1 m/s, inside the ellipse, made
0.76–0.79 of v_y), hence the smaller q there, set from what walks. A large exponent
approaches per-axis clamping. The filtered command then moves toward the request at
bounded acceleration (separate, usually larger, deceleration limits so a stop is quick),
which gives the speed ramp the walk needs to start; a command that the per-axis ramps
carry beyond the joint limit is scaled back.

A request older than ``command_timeout`` is replaced by zero, so the robot stops when the
process publishing ``/cmd_vel`` dies or goes quiet. The default, 1 s, is chosen for
teleop_twist_keyboard, which publishes only on key presses: holding a key repeats it at
the keyboard's rate after its initial delay (X.Org's default: 660 ms, then 25 Hz, see
``xset q``), and the timeout must outlast that delay or a held key would stutter.
``stop()`` brings the robot to a standing stop (the target is zero and requests are
ignored, the command ramps down at the deceleration limits, the gait finishes its step
and stands) until ``resume()``; after a resume the target stays zero until the next
request.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nao_locomotion.parameters import param


@dataclass(frozen=True)
class CommandFilterParams:
    """Velocity limits, acceleration limits and the request timeout of the filter."""

    max_forward_speed: float = param(0.35, "m/s", "largest forward speed vx (the fastest "
                                     "walk without a fall on five start phases on the "
                                     "shipped nao profile, docs/walking.md)", 0.0, 1.0)
    max_backward_speed: float = param(0.2, "m/s", "largest backward speed -vx", 0.0, 1.0)
    max_lateral_speed: float = param(0.15, "m/s", "largest sideways speed |vy|", 0.0, 1.0)
    max_yaw_rate: float = param(1.0, "rad/s", "largest turning rate |wz| (on the spot; "
                                "combined with a speed the joint limit below holds)",
                                0.0, 3.0)
    combined_limit_exponent: float = param(2.0, "", "exponent p of the joint limit of "
                                           "combined requests: (s^p + |wz / limit|^p) <= 1, "
                                           "s the forward-sideways size below (2: an "
                                           "ellipse; larger values approach the per-axis "
                                           "limits alone)", 1.0, 100.0)
    side_limit_exponent: float = param(1.2, "", "exponent q of the joint limit's forward-"
                                       "sideways size s = (|vx / limit|^q + |vy / limit|^q)"
                                       "^(1/q) (2: at 0.25 m/s forward with 0.1 m/s "
                                       "sideways, inside the ellipse, the walk made "
                                       "0.76-0.79 of v_y; on q = 1.2's limit, 0.95-1.05, "
                                       "docs/walking.md 'The sideways share')", 1.0, 100.0)
    max_linear_acceleration: float = param(0.2, "m/s^2", "acceleration limit of vx and vy "
                                           "when speeding up (0.2: 1 s ramp to 0.2 m/s)",
                                           0.01, 10.0)
    max_linear_deceleration: float = param(0.5, "m/s^2", "acceleration limit of vx and vy "
                                           "when slowing down", 0.01, 10.0)
    max_yaw_acceleration: float = param(0.5, "rad/s^2", "acceleration limit of wz (speeding "
                                        "up and slowing down)", 0.01, 20.0)
    command_timeout: float = param(1.0, "s", "a request older than this is replaced by zero "
                                   "(the publisher died or went quiet; 0 disables). 1 s "
                                   "outlasts a keyboard's auto-repeat delay (X.Org: 660 ms), "
                                   "so a key held in teleop_twist_keyboard, which publishes "
                                   "only on key presses, drives without a stutter",
                                   0.0, 60.0)


@dataclass(frozen=True)
class VelocityCommand:
    """A planar base velocity: vx, vy (m/s) and wz (rad/s) in the heading frame."""

    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0

    def as_array(self) -> np.ndarray:
        return np.array([self.vx, self.vy, self.wz])

    def is_zero(self, deadband: float = 1e-3) -> bool:
        """True when every component is within ``deadband`` (m/s or rad/s) of zero."""
        return bool(np.all(np.abs(self.as_array()) <= deadband))


@dataclass(frozen=True)
class FilteredCommand:
    """The filter's output at one instant.

    Attributes:
        command: the acceleration-limited command the gait and MPC should follow.
        target: the accepted (clamped) request the filter is moving toward.
    """

    command: VelocityCommand
    target: VelocityCommand


@dataclass(frozen=True)
class RequestVerdict:
    """What happened to one request: accepted as is, clamped, or refused (with why)."""

    accepted: bool
    clamped: bool
    reason: str = ""


class VelocityCommandFilter:
    """Refuse non-finite requests, clamp to limits, rate-limit toward the request.

    ``request(...)`` records a new target; ``step(t)`` advances the filtered command to
    time ``t`` (s, the clock in use) and returns it.
    """

    def __init__(self, params: CommandFilterParams | None = None):
        self.params = params or CommandFilterParams()
        #: an operator's stop; it outlasts reset() (a clock reset is no resume)
        self.stopped = False
        self.reset()

    def reset(self) -> None:
        self._target = np.zeros(3)
        self._command = np.zeros(3)
        self._t_last: float | None = None
        self._t_request: float | None = None

    @property
    def command(self) -> VelocityCommand:
        """The filtered command of the last step."""
        return VelocityCommand(*map(float, self._command))

    def stop(self) -> None:
        """Ramp to a standing stop and ignore requests until :meth:`resume`."""
        self.stopped = True
        self._target = np.zeros(3)

    def resume(self) -> None:
        """Take requests again; the target stays zero until the next one."""
        self.stopped = False

    def request(self, vx: float, vy: float, wz: float, t: float) -> RequestVerdict:
        """Take a new request at time ``t`` (s); non-finite requests are refused whole."""
        raw = np.array([vx, vy, wz], dtype=float)
        if not np.all(np.isfinite(raw)):
            return RequestVerdict(False, False,
                                  f"refused non-finite velocity request {raw.tolist()}; "
                                  "keeping the previous command")
        if self.stopped:
            return RequestVerdict(False, False, f"ignored velocity request {raw.tolist()}: "
                                                "stopped until resumed")
        limited = self._within_limits(raw)
        self._target = limited
        self._t_request = t
        if np.array_equal(limited, raw):
            return RequestVerdict(True, False)
        low, high = self._limits()
        return RequestVerdict(True, True, f"clamped velocity request {raw.tolist()} to "
                                          f"{np.round(limited, 4).tolist()} (limits "
                                          f"{low.tolist()}..{high.tolist()}, combined: "
                                          "||(||(vx, vy)/limit||_q, wz/limit)||_p <= 1, "
                                          f"q = {self.params.side_limit_exponent:g}, p = "
                                          f"{self.params.combined_limit_exponent:g})")

    def _limits(self) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        return (np.array([-p.max_backward_speed, -p.max_lateral_speed, -p.max_yaw_rate]),
                np.array([p.max_forward_speed, p.max_lateral_speed, p.max_yaw_rate]))

    def _within_limits(self, command: np.ndarray) -> np.ndarray:
        """``command`` scaled along its direction onto the limit surface if beyond it."""
        low, high = self._limits()
        limit = np.where(command >= 0.0, high, -low)
        command = np.where(limit > 0.0, command, 0.0)
        normalised = np.divide(np.abs(command), limit, out=np.zeros(3), where=limit > 0.0)
        linear = _norm(normalised[:2], self.params.side_limit_exponent)
        size = _norm(np.array([linear, normalised[2]]), self.params.combined_limit_exponent)
        return command if size <= 1.0 else command / size

    def step(self, t: float) -> FilteredCommand:
        """Advance the rate-limited command to time ``t`` (s) and return it.

        A time earlier than the previous step (a clock reset) restarts from rest.
        """
        if self._t_last is not None and t < self._t_last:
            self.reset()
        dt = 0.0 if self._t_last is None else t - self._t_last
        self._t_last = t
        timeout = self.params.command_timeout
        if timeout > 0.0 and self._t_request is not None and t - self._t_request > timeout:
            self._target = np.zeros(3)
        p = self.params
        delta = self._target - self._command
        speeding_up = np.abs(self._target) > np.abs(self._command)
        same_sign = np.sign(self._target) * np.sign(self._command) >= 0.0
        lin_limit = np.where(speeding_up[:2] & same_sign[:2], p.max_linear_acceleration,
                             p.max_linear_deceleration)
        limit = np.append(lin_limit, p.max_yaw_acceleration) * dt
        # Each axis ramps on its own, so between two targets within the joint limit the
        # command can pass a corner beyond it (one axis still fast, the other already up).
        self._command = self._within_limits(self._command + np.clip(delta, -limit, limit))
        return FilteredCommand(VelocityCommand(*map(float, self._command)),
                               VelocityCommand(*map(float, self._target)))


def _norm(values: np.ndarray, exponent: float) -> float:
    """(Σ |v_i|^p)^(1/p) of non-negative ``values``, factored by the largest (a huge
    request raised to p would overflow)."""
    largest = float(values.max())
    if largest <= 0.0:
        return 0.0
    return largest * float(np.sum((values / largest) ** exponent)) ** (1.0 / exponent)
