"""The robot can be drawn from a run: TF in the bag and live through the Foxglove bridge.

One ``bringup --lockstep --foxglove`` run of the demo profile, recorded; a WebSocket
client (tests' own, from the protocol spec) watches the bridge during the run. The bag
is read with mcap_ros2's reader, and its transforms are checked against pinocchio's
kinematics of the recorded joint states and estimate.
"""

from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import threading
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
import yaml
from conftest import WORKSPACE, executable
from foxglove_client import watch
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from nao_locomotion.model import FSR_FRAMES, SOLE_FRAMES, load_robot_model
from nao_locomotion.model.nao_description import CORNER_FRAMES, IMU_FRAME

pytestmark = pytest.mark.integration

WATCHED = ["/joint_states", "/tf", "/mpc/markers"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("tf_run")
    bag, port = out / "bag", _free_port()
    seen: dict = {}

    def client() -> None:
        try:
            # Until the run ends and the bridge closes (CI: 5 s from the advertisements
            # ended before the loaded machine's lockstep run had sent a joint state).
            seen.update(watch(f"ws://127.0.0.1:{port}", WATCHED, seconds=120.0))
        except Exception as exc:  # reported by the test that needs it
            seen["error"] = repr(exc)

    thread = threading.Thread(target=client, daemon=True)
    thread.start()
    # 10 s of sim time: the client subscribes once every watched topic is advertised, and
    # the bridge's subscriptions then need discovery; a fresh clone's first run (3 s, about
    # 2 s of wall time in lockstep) ended before a joint state came through.
    result = subprocess.run(
        [str(executable("nao_bringup", "bringup")), "--lockstep", "--duration", "10.0",
         "--record", str(bag), "--profile", "demo", "--foxglove", "--foxglove-port",
         str(port)], capture_output=True, text=True, timeout=600, env=os.environ.copy())
    thread.join(timeout=30)
    assert result.returncode == 0, (result.stdout + result.stderr)[-3000:]
    messages: dict[str, list] = {}
    channels = {}
    with open(next(bag.glob("*.mcap")), "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            messages.setdefault(channel.topic, []).append((message.log_time, decoded))
            channels[channel.topic] = channel
    bridge_log = [line for line in (result.stdout + result.stderr).splitlines()
                  if "foxglove_bridge" in line]
    return {"messages": messages, "channels": channels, "client": seen,
            "bridge_log": bridge_log}


def _matrix(t) -> pin.SE3:
    r, p = t.rotation, t.translation
    return pin.SE3(pin.Quaternion(r.w, r.x, r.y, r.z).matrix(), np.array([p.x, p.y, p.z]))


def _tree(run) -> dict[str, tuple[str, pin.SE3, int]]:
    """child -> (parent, transform, stamp ns) of the last /tf_static."""
    static = run["messages"]["/tf_static"][-1][1]
    return {t.child_frame_id: (t.header.frame_id, _matrix(t.transform),
                               t.header.stamp.sec * 10**9 + t.header.stamp.nanosec)
            for t in static.transforms}


def _in(frame: str, root: str, edges: dict) -> pin.SE3:
    pose = pin.SE3.Identity()
    while frame != root:
        parent, transform, _ = edges[frame]
        pose, frame = transform * pose, parent
    return pose


def _stamp(header) -> int:
    return header.stamp.sec * 10**9 + header.stamp.nanosec


def test_tf_tree_holds_every_link_and_the_sole_fsr_imu_frames(run):
    urdf_links = {link.get("name") for link in
                  ET.parse(WORKSPACE / "urdf" / "nao.urdf").getroot().iter("link")}
    edges = _tree(run)
    for t in run["messages"]["/tf"][-1][1].transforms:
        edges[t.child_frame_id] = (t.header.frame_id, None, 0)
    frames = set(edges) | {"world"}
    wanted = urdf_links | set(SOLE_FRAMES) | {IMU_FRAME, "odom", "ground_truth/torso"}
    wanted |= {f for side in FSR_FRAMES.values() for f in side}
    wanted |= {f for side in CORNER_FRAMES.values() for f in side}
    assert wanted <= frames, sorted(wanted - frames)
    for frame in frames - {"world"}:  # one tree: every frame reaches world
        seen = set()
        while frame != "world":
            assert frame not in seen
            seen.add(frame)
            frame = edges[frame][0]


def test_tf_static_is_latched_from_the_start(run):
    channel = run["channels"]["/tf_static"]
    assert "durability: transient_local" in channel.metadata["offered_qos_profiles"]
    first_static = run["messages"]["/tf_static"][0][0]
    first_tf = run["messages"]["/tf"][0][0]
    assert first_static <= first_tf
    static = {t.child_frame_id for t in run["messages"]["/tf_static"][0][1].transforms}
    assert set(SOLE_FRAMES) | {IMU_FRAME} <= static
    edges = _tree(run)
    world_odom = edges["odom"][1]
    assert edges["odom"][0] == "world"
    assert abs(world_odom.translation[2]) < 1e-12  # planar: x, y, yaw only
    assert np.allclose(world_odom.rotation[2], [0, 0, 1], atol=1e-12)


def test_tf_matches_pinocchio_on_recorded_joint_states(run):
    robot = load_robot_model()
    model, data = robot.model, robot.model.createData()
    joints = {_stamp(m.header): m for _, m in run["messages"]["/joint_states"]}
    estimates = {_stamp(m.header): m for _, m in run["messages"]["/state_estimate/odom"]}
    truths = {_stamp(m.header): m for _, m in run["messages"]["/sim/ground_truth/odom"]}
    static = _tree(run)
    with_estimate = [tf for _, tf in run["messages"]["/tf"]
                     if any(t.child_frame_id == "torso" for t in tf.transforms)]
    assert len(with_estimate) >= 100, (len(with_estimate), len(run["messages"]["/tf"]))
    checked = skipped = 0
    for tf in with_estimate[::10]:
        edges = dict(static)
        edges.update({t.child_frame_id: (t.header.frame_id, _matrix(t.transform),
                                         _stamp(t.header)) for t in tf.transforms})
        sources = (edges["LTibia"][2] in joints, edges["torso"][2] in estimates,
                   edges["ground_truth/torso"][2] in truths)
        if not all(sources):
            # The recorder's readers match the publishers a little after the transform
            # publisher's on a loaded machine: the first samples can be missing in the
            # bag, but none after the first one compared.
            assert checked == 0, (sources, edges["torso"][2])
            skipped += 1
            continue
        js = joints[edges["LTibia"][2]]
        est = estimates[edges["torso"][2]].pose.pose
        q = robot.nominal_configuration()
        q[:3] = [est.position.x, est.position.y, est.position.z]
        q[3:7] = [est.orientation.x, est.orientation.y, est.orientation.z, est.orientation.w]
        for name, value in robot.expand_motor(dict(zip(js.name, js.position,
                                                       strict=True))).items():
            q[robot.q_index[name]] = value
        pin.framesForwardKinematics(model, data, q)
        for frame in model.frames:
            if frame.type != pin.FrameType.BODY:
                continue
            expected = data.oMf[model.getFrameId(frame.name)]
            got = _in(frame.name, "odom", edges)
            assert np.linalg.norm(got.translation - expected.translation) < 1e-6, frame.name
            assert np.linalg.norm(got.rotation - expected.rotation) < 1e-6, frame.name
        gt = truths[edges["ground_truth/torso"][2]].pose.pose
        got = _in("ground_truth/torso", "world", edges).translation
        assert np.allclose(got, [gt.position.x, gt.position.y, gt.position.z], atol=1e-9)
        checked += 1
    assert checked >= 10 and skipped <= 5, (checked, skipped)


def test_tf_rate_is_50_hz_of_sim_time(run):
    stamps = np.array([_stamp(m.transforms[-1].header) for _, m in run["messages"]["/tf"]])
    assert np.allclose(np.diff(stamps), 20_000_000, atol=2_000_000)


def test_bridge_streams_joint_states_tf_and_markers_to_a_client(run):
    seen = run["client"]
    assert "error" not in seen, seen.get("error")
    # What each watched topic brought (messages, first and last arrival, monotonic s), the
    # server's status messages and the bridge's log. Rare runs had no /tf, or no
    # /mpc/markers, at all: the SDK had refused the subscription to a channel it had just
    # advertised ("unknown channel"); the client now asks again.
    came = {t: (len(seen["receive_times"][t]), seen["receive_times"][t][:1],
                seen["receive_times"][t][-1:]) for t in WATCHED}
    for topic in WATCHED:
        channel = seen["channels"][topic]
        assert (channel["encoding"], channel["schemaEncoding"]) == ("cdr", "ros2msg")
        # markers: 10 Hz of sim time
        assert len(seen["messages"][topic]) >= 3, (
            topic, came, seen["events"], run["bridge_log"][-20:])
    assert len(seen["messages"]["/joint_states"][-1].position) == 25
    tf_frames = {t.child_frame_id for t in seen["messages"]["/tf"][-1].transforms}
    assert {"torso", "LTibia", "ground_truth/torso"} <= tf_frames
    markers = seen["messages"]["/mpc/markers"][-1].markers
    assert {m.ns for m in markers} >= {"corner_forces", "footholds"}
    assert all(m.header.frame_id == "odom" for m in markers)


# -- shipped viewer configs ----------------------------------------------------------------
_STEP = re.compile(r'\.(\w+)|\[(-?\d+)\]|\[:\]\{(\w+)=="([^"]*)"\}')


def _resolve(msg, path: str):
    """Value of a Foxglove message path (fields, [i], [:]{field=="value"}) on ``msg``."""
    values = [msg]
    for field, index, key, wanted in _STEP.findall(path):
        if field:
            values = [getattr(v, field) for v in values]
        elif index:
            values = [v[int(index)] for v in values]
        else:
            values = [x for v in values for x in v if str(getattr(x, key)) == wanted]
    assert values, path
    return values


def _foxglove_references(layout: dict) -> tuple[list[str], set[str]]:
    """(message paths and topics, frames) the layout's panels name."""
    paths, frames = [], set()
    for panel_id, config in layout["configById"].items():
        paths += [p["value"] for p in config.get("paths", [])]
        paths += list(config.get("topics", {}))
        paths += [config["topicToRender"]] if "topicToRender" in config else []
        paths += [layer["topic"] for layer in config.get("layers", {}).values()
                  if layer.get("sourceType") == "topic"]
        frames |= {config["followTf"]} if "followTf" in config else set()
        frames |= {layer["frameId"] for layer in config.get("layers", {}).values()
                   if "frameId" in layer}
        frames |= {k.removeprefix("frame:") for k in config.get("transforms", {})}
        assert panel_id in json.dumps(layout["layout"]), f"{panel_id} not placed"
    return paths, frames


def _rviz_references(node, topics: set[str], frames: set[str]) -> None:
    if isinstance(node, dict):
        for key, value in node.items():
            if key in ("Topic", "Description Topic") and isinstance(value, dict):
                topics.add(value["Value"])
            elif key in ("Fixed Frame", "Target Frame", "Reference Frame"):
                frames.add(value)
            elif key == "Frames":
                frames |= {k for k in value if k != "All Enabled"}
            else:
                _rviz_references(value, topics, frames)
    elif isinstance(node, list):
        for item in node:
            _rviz_references(item, topics, frames)


def _run_frames(run) -> set[str]:
    frames = {"world"}
    for topic in ("/tf", "/tf_static"):
        for _, msg in run["messages"][topic]:
            frames |= {t.child_frame_id for t in msg.transforms}
    return frames


def test_foxglove_layout_names_only_what_a_run_has(run):
    layout = json.loads((WORKSPACE / "viewers" / "nao_stack.foxglove.json").read_text())
    paths, frames = _foxglove_references(layout)
    assert frames and frames <= _run_frames(run), frames - _run_frames(run)
    for value in paths:
        topic, dot, rest = value.partition(".")
        field_path = dot + rest
        assert run["messages"].get(topic), f"{topic} not in the run"
        _resolve(run["messages"][topic][-1][1], field_path)
    for kind in ("Plot", "StateTransitions", "3D", "DiagnosticStatusPanel"):
        assert any(k.startswith(kind + "!") for k in layout["configById"]), kind


def test_rviz_config_names_only_what_a_run_has(run):
    config = yaml.safe_load((WORKSPACE / "viewers" / "nao_stack.rviz").read_text())
    topics, frames = set(), set()
    _rviz_references(config, topics, frames)
    assert {"/robot_description", "/mpc/markers", "/mpc/predicted_com"} <= topics
    for topic in topics:
        assert run["messages"].get(topic), f"{topic} not in the run"
    assert frames <= _run_frames(run), frames - _run_frames(run)
