"""``teleop_keyboard``: drive the robot from a terminal, publishing geometry_msgs/Twist.

The keys are teleop_twist_keyboard's, so its users feel at home::

    u i o      forward-left, forward, forward-right (turning)
    j k l      turn left, stop, turn right
    m , .      backward-right, backward, backward-left (turning)
    U I O      holonomic: forward-left, forward, forward-right (sideways, no turn)
    J K L      sideways left, stop, sideways right
    M < >      backward-left, backward, backward-right
    q / z      all speeds x1.1 / x0.9;  w / x linear only;  e / c turning only
    space, k   stop;   Ctrl-C   quit (publishes a stop first)

Publishes ``/cmd_vel`` on every key press and, with ``repeat_rate`` > 0 (10 Hz by
default), repeats the current command at that rate: the gait scheduler zeroes a command
older than its ``command_timeout`` (1 s), and a steady repeat keeps a command alive
however long the operator leaves the keys alone, while its death stops the robot. The
terminal is put in cbreak mode (no echo, keys unbuffered) and restored on exit. Needs a
terminal on stdin.
"""

from __future__ import annotations

import os
import select
import sys
import termios
import tty
from dataclasses import dataclass

from geometry_msgs.msg import Twist
from rclpy.node import Node

from nao_locomotion.parameters import Param, ParameterError, param, schema
from nao_ros_common import qos
from nao_ros_common.parameters import declare_schema
from nao_ros_common.runner import run_node


@dataclass(frozen=True)
class TeleopParams:
    """Speeds of a full key press, the repeat rate and the keyboard poll."""

    speed: float = param(0.1, "m/s", "linear speed of a full key press", 0.0, 5.0)
    turn: float = param(0.3, "rad/s", "turning rate of a full key press", 0.0, 10.0)
    repeat_rate: float = param(
        10.0, "Hz",
        "rate the current command is re-published, so the gait scheduler's command "
        "timeout (1 s) never stops a command it is still giving (0: only on key presses, "
        "as teleop_twist_keyboard)",
        0.0, 100.0)
    poll_period: float = param(0.02, "s", "how often the keyboard is read", 0.001, 1.0)


SCHEMA: tuple[Param, ...] = schema(TeleopParams)

#: key -> (x, y, yaw) direction of the motion (multiplied by speed / turn).
MOVE_KEYS: dict[str, tuple[int, int, int]] = {
    "i": (1, 0, 0), "o": (1, 0, -1), "j": (0, 0, 1), "l": (0, 0, -1),
    "u": (1, 0, 1), ",": (-1, 0, 0), ".": (-1, 0, 1), "m": (-1, 0, -1),
    "I": (1, 0, 0), "O": (1, -1, 0), "J": (0, 1, 0), "L": (0, -1, 0),
    "U": (1, 1, 0), "<": (-1, 0, 0), ">": (-1, -1, 0), "M": (-1, 1, 0),
}
#: key -> (linear factor, turning factor).
SPEED_KEYS: dict[str, tuple[float, float]] = {
    "q": (1.1, 1.1), "z": (0.9, 0.9), "w": (1.1, 1.0), "x": (0.9, 1.0),
    "e": (1.0, 1.1), "c": (1.0, 0.9),
}
STOP_KEYS = (" ", "k", "K")
CTRL_C = "\x03"
HELP = __doc__.split("::")[1].split("Publishes")[0].rstrip()


class TeleopKeyboard(Node):
    def __init__(self):
        super().__init__("teleop_keyboard")
        self.params = declare_schema(self, SCHEMA)
        if not os.isatty(sys.stdin.fileno()):
            raise ParameterError("teleop_keyboard needs a terminal on stdin")
        self.speed = self.params["speed"]
        self.turn = self.params["turn"]
        self.direction = (0, 0, 0)
        self.pub = self.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
        self._fd = sys.stdin.fileno()
        self._saved = termios.tcgetattr(self._fd)
        tty.setcbreak(self._fd)
        # Ctrl-C arrives as a key (ISIG off) so the stop is published before shutdown.
        attrs = termios.tcgetattr(self._fd)
        attrs[3] &= ~termios.ISIG
        termios.tcsetattr(self._fd, termios.TCSANOW, attrs)
        self.create_timer(self.params["poll_period"], self._poll)
        if self.params["repeat_rate"] > 0.0:
            self.create_timer(1.0 / self.params["repeat_rate"], self.publish)
        self._say(HELP + "\n" + self._status())

    def _say(self, text: str) -> None:
        sys.stdout.write(text.replace("\n", "\r\n") + "\r\n")
        sys.stdout.flush()

    def _status(self) -> str:
        return f"speed {self.speed:.3f} m/s, turn {self.turn:.3f} rad/s"

    def twist(self) -> Twist:
        msg = Twist()
        x, y, yaw = self.direction
        msg.linear.x = float(x * self.speed)
        msg.linear.y = float(y * self.speed)
        msg.angular.z = float(yaw * self.turn)
        return msg

    def publish(self) -> None:
        self.pub.publish(self.twist())

    def press(self, key: str) -> None:
        """Apply one key press and publish the resulting command."""
        if key in MOVE_KEYS:
            self.direction = MOVE_KEYS[key]
        elif key in SPEED_KEYS:
            lin, ang = SPEED_KEYS[key]
            self.speed *= lin
            self.turn *= ang
            self._say(self._status())
        elif key in STOP_KEYS:
            self.direction = (0, 0, 0)
        else:
            return
        self.publish()

    def _poll(self) -> None:
        while select.select([self._fd], [], [], 0.0)[0]:
            data = os.read(self._fd, 64)
            if not data:
                return
            for key in data.decode(errors="ignore"):
                if key == CTRL_C:
                    self.direction = (0, 0, 0)
                    self.publish()
                    raise KeyboardInterrupt
                self.press(key)

    def close(self) -> None:
        """Stop the robot and give the terminal back."""
        termios.tcsetattr(self._fd, termios.TCSADRAIN, self._saved)
        if self.context.ok():
            self.direction = (0, 0, 0)
            self.publish()


def main(args: list[str] | None = None) -> int:
    return run_node(TeleopKeyboard, args)


if __name__ == "__main__":
    raise SystemExit(main())
