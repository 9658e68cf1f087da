"""A chunked, compressed MCAP writer with a bound on what a crash can lose.

Schemas and channels are written to the file as soon as they are added (outside chunks),
messages are buffered into a chunk that is compressed (zstd or lz4) and written, with its
message indexes, when it reaches ``chunk_size`` bytes or when it is older than
``max_chunk_age`` seconds (checked on every message and by :meth:`flush_if_due`). After
every chunk the stream is flushed to the OS (and fsync'ed if asked), so a killed process
loses at most the messages of the open chunk. :meth:`finish` writes the summary (schemas,
channels, statistics, chunk and metadata indexes) and the footer.
"""

from __future__ import annotations

import os
import struct
import time
import zlib
from collections import defaultdict
from collections.abc import Callable
from typing import BinaryIO

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    MessageIndex,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
COMPRESSIONS = ("zstd", "lz4", "none")
_MESSAGE_HEADER = struct.Struct("<BQHIQQ")  # opcode, length, channel, sequence, log, publish


def compressor(name: str, level: int) -> Callable[[bytes], bytes]:
    """A function compressing one chunk with ``name`` ("zstd", "lz4" or "none")."""
    if name == "zstd":
        import zstandard

        return zstandard.ZstdCompressor(level=level).compress
    if name == "lz4":
        import lz4.frame

        return lambda data: lz4.frame.compress(data, compression_level=max(0, level))
    if name == "none":
        return bytes
    raise ValueError(f"compression must be one of {COMPRESSIONS}, got {name!r}")


