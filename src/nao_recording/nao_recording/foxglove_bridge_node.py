"""``foxglove_bridge``: the stack's topics live in Foxglove, without a full ROS install.

A Foxglove WebSocket server (``foxglove-sdk``; subprotocol ``foxglove.sdk.v1``, the
messages of ``foxglove.websocket.v1``) on
``ws://address:port`` (127.0.0.1:8765 by default) advertises every ROS topic the
allow-list selects, with its ``ros2msg`` schema (the .msg text and its dependencies, as
in the bags) and ``cdr`` encoding, and streams the messages as they came off DDS: the
CDR bytes are never decoded. What foxglove_bridge does on a full install.

A topic is read only while a client subscribes to it (transient-local topics such as
``/tf_static`` and ``/robot_description`` always, their last message is sent again to
each new subscriber). Messages are drained on a wall-clock timer (``poll_period``) from
raw subscriptions that do not wake the executor per message; log time = the DDS source
timestamp (ns, wall clock). At exit the node logs how many messages it forwarded per topic.

foxglove-sdk 0.30 sends a new channel's advertisement to a connected client before it
records the channel as advertised to that client: a client that answers at once can be
refused ("unknown channel"), and it then has to subscribe again. Foxglove's app shows
the error; the tests' client subscribes again.
"""

from __future__ import annotations

import fnmatch
import sys
import threading
from dataclasses import dataclass

import foxglove
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy

from nao_locomotion.bag import MessageDefinitionError
from nao_locomotion.bag.msgdef import ros2msg_schema
from nao_locomotion.parameters import Param, param, schema
from nao_recording.bag_io.ros_types import message_class, subscription_qos
from nao_recording.recorder_node import split_topics
from nao_ros_common.parameters import declare_schema
from nao_ros_common.polled_topics import PolledTopics
from nao_ros_common.runner import run_node


@dataclass(frozen=True)
class BridgeParams:
    """The bridge's parameters: where it listens, what it bridges, how it forwards."""

    address: str = param("127.0.0.1", "",
                         "interface to listen on (0.0.0.0: every interface)")
    port: int = param(8765, "", "TCP port of the WebSocket server (0: any free port)",
                      0, 65535)
    topics: str = param("", "", "allow-list: topic names or glob patterns, comma separated; "
                        "empty = every topic")
    exclude_topics: str = param("/parameter_events,/rosout", "",
                                "topics never bridged (names or globs), comma separated")
    discovery_period: float = param(1.0, "s", "period of the search for new topics",
                                    0.05, 60.0)
    poll_period: float = param(0.02, "s (wall)",
                               "period of the forwarding of received messages", 0.002, 1.0)
    queue_depth: int = param(100, "messages", "messages kept per topic between two polls",
                             1, 10000)


BRIDGE_SCHEMA: tuple[Param, ...] = schema(BridgeParams)


def _matches(topic: str, patterns: list[str]) -> bool:
    return any(fnmatch.fnmatchcase(topic, p) for p in patterns)


class _Subscriptions:
    """Which channels Foxglove clients subscribe to (called from the server's threads)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.clients: dict[str, set[int]] = {}
        self.resend: set[str] = set()

    def on_subscribe(self, client, channel) -> None:
        with self.lock:
            self.clients.setdefault(channel.topic, set()).add(client.id)
            self.resend.add(channel.topic)

    def on_unsubscribe(self, client, channel) -> None:
        with self.lock:
            self.clients.get(channel.topic, set()).discard(client.id)

    def wanted(self) -> tuple[set[str], set[str]]:
        """(topics with subscribers, topics just subscribed to), the latter reset."""
        with self.lock:
            resend, self.resend = self.resend, set()
            return {t for t, c in self.clients.items() if c}, resend


class FoxgloveBridgeNode(Node):
    """See the module docstring."""

    def __init__(self):
        super().__init__("foxglove_bridge")
        self.params = p = declare_schema(self, BRIDGE_SCHEMA)
        self._allowed = split_topics(p["topics"]) if p["topics"] else ["*"]
        self._excluded = split_topics(p["exclude_topics"])
        self._topics = PolledTopics(self)
        self._channels: dict[str, foxglove.Channel] = {}
        self._latched: dict[str, bytes | None] = {}
        self._qos: dict[str, object] = {}
        self._classes: dict[str, type] = {}
        self._skipped: set[str] = set()
        self._forwarded: dict[str, int] = {}
        self._wanted_by_clients = _Subscriptions()
        self._foxglove = foxglove.Context()
        self.server = foxglove.start_server(
            name="nao_mpc_ros", host=p["address"], port=p["port"], context=self._foxglove,
            server_listener=self._wanted_by_clients)
        self.get_logger().info(f"Foxglove WebSocket server on ws://{p['address']}:"
                               f"{self.server.port}")
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(p["discovery_period"], self.discover, clock=steady)
        self.create_timer(p["poll_period"], self.poll, clock=steady)
        self.discover()

    def _selected(self, topic: str) -> bool:
        return _matches(topic, self._allowed) and not _matches(topic, self._excluded)

    def discover(self) -> None:
        """Advertise every selected topic that has publishers (once)."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self._channels or topic in self._skipped or not self._selected(topic):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            try:
                msg_class = message_class(types[0])
                schema = ros2msg_schema(types[0]).encode()
            except (ImportError, MessageDefinitionError) as exc:
                self.get_logger().error(f"not bridging {topic}: {exc}")
                self._skipped.add(topic)
                continue
            self._channels[topic] = foxglove.Channel(
                topic, message_encoding="cdr", context=self._foxglove,
                schema=foxglove.Schema(name=types[0], encoding="ros2msg", data=schema))
            self._classes[topic] = msg_class
            self._forwarded[topic] = 0
            self._qos[topic] = subscription_qos(publishers, self.params["queue_depth"])
            if self._qos[topic].durability == DurabilityPolicy.TRANSIENT_LOCAL:
                self._latched[topic] = None
                self._topics.subscribe(topic, msg_class, self._qos[topic])

    def poll(self) -> None:
        """Follow the clients' subscriptions; forward what arrived since the last poll."""
        wanted, resend = self._wanted_by_clients.wanted()
        for topic in self._channels:
            if topic in self._latched:
                continue
            if topic in wanted and not self._topics.subscribed(topic):
                self._topics.subscribe(topic, self._classes[topic], self._qos[topic])
            elif topic not in wanted and self._topics.subscribed(topic):
                self._topics.unsubscribe(topic)
        for topic, channel in self._channels.items():
            taken = self._topics.take(topic)
            if topic in self._latched:
                if topic in resend and not taken and self._latched[topic] is not None:
                    channel.log(self._latched[topic])
                if taken:
                    self._latched[topic] = taken[-1][0]
            for data, info in taken:
                channel.log(data, log_time=info.get("source_timestamp"))
            self._forwarded[topic] += len(taken)

    def close(self) -> None:
        counts = ", ".join(f"{t} {n}" for t, n in sorted(self._forwarded.items()))
        self.get_logger().info(f"messages forwarded: {counts or 'none'}")
        self.server.stop()
        self._topics.close()


def main(args: list[str] | None = None) -> int:
    return run_node(FoxgloveBridgeNode, args)


if __name__ == "__main__":
    sys.exit(main())
