"""The stack's DDS discovery default: this machine only.

Jazzy's way (``ROS_LOCALHOST_ONLY`` is deprecated) is ``ROS_AUTOMATIC_DISCOVERY_RANGE``;
rcl reads it when a context is initialised, so every process of the stack sets
``LOCALHOST`` before ``rclpy.init`` unless the environment already says otherwise
(``two_hosts`` sets ``LOCALHOST`` plus ``ROS_STATIC_PEERS`` = the other host; a user who
wants the subnet sets ``SUBNET``). What this does and does not keep out is measured in
docs/reliability.md ("Exposure").
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping

RANGE_VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
DEFAULT_RANGE = "LOCALHOST"


def localhost_by_default(environ: MutableMapping[str, str] = os.environ) -> str:
    """Set the discovery range to ``LOCALHOST`` where unset (or empty); the range in force."""
    if not environ.get(RANGE_VARIABLE):
        environ[RANGE_VARIABLE] = DEFAULT_RANGE
    return environ[RANGE_VARIABLE]
