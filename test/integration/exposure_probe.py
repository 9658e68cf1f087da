"""A process for the exposure test: an outsider trying to see and command the stack, or
a local observer of what the stack did.

``python exposure_probe.py intruder SECONDS``: publishes ``/cmd_vel`` (0.1 m/s) for
SECONDS and prints one JSON line with every node and topic it discovered.
``python exposure_probe.py observer SECONDS``: prints the largest forward speed the
gait scheduler put on ``/gait/cmd_vel_filtered`` in SECONDS, how many of its
messages came, and the nodes and topics it saw.
"""

from __future__ import annotations

import json
import sys
import time

import rclpy
from geometry_msgs.msg import Twist, TwistStamped

from nao_ros_common import qos


def main() -> int:
    mode, seconds = sys.argv[1], float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node(f"exposure_{mode}")
    largest = [0.0]
    received = [0]

    def on_filtered(msg: TwistStamped) -> None:
        largest[0] = max(largest[0], msg.twist.linear.x)
        received[0] += 1

    if mode == "intruder":
        pub = node.create_publisher(Twist, "/cmd_vel", qos.COMMAND)
    else:
        node.create_subscription(TwistStamped, "/gait/cmd_vel_filtered", on_filtered,
                                 qos.COMMAND)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if mode == "intruder":
            msg = Twist()
            msg.linear.x = 0.1
            pub.publish(msg)
        rclpy.spin_once(node, timeout_sec=0.05)
    others = sorted(n for n, _ns in node.get_node_names_and_namespaces()
                    if n != node.get_name())
    topics = sorted(t for t, _ in node.get_topic_names_and_types())
    print(json.dumps({"nodes": others, "topics": topics, "largest_vx": largest[0],
                      "received": received[0]}),
          flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
