"""``cmd_vel_publisher``: a constant ``/cmd_vel`` after a start delay, as an operator's
tool on the controller's side publishes it.

Publishes zero until ``--after`` seconds of sim time after the controller took over
(its first ``/mpc/diagnostics``), then ``--vx``/``--vy``/``--wz``, at ``--rate`` Hz of
the wall clock (an operator's tool keeps publishing whether or not the robot answers).
Prints ``controller took over at t = T`` once, on stdout, for a script to wait on.
"""

from __future__ import annotations

import argparse
import sys

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from nao_ros_common import qos
from nao_ros_common.conversions import stamp_to_seconds
from nao_ros_common.runner import run_node

#: The line printed when the controller takes over (scripts wait for it).
TOOK_OVER = "controller took over at t = "


class CmdVelPublisher(Node):
    def __init__(self, args: argparse.Namespace):
        super().__init__("cmd_vel_publisher", parameter_overrides=[
            Parameter("use_sim_time", Parameter.Type.BOOL, True)])
        self._args = args
        self.control_start: float | None = None
        self._pub = self.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
        self._diag = self.create_subscription(DiagnosticArray, "/mpc/diagnostics",
                                              self._on_diagnostics, qos.COMMAND)
        self.create_timer(1.0 / args.rate, self._publish,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        if self.control_start is None:
            self.control_start = stamp_to_seconds(msg.header.stamp)
            print(f"{TOOK_OVER}{self.control_start:.3f} s", flush=True)
            self.destroy_subscription(self._diag)

    def _publish(self) -> None:
        msg = Twist()
        now = self.get_clock().now().nanoseconds * 1e-9
        if self.control_start is not None and now >= self.control_start + self._args.after:
            msg.linear.x, msg.linear.y, msg.angular.z = (self._args.vx, self._args.vy,
                                                         self._args.wz)
        self._pub.publish(msg)


def parse_args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="cmd_vel_publisher",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--vx", type=float, default=0.0, help="m/s")
    parser.add_argument("--vy", type=float, default=0.0, help="m/s")
    parser.add_argument("--wz", type=float, default=0.0, help="rad/s")
    parser.add_argument("--after", type=float, default=0.0,
                        help="s of sim time after the controller took over")
    parser.add_argument("--rate", type=float, default=20.0, help="Hz (wall)")
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    return run_node(lambda: CmdVelPublisher(args), [])


if __name__ == "__main__":
    sys.exit(main())
