"""A node's CPU priority: the niceness its main thread runs at.

On this 2-core machine the stack's processes contend for the CPU at every control tick:
the estimate, the schedule and the plan are computed while the simulator integrates and
the recorder writes. The control path (estimator, gait scheduler, MPC) is what the
deadline waits for, so it runs first when both cores are busy, as a robot's control loop
runs at a real-time priority (walking 0.2 m/s node by node: latency median 17.4 → 13.9 ms,
ticks answered in time 71 → 85 % at niceness −10; docs/realtime.md). Each node has a
``niceness`` parameter; the node sets it on its main thread, which runs its callbacks
(DDS's own threads keep theirs). Below the inherited niceness needs root or
CAP_SYS_NICE: without, the node warns once and runs at the inherited niceness.
"""

from __future__ import annotations

import os

from rclpy.node import Node

#: The ``niceness`` parameter's (unit, description, range), shared by the node schemas.
NICENESS_DOC = ("", "niceness of the node's main thread (-20 … 19; lower runs first when the "
                "CPU is contended; below the inherited one needs root or CAP_SYS_NICE, else a "
                "warning and the inherited one)", -20, 19)


def apply_niceness(node: Node, niceness: int) -> int:
    """Set the calling thread's niceness (Linux: per thread); returns the one in effect."""
    current = os.getpriority(os.PRIO_PROCESS, 0)
    if niceness == current:
        return current
    try:
        os.setpriority(os.PRIO_PROCESS, 0, niceness)
    except PermissionError:
        node.get_logger().warning(
            f"niceness {niceness} refused (needs root or CAP_SYS_NICE): running at "
            f"{current}; under CPU contention the control path then waits for the others")
        return current
    node.get_logger().info(f"niceness {niceness} (was {current})")
    return niceness
