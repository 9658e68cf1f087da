"""``two_hosts``: the stack over two network namespaces talks across the veth, and a
Ctrl-C leaves no namespace and no process behind.

Needs root (network namespaces); skipped with the reason otherwise. The run is on the
wall clock but asserts no timing: only that data crossed both ways (the MPC offboard
answered estimates from the robot, and the robot's bag holds the MPC's plans).
"""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess

import pytest
from conftest import wait_for
from mcap.reader import make_reader

from nao_bringup.netns import existing_namespaces, netns_unavailable_reason

pytestmark = [pytest.mark.integration]

REASON = netns_unavailable_reason()


def processes_mentioning(text: str) -> list[int]:
    """Pids whose command line contains ``text``."""
    out = []
    for entry in pathlib.Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            if text.encode() in (entry / "cmdline").read_bytes():
                out.append(int(entry.name))
        except OSError:
            continue
    return out


@pytest.mark.skipif(bool(REASON), reason=REASON or "namespaces available")
def test_two_hosts_talk_across_and_clean_up_on_ctrl_c(tmp_path):
    tag = f"{os.getpid()}"
    robot, offboard = f"robot-{tag}", f"offboard-{tag}"
    out = tmp_path / "run"
    # A domain id of its own: the robot side's shared memory reaches this machine's other
    # processes on the same domain.
    env = {**os.environ, "ROS_DOMAIN_ID": str(101 + os.getpid() % 100)}
    proc = subprocess.Popen(["two_hosts", str(out), "--duration", "120", "--robot", robot,
                             "--offboard", offboard], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, start_new_session=True, env=env)
    try:
        took_over = out / "logs" / "cmd_vel_publisher.log"
        assert wait_for(lambda: took_over.exists() and "took over" in took_over.read_text(),
                        90.0), "the offboard MPC never answered the robot's estimates"
        assert {robot, offboard} <= existing_namespaces()
        assert wait_for(lambda: (out / "bag" / "bag_0.mcap").exists(), 10.0)
        # Plans cross offboard -> robot for a while before the stop, from when the
        # robot-side recorder has found the offboard topics (its graph poll found them
        # 2 s after the take-over once, on a loaded machine).
        recorder = out / "logs" / "recorder.log"
        assert wait_for(lambda: "recording /mpc/joint_trajectory" in recorder.read_text(),
                        30.0), recorder.read_text()[-2000:]
        wait_for(lambda: False, 2.0)
    finally:
        # Ctrl-C, also when an assert failed: two_hosts cleans up after itself.
        os.killpg(proc.pid, signal.SIGINT)
        output = proc.communicate(timeout=120)[0].decode(errors="replace")
    record = json.loads((out / "run.json").read_text())
    assert record["error"] == "KeyboardInterrupt", output
    assert record["control_start_ns"] is not None
    assert not {robot, offboard} & existing_namespaces()
    assert processes_mentioning(str(out)) == []
    # The recorder stopped cleanly (exit 0), so the bag has its summary; an independent
    # reader finds the offboard MPC's plans and the robot's own sensor stream in it.
    assert record["exit_codes"]["recorder"] == 0, output
    with open(out / "bag" / "bag_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    counts = {summary.channels[c].topic: n
              for c, n in summary.statistics.channel_message_counts.items()}
    assert counts.get("/mpc/joint_trajectory", 0) > 10, counts
    assert counts.get("/joint_states", 0) > 100, counts
