"""Exposure: with the defaults, a process on another host cannot see or command the stack.

Two network namespaces joined by a veth: ``robot`` runs the gait scheduler with the
stack's default environment (no discovery variable: the node's own defaults, LOCALHOST
and the loopback-only Fast DDS profile, :mod:`nao_ros_common.discovery`)
and a local observer of its filtered command; ``outside`` runs an intruder that knows
the robot's address (``ROS_STATIC_PEERS``), discovers over the subnet and publishes
``/cmd_vel`` at 0.1 m/s — the strongest setting ROS gives it. Shared memory is off for
the intruder (a remote host has none). The control case, the gait scheduler on
``SUBNET``, shows the same intruder does see and command it, so the test can fail.
The intruder has a ``/dev/shm`` of its own, so only the network joins it to the robot.
Needs root; skipped with the reason otherwise.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import time

import pytest
from conftest import wait_for

from nao_bringup.netns import Hosts, Link, existing_namespaces, netns_unavailable_reason
from nao_ros_common.discovery import PEERS_VARIABLE, PROFILES_VARIABLE, RANGE_VARIABLE

pytestmark = [pytest.mark.integration]

REASON = netns_unavailable_reason()
PROBE = pathlib.Path(__file__).with_name("exposure_probe.py")
WORKSPACE = pathlib.Path(__file__).resolve().parents[2]
ROBOT_ADDR, OUTSIDE_ADDR = "10.78.0.1", "10.78.0.2"
PROBE_SECONDS = 12.0
NODE_AGE = 2.0  #: s between the node's start and the probes'
#: Intruder results of a control case that found nothing (then the default is not judged).
CONTROL_BLIND: list[dict] = []


def gait_scheduler_argv() -> list[str]:
    exe = WORKSPACE / "install" / "nao_mpc_ros" / "lib" / "nao_mpc_ros" / "gait_scheduler"
    return [str(exe), "--ros-args", "--params-file",
            str(WORKSPACE / "config" / "gait_scheduler.yaml"), "--params-file",
            str(WORKSPACE / "config" / "stack_timing.yaml"),
            "-p", "use_measured_contact:=false"]


@pytest.mark.skipif(bool(REASON), reason=REASON or "namespaces available")
@pytest.mark.parametrize("stack_range", ["SUBNET", None], ids=["subnet-control", "default"])
def test_an_outside_host_cannot_see_or_command_the_stack(tmp_path, stack_range):
    tag = f"{os.getpid()}-{'d' if stack_range is None else 's'}"
    robot, outside = f"exp-robot-{tag}", f"exp-outside-{tag}"
    stack_env = {k: v for k, v in os.environ.items() if k != RANGE_VARIABLE}
    assert PROFILES_VARIABLE not in stack_env and PEERS_VARIABLE not in stack_env
    if stack_range is not None:
        stack_env[RANGE_VARIABLE] = stack_range
    intruder_env = {**os.environ, RANGE_VARIABLE: "SUBNET", "ROS_STATIC_PEERS": ROBOT_ADDR,
                    "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}
    with Hosts([robot, outside]) as hosts:
        hosts.connect(Link(robot, "veth-r", ROBOT_ADDR, outside, "veth-o", OUTSIDE_ADDR))
        log = open(tmp_path / "gait_scheduler.log", "wb")  # noqa: SIM115
        gait = hosts.popen(robot, gait_scheduler_argv(), stack_env, stdout=log, stderr=log)
        # The probes start once the node runs, and NODE_AGE later: an intruder that
        # starts within 0.3 s of the node's start never discovered a SUBNET node
        # (measured: 4 of 4 runs, even over 30 s; from 0.6 s on it always did).
        assert wait_for(lambda: "gait: swing" in (tmp_path / "gait_scheduler.log").read_text(),
                        60.0)
        time.sleep(NODE_AGE)
        probes = {
            name: hosts.popen(ns, [sys.executable, str(PROBE), name, str(PROBE_SECONDS)], env,
                              private_shm=private, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT)
            for name, ns, env, private in (("observer", robot, os.environ, False),
                                           ("intruder", outside, intruder_env, True))}
        seen = {}
        for name, proc in probes.items():
            out = proc.communicate(timeout=PROBE_SECONDS + 60)[0].decode(errors="replace")
            seen[name] = json.loads(out.strip().splitlines()[-1])
        assert gait.poll() is None, (tmp_path / "gait_scheduler.log").read_text()
        log.close()
    assert not {robot, outside} & existing_namespaces()
    intruder, observer = seen["intruder"], seen["observer"]
    # The stack works locally in both cases: the observer gets its filtered command.
    assert observer["received"] > 20, observer
    if stack_range is not None and not intruder["nodes"]:
        # Not even the exposed stack was found: this machine's namespaces carry no DDS
        # discovery between them, so neither case can be judged here.
        CONTROL_BLIND.append(intruder)
        pytest.skip(f"the intruder discovered nothing of a SUBNET stack: {intruder}")
    if stack_range is None and CONTROL_BLIND:
        pytest.skip("the control case's intruder discovered nothing: a blind intruder "
                    "proves nothing about the default")
    if stack_range is None:
        assert "gait_scheduler" not in intruder["nodes"], intruder
        assert "/gait/contact_schedule" not in intruder["topics"], intruder
        assert observer["largest_vx"] == 0.0, observer
    else:
        assert "gait_scheduler" in intruder["nodes"], intruder
        assert observer["largest_vx"] > 0.0, observer