class McapChunkWriter:
    """Writes an MCAP stream; see the module docstring for the chunking and crash bound."""

    def __init__(self, stream: BinaryIO, *, profile: str = "ros2", library: str = "nao_locomotion",
                 compression: str = "zstd", compression_level: int = 1,
                 chunk_size: int = 1 << 20, max_chunk_age: float = 0.5, fsync: bool = False,
                 clock: Callable[[], float] = time.monotonic):
        self._stream = stream
        self._compress = compressor(compression, compression_level)
        self._compression = "" if compression == "none" else compression
        self._chunk_size = chunk_size
        self._max_chunk_age = max_chunk_age
        self._fsync = fsync
        self._clock = clock
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._counts: dict[int, int] = defaultdict(int)
        self._start_time: int | None = None
        self._end_time = 0
        self._reset_chunk()
        self._offset = 0
        self._write(MAGIC)
        self._write_record(Header(profile=profile, library=library))
        self._sync()

    # -- public API -------------------------------------------------------------------------
    @property
    def message_count(self) -> int:
        return sum(self._counts.values())

    @property
    def chunk_count(self) -> int:
        return len(self._chunk_indexes)

    @property
    def channel_counts(self) -> dict[int, int]:
        return dict(self._counts)

    @property
    def time_range(self) -> tuple[int, int]:
        """(first, last) message log time (ns); (0, 0) when empty."""
        return (self._start_time or 0, self._end_time)

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._write_record(schema)
        self._sync()
        return schema.id

    def add_channel(self, topic: str, message_encoding: str, schema_id: int,
                    metadata: dict[str, str]) -> int:
        channel = Channel(id=len(self._channels) + 1, topic=topic,
                          message_encoding=message_encoding, schema_id=schema_id,
                          metadata=metadata)
        self._channels.append(channel)
        self._write_record(channel)
        self._sync()
        return channel.id

    def add_message(self, channel_id: int, log_time: int, data: bytes,
                    publish_time: int | None = None, sequence: int = 0) -> None:
        """Append one message (times in ns) to the open chunk."""
        if not self._chunk:
            self._chunk_opened = self._clock()
            self._chunk_start = log_time
            self._chunk_end = log_time
        else:
            self._chunk_start = min(self._chunk_start, log_time)
            self._chunk_end = max(self._chunk_end, log_time)
        self._index[channel_id].append((log_time, len(self._chunk)))
        self._chunk += _MESSAGE_HEADER.pack(
            Opcode.MESSAGE, 22 + len(data), channel_id, sequence & 0xFFFFFFFF, log_time,
            log_time if publish_time is None else publish_time)
        self._chunk += data
        self._counts[channel_id] += 1
        if self._start_time is None or log_time < self._start_time:
            self._start_time = log_time
        self._end_time = max(self._end_time, log_time)
        if (len(self._chunk) >= self._chunk_size
                or self._clock() - self._chunk_opened >= self._max_chunk_age):
            self.flush_chunk()

    def flush_if_due(self) -> bool:
        """Write the open chunk if it is older than ``max_chunk_age``; True if written."""
        if self._chunk and self._clock() - self._chunk_opened >= self._max_chunk_age:
            self.flush_chunk()
            return True
        return False

    def flush_chunk(self) -> None:
        """Compress and write the open chunk and its message indexes, then sync."""
        if not self._chunk:
            return
        raw = bytes(self._chunk)
        compressed = self._compress(raw)
        chunk_start = self._offset
        self._write_record(Chunk(compression=self._compression, data=compressed,
                                 message_start_time=self._chunk_start,
                                 message_end_time=self._chunk_end,
                                 uncompressed_crc=zlib.crc32(raw), uncompressed_size=len(raw)))
        chunk_length = self._offset - chunk_start
        offsets: dict[int, int] = {}
        for channel_id, records in self._index.items():
            offsets[channel_id] = self._offset
            self._write_record(MessageIndex(channel_id=channel_id, records=records))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start, message_end_time=self._chunk_end,
            chunk_start_offset=chunk_start, chunk_length=chunk_length,
            message_index_offsets=offsets,
            message_index_length=self._offset - chunk_start - chunk_length,
            compression=self._compression, compressed_size=len(compressed),
            uncompressed_size=len(raw)))
        self._reset_chunk()
        self._sync()

    def add_metadata(self, name: str, data: dict[str, str]) -> None:
        self.flush_chunk()
        offset = self._offset
        self._write_record(Metadata(name=name, metadata=data))
        self._metadata_indexes.append(MetadataIndex(offset=offset, length=self._offset - offset,
                                                    name=name))

    def finish(self) -> None:
        """Write the last chunk, the summary section and the footer; leaves the stream open."""
        self.flush_chunk()
        self._write_record(DataEnd(data_section_crc=0))
        summary_start = self._offset
        groups: list[SummaryOffset] = []
        for opcode, records in (
                (Opcode.SCHEMA, self._schemas), (Opcode.CHANNEL, self._channels),
                (Opcode.STATISTICS, [self._statistics()]),
                (Opcode.CHUNK_INDEX, self._chunk_indexes),
                (Opcode.METADATA_INDEX, self._metadata_indexes)):
            if not records:
                continue
            start = self._offset
            for record in records:
                self._write_record(record)
            groups.append(SummaryOffset(group_opcode=opcode, group_start=start,
                                        group_length=self._offset - start))
        summary_offset_start = self._offset
        for group in groups:
            self._write_record(group)
        self._write_record(Footer(summary_start=summary_start,
                                  summary_offset_start=summary_offset_start, summary_crc=0))
        self._write(MAGIC)
        self._sync()

    # -- internals --------------------------------------------------------------------------
    def _statistics(self) -> Statistics:
        return Statistics(
            message_count=self.message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=self._start_time or 0, message_end_time=self._end_time,
            channel_message_counts=dict(self._counts))

    def _reset_chunk(self) -> None:
        self._chunk = bytearray()
        self._index: dict[int, list[tuple[int, int]]] = defaultdict(list)
        self._chunk_opened = 0.0
        self._chunk_start = 0
        self._chunk_end = 0

    def _write_record(self, record) -> None:
        builder = RecordBuilder()
        record.write(builder)
        self._write(builder.end())

    def _write(self, data: bytes) -> None:
        self._stream.write(data)
        self._offset += len(data)

    def _sync(self) -> None:
        self._stream.flush()
        if self._fsync:
            os.fsync(self._stream.fileno())
