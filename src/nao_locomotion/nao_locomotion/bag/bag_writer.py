"""Write a rosbag2 bag directory: ``<name>_0.mcap`` (ros2 profile) plus ``metadata.yaml``.

Channels carry ``offered_qos_profiles`` and ``topic_type_hash`` metadata and a ``ros2msg``
schema with dependencies, as rosbag2's MCAP storage plugin writes them; messages are CDR
bytes as they came off the wire. See :mod:`nao_locomotion.bag.mcap_writer` for chunking
and the crash bound. An unwritable directory or a full disk raises :class:`BagWriteError`
with the reason; the writer then refuses further writes and :meth:`BagWriter.close`
leaves a bag that :func:`nao_locomotion.bag.repair.repair_bag` can complete.
"""

from __future__ import annotations

import errno
import os
import pathlib
import shutil
import time
from collections.abc import Callable

from nao_locomotion.bag import msgdef
from nao_locomotion.bag.errors import BagWriteError
from nao_locomotion.bag.mcap_writer import McapChunkWriter
from nao_locomotion.bag.metadata import BagMetadata, TopicInfo, write_metadata
from nao_locomotion.bag.qos import QosProfile, dump_profiles

LIBRARY = "nao_locomotion.bag"


def storage_file_name(bag_dir: pathlib.Path) -> str:
    """rosbag2's name of the first storage file of a bag directory."""
    return f"{bag_dir.name}_0.mcap"


def _describe(exc: OSError, path: pathlib.Path) -> str:
    if exc.errno == errno.ENOSPC:
        return f"disk full while writing {path}"
    return f"cannot write {path}: {exc.strerror or exc}"


