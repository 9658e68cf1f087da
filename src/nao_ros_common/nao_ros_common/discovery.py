"""The stack's DDS default: this machine only, and no socket on another interface.

Jazzy's discovery setting (``ROS_LOCALHOST_ONLY`` is deprecated) is
``ROS_AUTOMATIC_DISCOVERY_RANGE``, read by rcl when a context is initialised. Every
process of the stack calls :func:`localhost_by_default` before ``rclpy.init``:

* an unset (or empty) range becomes ``LOCALHOST``;
* where the range is ``LOCALHOST`` without ``ROS_STATIC_PEERS`` and no Fast DDS profile
  is given, ``FASTRTPS_DEFAULT_PROFILES_FILE`` becomes ``loopback_only.xml`` (UDPv4
  bound to 127.0.0.1, and shared memory). ``LOCALHOST`` alone stops multicast but
  rmw_fastrtps still binds its discovery and data ports on 0.0.0.0, so a host that
  lists this one in its own ``ROS_STATIC_PEERS`` discovers and commands the stack
  (measured: docs/reliability.md, "Exposure").

``two_hosts`` sets ``LOCALHOST`` with ``ROS_STATIC_PEERS`` = the other host, which keeps
the network transport; ``SUBNET`` (or a profile of one's own) does too.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import MutableMapping

RANGE_VARIABLE = "ROS_AUTOMATIC_DISCOVERY_RANGE"
PEERS_VARIABLE = "ROS_STATIC_PEERS"
PROFILES_VARIABLE = "FASTRTPS_DEFAULT_PROFILES_FILE"
DEFAULT_RANGE = "LOCALHOST"
LOOPBACK_PROFILE = pathlib.Path(__file__).with_name("loopback_only.xml")


def localhost_by_default(environ: MutableMapping[str, str] = os.environ) -> str:
    """Apply the defaults above to ``environ``; returns the range in force."""
    if not environ.get(RANGE_VARIABLE):
        environ[RANGE_VARIABLE] = DEFAULT_RANGE
    rmw = environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    if (environ[RANGE_VARIABLE] == DEFAULT_RANGE and not environ.get(PEERS_VARIABLE)
            and PROFILES_VARIABLE not in environ and rmw.startswith("rmw_fastrtps")):
        environ[PROFILES_VARIABLE] = str(LOOPBACK_PROFILE)
    return environ[RANGE_VARIABLE]
