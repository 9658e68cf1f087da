"""recorder: record topics, raw (serialized), to a rosbag2-compatible MCAP bag directory.

Subscribes to every topic (or the ``topics`` parameter's list) as soon as it has a
publisher, discovering new topics every ``discovery_period``; each message is stored with
its CDR bytes, log time = its reception on the node's clock (sim time under
``use_sim_time``) and publish time = the publisher's source timestamp. SIGINT/SIGTERM
finalise the bag; after SIGKILL ``recorder --repair DIR`` completes it (see
docs/recording.md for the loss bound).

The recording subscriptions belong to a second node that no executor spins: every
``poll_period`` the recorder takes whatever each one holds, in one batch per topic. A
callback per message cost 0.27 ms of executor overhead (86 % of a core for the stack's
3,150 msg/s, against 105,000 msg/s through the MCAP writer alone), and rclpy's
EventsExecutor cannot hand a callback the message info (source timestamp, sequence
number) the bag keeps. A message's log time is its DDS reception time carried over to
the node's clock: the clock's time at the poll less the wall time since reception,
kept within the interval since the previous poll (sim time may run slower than the
wall).

Usage:  recorder [--ros-args -p output_dir:=DIR ...]      record
        recorder --repair DIR                              repair a killed recording
"""

from __future__ import annotations

import datetime
import pathlib
import sys
import time
from dataclasses import dataclass

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from nao_locomotion.bag import BagError, BagWriter, MessageDefinitionError, repair_bag
from nao_locomotion.parameters import Param, ParameterError, param, schema
from nao_recording.bag_io.ros_types import bag_qos, message_class, subscription_qos
from nao_ros_common.parameters import declare_schema
from nao_ros_common.polled_topics import PolledTopics
from nao_ros_common.process_priority import NICE_ADJUSTMENT_DOC, apply_nice_adjustment
from nao_ros_common.runner import run_node


@dataclass(frozen=True)
class RecorderParams:
    """The recorder's parameters: what to record, MCAP chunking and compression, safety."""

    output_dir: str = param("", "", "bag directory to create; empty = runs/<UTC timestamp>")
    topics: str = param("", "", "topics to record, comma separated; empty = all topics")
    exclude_topics: str = param("/parameter_events", "", "topics never recorded, comma separated")
    discovery_period: float = param(0.5, "s", "period of the search for new topics", 0.05, 60.0)
    queue_depth: int = param(1000, "messages", "subscription history depth per topic", 1, 100000)
    compression: str = param("zstd", "", "chunk compression", choices=("zstd", "lz4", "none"))
    compression_level: int = param(1, "", "compressor level (zstd 1..19, lz4 0..16)", 0, 19)
    chunk_size: int = param(1048576, "bytes", "uncompressed chunk size", 4096, 1073741824)
    max_chunk_age: float = param(
        0.5, "s",
        "an open chunk older than this is written (crash bound)",
        0.01, 60.0)
    flush_period: float = param(0.1, "s", "period of the check for a chunk to write", 0.01, 10.0)
    poll_period: float = param(0.01, "s", "period of the batch take of every recorded topic "
                               "(queue_depth must hold a topic's messages of one period)",
                               0.001, 1.0)
    fsync: bool = param(False, "", "fsync after every chunk (survive power loss)")
    min_free_space: float = param(
        50.0, "MB",
        "refuse to start / stop cleanly below this free space",
        0.0, 10000000.0)
    status_period: float = param(5.0, "s", "period of the progress log line", 0.5, 3600.0)
    nice_adjustment: int = param(5, *NICE_ADJUSTMENT_DOC)


RECORDER_SCHEMA: tuple[Param, ...] = schema(RecorderParams)


def default_bag_dir() -> pathlib.Path:
    """``runs/<UTC timestamp>`` relative to the working directory."""
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y%m%dT%H%M%SZ")
    return pathlib.Path("runs") / stamp


def split_topics(value: str) -> list[str]:
    """``"/a, /b /c"`` -> ``["/a", "/b", "/c"]`` (names made absolute)."""
    names = [t for t in value.replace(",", " ").split() if t]
    return [t if t.startswith("/") else "/" + t for t in names]