class BagWriter:
    """A bag being recorded. Not thread safe: call it from one thread.

    Args:
        bag_dir: directory to create (must not exist, or be empty).
        compression: chunk compression, "zstd", "lz4" or "none".
        chunk_size: uncompressed bytes after which a chunk is written.
        max_chunk_age: seconds (monotonic) after which an open chunk is written; with the
            caller's flush period this bounds what a SIGKILL loses.
        fsync: fsync after every chunk (survives power loss, costs I/O).
        min_free_bytes: refuse to start, or stop cleanly, below this much free disk space.
        clock: monotonic seconds used for chunk ages.
    """

    def __init__(self, bag_dir: str | os.PathLike, *, compression: str = "zstd",
                 compression_level: int = 1, chunk_size: int = 1 << 20,
                 max_chunk_age: float = 0.5, fsync: bool = False, min_free_bytes: int = 0,
                 custom_data: dict[str, str] | None = None,
                 clock: Callable[[], float] = time.monotonic):
        self.path = pathlib.Path(bag_dir)
        self._min_free = min_free_bytes
        self._custom = dict(custom_data or {})
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagWriteError(f"cannot create bag directory {self.path}: "
                                f"{exc.strerror or exc}") from exc
        if any(self.path.iterdir()):
            raise BagWriteError(f"bag directory {self.path} is not empty: refusing to overwrite")
        if not os.access(self.path, os.W_OK):
            raise BagWriteError(f"bag directory {self.path} is not writable")
        self._check_free_space()
        self.file_path = self.path / storage_file_name(self.path)
        try:
            self._file = open(self.file_path, "wb")  # noqa: SIM115 (closed in close())
            self._mcap = McapChunkWriter(
                self._file, library=LIBRARY, compression=compression,
                compression_level=compression_level, chunk_size=chunk_size,
                max_chunk_age=max_chunk_age, fsync=fsync, clock=clock)
        except OSError as exc:
            raise BagWriteError(_describe(exc, self.file_path)) from exc
        self._topics: dict[int, TopicInfo] = {}
        self._schemas: dict[str, int] = {}
        self._chunks_checked = 0
        #: Why writing failed (I/O error): the bag is then only repairable.
        self.failed: str | None = None
        #: Why writing stopped cleanly (low disk space): close() still completes the bag.
        self.stopped: str | None = None
        self.closed = False

    # -- recording --------------------------------------------------------------------------
    def add_topic(self, name: str, type_name: str,
                  offered_qos: list[QosProfile] | None = None) -> int:
        """Register a topic; returns the channel id to pass to :meth:`write`.

        Raises:
            MessageDefinitionError: if the type's .msg files are not installed.
            BagWriteError: on I/O failure.
        """
        type_name = msgdef.full_type_name(type_name)
        schema_text = msgdef.ros2msg_schema(type_name)
        type_hash = msgdef.type_hash(type_name)
        qos = list(offered_qos or [])
        with self._io():
            if type_name not in self._schemas:
                self._schemas[type_name] = self._mcap.add_schema(
                    type_name, "ros2msg", schema_text.encode())
            channel_id = self._mcap.add_channel(
                name, "cdr", self._schemas[type_name],
                {"offered_qos_profiles": dump_profiles(qos), "topic_type_hash": type_hash})
        self._topics[channel_id] = TopicInfo(name=name, type=type_name,
                                             offered_qos_profiles=qos,
                                             type_description_hash=type_hash)
        return channel_id

    def write(self, channel_id: int, log_time: int, data: bytes,
              publish_time: int | None = None, sequence: int = 0) -> None:
        """Record one serialized message; times in ns of the clock in use."""
        with self._io():
            self._mcap.add_message(channel_id, log_time, data, publish_time, sequence)
        self._after_chunk()

    def flush_if_due(self) -> None:
        """Write the open chunk if it is older than ``max_chunk_age`` (call periodically)."""
        with self._io():
            self._mcap.flush_if_due()
        self._after_chunk()

    @property
    def message_count(self) -> int:
        return self._mcap.message_count

    def metadata(self) -> BagMetadata:
        """Metadata of what has been handed to the writer so far."""
        counts = self._mcap.channel_counts
        start, end = self._mcap.time_range
        topics = []
        for channel_id, info in self._topics.items():
            info.message_count = counts.get(channel_id, 0)
            topics.append(info)
        return BagMetadata(relative_file_paths=[self.file_path.name], topics=topics,
                           starting_time=start, duration=max(0, end - start),
                           message_count=self._mcap.message_count,
                           custom_data=self._custom)

    def close(self) -> BagMetadata:
        """Finish the MCAP file and write metadata.yaml.

        Raises:
            BagWriteError: if the writer failed earlier or writing fails now; the bag on
                disk is then repairable up to its last complete chunk.
        """
        if self.closed:
            return self.metadata()
        self.closed = True
        if self.failed is not None:
            self._file.close()
            raise BagWriteError(f"{self.failed}; repair with `recorder --repair {self.path}`")
        metadata = self.metadata()
        try:
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": metadata.to_yaml()})
            self._mcap.finish()
            self._file.close()
            write_metadata(self.path, metadata)
        except OSError as exc:
            raise BagWriteError(_describe(exc, self.path)) from exc
        return metadata

    # -- internals --------------------------------------------------------------------------
    def _io(self):
        return _IoGuard(self)

    def _check_free_space(self) -> None:
        if self._min_free <= 0:
            return
        free = shutil.disk_usage(self.path).free
        if free < self._min_free:
            raise BagWriteError(f"only {free / 1e6:.1f} MB free on {self.path}'s disk, "
                                f"{self._min_free / 1e6:.1f} MB required")

    def _after_chunk(self) -> None:
        if self._mcap.chunk_count != self._chunks_checked:
            self._chunks_checked = self._mcap.chunk_count
            try:
                self._check_free_space()
            except BagWriteError as exc:
                self.stopped = f"{exc}: recording stopped"
                raise BagWriteError(self.stopped) from None


class _IoGuard:
    """Turns OSError into BagWriteError and refuses I/O after a failure."""

    def __init__(self, writer: BagWriter):
        self._writer = writer

    def __enter__(self):
        if self._writer.failed is not None or self._writer.stopped is not None:
            raise BagWriteError(self._writer.failed or self._writer.stopped)
        if self._writer.closed:
            raise BagWriteError(f"bag {self._writer.path} is closed")

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None and issubclass(exc_type, OSError):
            self._writer.failed = _describe(exc, self._writer.file_path)
            raise BagWriteError(self._writer.failed) from exc
        return False
