"""The project's bag reader: rosbag2 MCAP bags as raw CDR bytes or decoded messages.

Reads a bag directory (``metadata.yaml`` + ``*.mcap``) or a bare ``.mcap`` file, in log
time order. Decoding uses the schemas stored in the file (``ros2msg``) via
``mcap_ros2``, so no ROS installation is needed; decoded messages are plain namespaces
with the message's field names.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from nao_locomotion.bag.errors import BagReadError
from nao_locomotion.bag.metadata import METADATA_FILE, BagMetadata, TopicInfo, read_metadata
from nao_locomotion.bag.repair import find_mcap, is_complete, scan_metadata


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: topic, ``pkg/msg/Type``, times (ns), CDR bytes."""

    topic: str
    type: str
    log_time: int
    publish_time: int
    data: bytes


class BagReader:
    """Open a bag for reading.

    Raises:
        BagReadError: missing path, no or several MCAP files, truncated file (with the
            repair command to run), malformed metadata.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = pathlib.Path(path)
        if not self.path.exists():
            raise BagReadError(f"{self.path}: no such bag")
        self.mcap_path = find_mcap(self.path)
        if not is_complete(self.mcap_path):
            raise BagReadError(f"{self.mcap_path} is truncated or not an MCAP file (killed "
                               f"recorder?): repair it with `recorder --repair {self.path}`")
        if self.path.is_dir() and (self.path / METADATA_FILE).is_file():
            self.metadata: BagMetadata = read_metadata(self.path)
        else:
            self.metadata = scan_metadata(self.mcap_path)
        self.topics: dict[str, TopicInfo] = {t.name: t for t in self.metadata.topics}
        self._decoders = DecoderFactory()

    def messages(self, topics: Iterable[str] | None = None, start_time: int | None = None,
                 end_time: int | None = None) -> Iterator[BagMessage]:
        """Raw messages in log time order, optionally of some topics in [start, end) ns."""
        wanted = list(topics) if topics is not None else None
        try:
            with open(self.mcap_path, "rb") as stream:
                reader = make_reader(stream)
                for schema, channel, message in reader.iter_messages(
                        topics=wanted, start_time=start_time, end_time=end_time,
                        log_time_order=True):
                    yield BagMessage(channel.topic, schema.name if schema else "",
                                     message.log_time, message.publish_time, message.data)
        except McapError as exc:
            raise BagReadError(f"{self.mcap_path}: {exc}") from exc

    def decoded(self, topics: Iterable[str] | None = None) -> Iterator[tuple[BagMessage, Any]]:
        """(raw message, decoded message) pairs in log time order."""
        try:
            with open(self.mcap_path, "rb") as stream:
                reader = make_reader(stream, decoder_factories=[self._decoders])
                for schema, channel, message, decoded in reader.iter_decoded_messages(
                        topics=list(topics) if topics is not None else None,
                        log_time_order=True):
                    raw = BagMessage(channel.topic, schema.name if schema else "",
                                     message.log_time, message.publish_time, message.data)
                    yield raw, decoded
        except McapError as exc:
            raise BagReadError(f"{self.mcap_path}: {exc}") from exc
