"""BagWriter output read back by independent readers (rosbags, mcap), crash bound, errors."""

import pathlib
import shutil

import pytest
import yaml
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from nao_locomotion.bag import BagWriteError, BagWriter, QosProfile

JOINTS = [f"J{i}" for i in range(25)]
STORE = get_typestore(Stores.ROS2_JAZZY)


def joint_state(k: int) -> bytes:
    msg = JointState(name=JOINTS, position=[0.001 * k] * 25, velocity=[0.0] * 25,
                     effort=[0.0] * 25)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 2_000_000, 1_000_000_000)
    return serialize_message(msg)


def write_bag(path: pathlib.Path, n: int, compression: str = "zstd", **kwargs):
    writer = BagWriter(path, compression=compression, chunk_size=64_000, **kwargs)
    js = writer.add_topic("/joint_states", "sensor_msgs/msg/JointState",
                          [QosProfile(history="keep_last", depth=20)])
    desc = writer.add_topic("/robot_description", "std_msgs/String",
                            [QosProfile(durability="transient_local")])
    writer.write(desc, 1_000, serialize_message(String(data="<robot/>")))
    for k in range(n):
        writer.write(js, 2_000 + k * 2_000_000, joint_state(k), publish_time=1_500 + k)
    return writer


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_rosbags_reads_back_every_message(tmp_path, compression):
    bag = tmp_path / "run"
    write_bag(bag, 3000, compression).close()
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts == {"/joint_states": 3000, "/robot_description": 1}
        conn = {c.topic: c for c in reader.connections}
        assert conn["/robot_description"].ext.offered_qos_profiles[0].durability.name == \
            "TRANSIENT_LOCAL"
        assert conn["/joint_states"].digest == STORE.hash_rihs01("sensor_msgs/msg/JointState")
        positions = [STORE.deserialize_cdr(raw, c.msgtype).position[0]
                     for c, _, raw in reader.messages([conn["/joint_states"]])]
    assert positions == pytest.approx([0.001 * k for k in range(3000)])


def test_mcap_summary_and_chunks(tmp_path):
    bag = tmp_path / "run"
    write_bag(bag, 3000).close()
    with open(bag / "run_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        assert header.profile == "ros2"
        assert {s.name: s.encoding for s in summary.schemas.values()} == {
            "sensor_msgs/msg/JointState": "ros2msg", "std_msgs/msg/String": "ros2msg"}
        channels = {c.topic: c for c in summary.channels.values()}
        assert {c.message_encoding for c in channels.values()} == {"cdr"}
        qos = yaml.safe_load(channels["/joint_states"].metadata["offered_qos_profiles"])
        assert qos[0]["history"] == "keep_last" and qos[0]["depth"] == 20
        assert channels["/joint_states"].metadata["topic_type_hash"].startswith("RIHS01_")
        assert len(summary.chunk_indexes) > 10
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        assert summary.statistics.message_count == 3001
        times = [m.log_time for _, ch, m in reader.iter_messages(topics=["/joint_states"])]
        assert times == sorted(times) and len(times) == 3000
        names = [r.name for r in reader.iter_metadata()]
        assert names == ["rosbag2"]


def test_metadata_yaml_matches_file(tmp_path):
    bag = tmp_path / "run"
    write_bag(bag, 100).close()
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["run_0.mcap"]
    assert info["message_count"] == 101
    assert info["starting_time"]["nanoseconds_since_epoch"] == 1_000
    assert info["duration"]["nanoseconds"] == 2_000 + 99 * 2_000_000 - 1_000
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert topics["/joint_states"]["message_count"] == 100
    assert topics["/joint_states"]["topic_metadata"]["offered_qos_profiles"][0][
        "reliability"] == "reliable"


def test_unflushed_chunk_is_the_only_loss(tmp_path):
    """A copy of the file taken while recording (what SIGKILL leaves) holds every message
    written before the open chunk's age reached max_chunk_age."""
    now = [0.0]
    bag = tmp_path / "run"
    writer = BagWriter(bag, chunk_size=1 << 30, max_chunk_age=0.5, clock=lambda: now[0])
    channel = writer.add_topic("/joint_states", "sensor_msgs/msg/JointState")
    for k in range(1000):  # 2 s at 500 Hz
        now[0] = k * 0.002
        writer.write(channel, k * 2_000_000, joint_state(k))
    killed = tmp_path / "killed"
    killed.mkdir()
    shutil.copy(bag / "run_0.mcap", killed / "killed_0.mcap")
    writer.close()
    from nao_locomotion.bag import repair_bag

    report = repair_bag(killed)
    kept = report.metadata.message_count
    assert 1000 - kept <= 0.5 / 0.002 + 1
    with Reader(killed) as reader:
        stamps = [STORE.deserialize_cdr(raw, c.msgtype).position[0]
                  for c, _, raw in reader.messages()]
    assert stamps == pytest.approx([0.001 * k for k in range(kept)])


def test_refuses_unwritable_or_nonempty_directory(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(BagWriteError, match="cannot create bag directory"):
        BagWriter(blocker / "bag")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "old.mcap").write_text("x")
    with pytest.raises(BagWriteError, match="not empty"):
        BagWriter(tmp_path / "full")


def test_too_little_free_space_refused_at_start(tmp_path):
    free = shutil.disk_usage(tmp_path).free
    with pytest.raises(BagWriteError, match="MB free"):
        BagWriter(tmp_path / "bag", min_free_bytes=free + 10**12)


def test_disk_full_is_a_clear_error_and_repairable(tmp_path):
    bag = tmp_path / "run"
    writer = write_bag(bag, 200)
    writer.flush_if_due()
    writer._mcap.flush_chunk()  # what is on disk before the failure
    writer._file = open("/dev/full", "wb", buffering=0)  # noqa: SIM115
    writer._mcap._stream = writer._file  # a disk that is now full
    channel = 1
    with pytest.raises(BagWriteError, match="disk full"):
        for k in range(5000):
            writer.write(channel, 10**9 + k, joint_state(k))
    with pytest.raises(BagWriteError, match="disk full"):
        writer.write(channel, 2 * 10**9, joint_state(0))
    with pytest.raises(BagWriteError, match="repair"):
        writer.close()
    from nao_locomotion.bag import repair_bag

    assert repair_bag(bag).metadata.message_count == 201
