"""Repair of truncated bags at any cut point; the playback clock's timing arithmetic."""

import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from std_msgs.msg import String

from nao_locomotion.bag import BagReader, BagReadError, BagWriter, PlaybackClock, repair_bag


def recorded(tmp_path, n=400):
    bag = tmp_path / "src"
    writer = BagWriter(bag, chunk_size=2_000)
    channel = writer.add_topic("/chatter", "std_msgs/msg/String")
    for k in range(n):
        writer.write(channel, 10**9 + k * 10**6, serialize_message(String(data=f"m{k:05d}")))
    writer.close()
    return (bag / "src_0.mcap").read_bytes()


@pytest.mark.parametrize("fraction", [0.1, 0.37, 0.5, 0.81, 0.99])
def test_truncated_bag_repairs_to_a_prefix(tmp_path, fraction):
    data = recorded(tmp_path)
    bag = tmp_path / "cut"
    bag.mkdir()
    (bag / "cut_0.mcap").write_bytes(data[:int(len(data) * fraction)])
    with pytest.raises(BagReadError, match="recorder --repair"):
        BagReader(bag)
    report = repair_bag(bag)
    assert report.rewritten
    with Reader(bag) as reader:
        texts = [raw[8:14].decode() for _, _, raw in reader.messages()]
        assert reader.message_count == len(texts)
    assert texts == [f"m{k:05d}" for k in range(len(texts))]
    assert len(texts) >= 400 * fraction - 60  # at most one chunk (~50 messages) short
    assert BagReader(bag).metadata.message_count == len(texts)


def test_repair_of_complete_bag_only_rewrites_metadata(tmp_path):
    recorded(tmp_path)
    (tmp_path / "src" / "metadata.yaml").unlink()
    report = repair_bag(tmp_path / "src")
    assert not report.rewritten and report.metadata.message_count == 400


def test_not_an_mcap_is_refused(tmp_path):
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk_0.mcap").write_bytes(b"not an mcap file at all")
    with pytest.raises(BagReadError):
        repair_bag(tmp_path / "junk")
    with pytest.raises(BagReadError, match="no such bag"):
        BagReader(tmp_path / "missing")


def test_playback_clock_rate_pause_resume():
    wall = [100.0]
    clock = PlaybackClock(rate=2.0, now=lambda: wall[0])
    clock.start(5 * 10**9)
    wall[0] += 1.0
    assert clock.now() == 7 * 10**9
    assert clock.wall_delay(9 * 10**9) == pytest.approx(1.0)
    clock.pause()
    wall[0] += 10.0
    assert clock.now() == 7 * 10**9 and clock.wall_delay(8 * 10**9) == float("inf")
    clock.resume()
    wall[0] += 0.5
    assert clock.now() == 8 * 10**9
    with pytest.raises(ValueError):
        PlaybackClock(rate=0.0)