class RecorderNode(Node):
    """Records raw messages into a :class:`BagWriter`; see the module docstring."""

    def __init__(self):
        super().__init__("recorder")
        self.params = p = declare_schema(self, RECORDER_SCHEMA)
        apply_nice_adjustment(self, p["nice_adjustment"])
        self.exit_status = 0
        self.bag_dir = pathlib.Path(p["output_dir"]) if p["output_dir"] else default_bag_dir()
        self._wanted = set(split_topics(p["topics"]))
        self._excluded = set(split_topics(p["exclude_topics"]))
        try:
            self.writer = BagWriter(
                self.bag_dir, compression=p["compression"],
                compression_level=p["compression_level"], chunk_size=p["chunk_size"],
                max_chunk_age=p["max_chunk_age"], fsync=p["fsync"],
                min_free_bytes=int(p["min_free_space"] * 1e6))
        except BagError as exc:
            raise ParameterError(f"cannot record: {exc}") from exc
        #: The recording subscriptions, on a node no executor spins; polled.
        self._tap = PolledTopics(self)
        self._recorded: dict[str, int] = {}  # topic -> channel
        self._skipped: set[str] = set()
        self._last_poll_ns = 0
        self._last_sequence: dict[str, int] = {}
        self._publisher_count: dict[str, int] = {}
        #: Messages a single-publisher topic's sequence numbers show as never received.
        self.drops: dict[str, int] = {}
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p["discovery_period"], self.discover, clock=steady)
        self.create_timer(p["flush_period"], self._flush, clock=steady)
        self.create_timer(p["poll_period"], self.poll, clock=steady)
        self.create_timer(p["status_period"], self._status, clock=steady)
        self.get_logger().info(f"recording to {self.bag_dir.resolve()}")
        self.discover()

    # -- discovery --------------------------------------------------------------------------
    def _selected(self, topic: str) -> bool:
        if topic in self._excluded:
            return False
        return not self._wanted or topic in self._wanted

    def discover(self) -> None:
        """Subscribe to selected topics that have publishers and are not recorded yet."""
        if self.writer.closed:
            return
        for topic, types in self.get_topic_names_and_types():
            publishers = self.get_publishers_info_by_topic(topic)
            self._publisher_count[topic] = len(publishers)
            if topic in self._recorded or topic in self._skipped:
                continue
            if not self._selected(topic) or not publishers:
                continue
            self._subscribe(topic, types, publishers)

    def _subscribe(self, topic: str, types: list[str], publishers) -> None:
        type_name = types[0]
        if len(types) > 1:
            self.get_logger().warning(f"{topic} has several types {types}: recording {type_name}")
        try:
            msg_class = message_class(type_name)
            channel = self.writer.add_topic(topic, type_name,
                                            [bag_qos(p.qos_profile) for p in publishers])
        except (ImportError, MessageDefinitionError) as exc:
            self.get_logger().error(f"not recording {topic}: unknown type {type_name} ({exc})")
            self._skipped.add(topic)
            return
        except BagError as exc:
            self._stop(str(exc))
            return
        qos = subscription_qos(publishers, self.params["queue_depth"])
        self._tap.subscribe(topic, msg_class, qos)
        self._recorded[topic] = channel
        self.get_logger().info(f"recording {topic} [{type_name}]")

    # -- recording ----------------------------------------------------------------------------
    def poll(self) -> None:
        """Write every message the recording subscriptions hold (see the module docstring)."""
        if self.writer.closed or self.exit_status:
            return
        now = self.get_clock().now().nanoseconds
        wall = time.time_ns()
        since = min(self._last_poll_ns, now)
        self._last_poll_ns = now
        write = self.writer.write
        try:
            for topic, channel in self._recorded.items():
                for data, info in self._tap.take(topic):
                    sequence = info.get("publication_sequence_number") or 0
                    self._count_gap(topic, sequence)
                    received = info.get("received_timestamp") or wall
                    log_time = min(now, max(since, now - (wall - received)))
                    write(channel, log_time, data, info.get("source_timestamp"), sequence)
        except BagError as exc:
            self._stop(str(exc))

    def _count_gap(self, topic: str, sequence: int) -> None:
        # Sequence numbers are per publisher; gaps only mean loss with a single publisher.
        last = self._last_sequence.get(topic)
        self._last_sequence[topic] = sequence
        if last is not None and sequence > last + 1 and self._publisher_count.get(topic) == 1:
            self.drops[topic] = self.drops.get(topic, 0) + sequence - last - 1

    # -- periodic work, stop ----------------------------------------------------------------
    def _flush(self) -> None:
        if self.writer.closed:
            return
        try:
            self.writer.flush_if_due()
        except BagError as exc:
            self._stop(str(exc))

    def _status(self) -> None:
        dropped = ", ".join(f"{t} {n}" for t, n in sorted(self.drops.items()))
        self.get_logger().info(f"{self.writer.message_count} messages on "
                               f"{len(self._recorded)} topics; dropped: {dropped or 'none'}")

    def _stop(self, reason: str) -> None:
        """Stop recording cleanly after a write failure and end the process (status 1)."""
        if self.writer.closed:
            return
        self.get_logger().error(f"recording stopped: {reason}")
        self.exit_status = 1
        self.close()
        self.context.try_shutdown()

    def close(self) -> None:
        """Finalise the bag (MCAP summary + metadata.yaml); safe to call twice."""
        if self.writer.closed:
            return
        try:
            self.poll()  # what DDS already delivered
        except Exception as exc:  # shutdown races: keep what was taken
            self.get_logger().warning(f"the last take stopped: {exc}")
        self._recorded.clear()
        self._tap.close()
        try:
            metadata = self.writer.close()
        except BagError as exc:
            self.get_logger().error(str(exc))
            self.exit_status = 1
            return
        self.get_logger().info(
            f"bag {self.bag_dir} closed: {metadata.message_count} messages, "
            f"{len(metadata.topics)} topics, {sum(self.drops.values())} dropped")


def repair_main(bag_dir: str) -> int:
    """``recorder --repair DIR``: complete a killed recording; prints what was kept."""
    try:
        report = repair_bag(bag_dir)
    except (BagError, OSError) as exc:
        print(f"repair failed: {exc}", file=sys.stderr)
        return 1
    action = "reindexed" if report.rewritten else "already complete;"
    print(f"{report.mcap_path}: {action} metadata.yaml written, "
          f"{report.metadata.message_count} messages on {len(report.metadata.topics)} topics")
    for topic in report.metadata.topics:
        print(f"  {topic.name} [{topic.type}]: {topic.message_count}")
    for note in report.notes:
        print(f"  note: {note}")
    return 0


def main(args: list[str] | None = None) -> int:
    argv = list(sys.argv if args is None else args)
    if "--repair" in argv:
        index = argv.index("--repair")
        if index + 1 >= len(argv):
            print("usage: recorder --repair BAG_DIR", file=sys.stderr)
            return 2
        return repair_main(argv[index + 1])
    nodes: list[RecorderNode] = []

    def factory() -> RecorderNode:
        nodes.append(RecorderNode())
        return nodes[-1]

    status = run_node(factory, argv)
    return status or (nodes[0].exit_status if nodes else 0)


if __name__ == "__main__":
    sys.exit(main())
