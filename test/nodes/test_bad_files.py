"""Bad files rows of the fault table: a YAML with a wrong type or an out-of-range value
is refused at start with the parameter named (exit status 2); a truncated or corrupt bag
given to ``player`` or ``report`` ends with a clear error that says how to repair it."""

from __future__ import annotations

import subprocess

import pytest
from conftest import executable
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from nao_locomotion.bag import BagWriter

pytestmark = pytest.mark.integration


@pytest.mark.parametrize("line, reason", [
    ('max_forward_speed: "fast"', "max_forward_speed: expected a number, got 'fast'"),
    ("swing_duration: -1.0", "Parameter swing_duration out of range"),
], ids=["type", "range"])
def test_bad_yaml_is_refused_at_start_naming_the_parameter(tmp_path, line, reason):
    yaml = tmp_path / "gait_scheduler.yaml"
    yaml.write_text(f"gait_scheduler:\n  ros__parameters:\n    {line}\n")
    run = subprocess.run([str(executable("nao_mpc_ros", "gait_scheduler")), "--ros-args",
                          "--params-file", str(yaml)], capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 2, run.stdout + run.stderr
    assert "refusing to start" in run.stderr + run.stdout
    assert reason in run.stderr + run.stdout


def bad_bag(tmp_path, kind: str):
    bag = tmp_path / kind
    writer = BagWriter(bag, chunk_size=2_000)
    channel = writer.add_topic("/chatter", "std_msgs/msg/String")
    for k in range(400):
        writer.write(channel, 10**9 + k * 10**6, serialize_message(String(data=f"m{k}")))
    writer.close()
    path = bag / f"{kind}_0.mcap"
    data = path.read_bytes()
    path.write_bytes(data[:len(data) // 2] if kind == "truncated" else b"\0garbage" * 64)
    return bag


@pytest.mark.parametrize("kind", ["truncated", "corrupt"])
@pytest.mark.parametrize("tool", ["player", "report"])
def test_bad_bag_gives_a_clear_error(tmp_path, tool, kind):
    bag = bad_bag(tmp_path, kind)
    args = (["--ros-args", "-p", f"bag:={bag}"] if tool == "player"
            else [str(bag), "--no-video", "--out", str(tmp_path / "report")])
    run = subprocess.run([str(executable("nao_recording", tool)), *args],
                         capture_output=True, text=True, timeout=120)
    out = run.stdout + run.stderr
    assert run.returncode != 0, out
    assert "is truncated or not an MCAP file" in out and "recorder --repair" in out, out
    assert "Traceback" not in out
