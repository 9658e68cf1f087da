"""QoS profiles of the stack's topics (see the README's topic table)."""

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)

#: /clock: best effort, depth 1, as rosgraph consumers subscribe to it.
CLOCK = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                   history=HistoryPolicy.KEEP_LAST)
#: High-rate sensor streams (joint states, IMU, foot wrenches, ground truth): reliable,
#: with a history of 1 s at 500 Hz so a reader stalled by a loaded machine (the
#: recorder, a lockstep consumer) catches up instead of losing samples.
SENSOR = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE,
                    history=HistoryPolicy.KEEP_LAST)
#: Commands and plans: reliable, 1 s of 50 Hz ticks for the same reason.
COMMAND = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_LAST)
#: Latched state (robot description, fallen flag): late joiners get the last value.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     history=HistoryPolicy.KEEP_LAST)

__all__ = ["CLOCK", "COMMAND", "LATCHED", "SENSOR", "qos_profile_sensor_data"]
