"""A node's CPU priority: the niceness its main thread runs at.

On this 2-core machine the stack's processes contend for the CPU at every control tick:
the estimate, the schedule and the plan are computed while the simulator integrates and
the recorder writes. The control path (estimator, gait scheduler, MPC) is what the
deadline waits for, so it runs first when both cores are busy, as a robot's control loop
runs at a real-time priority (docs/realtime.md). Each node has a ``nice_adjustment``
parameter: like ``nice -n``, it is added to the niceness the node inherits, so a stack
started under ``nice -n 19`` keeps its nodes' order and stays below everything else. The
node applies it to its main thread, which runs its callbacks (DDS's own threads keep
theirs). A negative adjustment needs root or CAP_SYS_NICE: without, the node warns once
and runs at the inherited niceness.

The MPC's main thread can run under ``SCHED_FIFO`` instead (``realtime_priority`` > 0):
the simulator's and the other nodes' wake-ups (hundreds a second, docs/realtime.md) then
never preempt a solve. It is off by default: on the wall clock it helped in a fast phase
of this host and not in a slow one (docs/realtime.md). It needs root or CAP_SYS_NICE
too (or an ``rtprio`` limit): without, a warning and the niceness above.
"""

from __future__ import annotations

import os

from rclpy.node import Node

#: The ``nice_adjustment`` parameter's (unit, description, range), shared by the schemas.
NICE_ADJUSTMENT_DOC = ("", "added to the niceness the node inherits, as nice -n does (lower "
                       "runs first when the CPU is contended; negative needs root or "
                       "CAP_SYS_NICE, else a warning and the inherited one)", -39, 39)
#: The ``realtime_priority`` parameter's (unit, description, range).
REALTIME_PRIORITY_DOC = ("", "SCHED_FIFO priority of the node's main thread (1-99; 0: the "
                         "normal scheduler at nice_adjustment). Needs root, CAP_SYS_NICE or "
                         "an rtprio limit, else a warning and the normal scheduler", 0, 99)


def apply_nice_adjustment(node: Node, adjustment: int) -> int:
    """Add ``adjustment`` to the calling thread's niceness (Linux: per thread), within
    -20 … 19; returns the niceness in effect."""
    current = os.getpriority(os.PRIO_PROCESS, 0)
    niceness = min(19, max(-20, current + adjustment))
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


def apply_realtime_priority(node: Node, priority: int) -> bool:
    """Run the calling thread under ``SCHED_FIFO`` at ``priority`` (0: leave it as it is);
    returns whether it now runs so."""
    if priority == 0:
        return False
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except PermissionError:
        node.get_logger().warning(
            f"SCHED_FIFO priority {priority} refused (needs root, CAP_SYS_NICE or an rtprio "
            "limit): the normal scheduler, at the niceness set")
        return False
    node.get_logger().info(f"SCHED_FIFO priority {priority}")
    return True
