"""Repair a bag whose recorder was killed: reindex its MCAP file, rewrite metadata.yaml.

A killed recorder leaves ``<name>_0.mcap`` without summary or footer and no
``metadata.yaml``. :func:`repair_bag` reads the file sequentially up to the last complete
record (schemas and channels are written on arrival, messages in chunks, so everything up
to the last complete chunk is kept), writes a complete, indexed MCAP in its place and a
``metadata.yaml`` describing it. A bag whose MCAP is already complete only gets its
``metadata.yaml`` regenerated from the file.
"""

from __future__ import annotations

import logging
import os
import pathlib
import struct
from dataclasses import dataclass, field

from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader

from nao_locomotion.bag.errors import BagReadError
from nao_locomotion.bag.mcap_writer import McapChunkWriter
from nao_locomotion.bag.metadata import BagMetadata, TopicInfo, write_metadata
from nao_locomotion.bag.qos import parse_profiles

_log = logging.getLogger(__name__)


@dataclass
class RepairReport:
    """What :func:`repair_bag` found and did."""

    mcap_path: pathlib.Path
    metadata: BagMetadata
    rewritten: bool
    notes: list[str] = field(default_factory=list)


def find_mcap(bag_dir: pathlib.Path) -> pathlib.Path:
    """The bag directory's MCAP file (``<name>_0.mcap``, else the only ``*.mcap``)."""
    if bag_dir.is_file() and bag_dir.suffix == ".mcap":
        return bag_dir
    preferred = bag_dir / f"{bag_dir.name}_0.mcap"
    if preferred.is_file():
        return preferred
    found = sorted(bag_dir.glob("*.mcap"))
    if len(found) != 1:
        raise BagReadError(f"{bag_dir}: expected one .mcap file, found {len(found)}")
    return found[0]


def is_complete(path: pathlib.Path) -> bool:
    """True if the MCAP file has a readable summary and footer."""
    try:
        with open(path, "rb") as stream:
            return make_reader(stream).get_summary() is not None
    except (McapError, OSError, struct.error, ValueError, EOFError):
        return False


def _metadata_from(channels: dict[int, Channel], schemas: dict[int, Schema],
                   counts: dict[int, int], start: int, end: int,
                   file_name: str) -> BagMetadata:
    topics = [TopicInfo(
        name=ch.topic, type=schemas[ch.schema_id].name if ch.schema_id in schemas else "",
        serialization_format=ch.message_encoding,
        offered_qos_profiles=parse_profiles(ch.metadata.get("offered_qos_profiles", "")),
        type_description_hash=ch.metadata.get("topic_type_hash", ""),
        message_count=counts.get(cid, 0)) for cid, ch in channels.items()]
    total = sum(counts.values())
    return BagMetadata(relative_file_paths=[file_name], topics=topics,
                       starting_time=start if total else 0,
                       duration=max(0, end - start) if total else 0, message_count=total)


def scan_metadata(path: pathlib.Path) -> BagMetadata:
    """Metadata of a complete MCAP file, from its summary."""
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    if summary is None:
        raise BagReadError(f"{path}: no summary (truncated file?)")
    stats = summary.statistics
    counts = dict(stats.channel_message_counts) if stats else {}
    start = stats.message_start_time if stats else 0
    end = stats.message_end_time if stats else 0
    return _metadata_from(dict(summary.channels), dict(summary.schemas), counts, start, end,
                          path.name)


def _salvage(path: pathlib.Path) -> tuple[dict[int, Schema], dict[int, Channel],
                                          list[Message], str]:
    """Schemas, channels and messages readable from a truncated file, and why it stopped."""
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    note = ""
    with open(path, "rb") as stream:
        reader = StreamReader(stream, validate_crcs=True)
        try:
            for record in reader.records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append(record)
        except (McapError, struct.error, EOFError, ValueError) as exc:
            note = f"stopped at an incomplete record ({type(exc).__name__}: {exc})"
    return schemas, channels, messages, note


def repair_bag(bag_dir: str | os.PathLike) -> RepairReport:
    """Make ``bag_dir`` a complete bag again (see module docstring).

    Raises:
        BagReadError: if there is no MCAP file or it is not an MCAP file at all.
    """
    bag_dir = pathlib.Path(bag_dir)
    path = find_mcap(bag_dir)
    if is_complete(path):
        metadata = scan_metadata(path)
        write_metadata(path.parent, metadata)
        return RepairReport(path, metadata, rewritten=False)
    schemas, channels, messages, note = _salvage(path)
    if not schemas and not channels and not messages:
        raise BagReadError(f"{path}: not an MCAP file or nothing recoverable ({note})")
    tmp = path.with_suffix(".mcap.repairing")
    with open(tmp, "wb") as stream:
        writer = McapChunkWriter(stream, library="nao_locomotion.bag.repair",
                                 max_chunk_age=float("inf"))
        schema_ids = {sid: writer.add_schema(s.name, s.encoding, s.data)
                      for sid, s in sorted(schemas.items())}
        channel_ids = {cid: writer.add_channel(c.topic, c.message_encoding,
                                               schema_ids.get(c.schema_id, 0), c.metadata)
                       for cid, c in sorted(channels.items())}
        for msg in messages:
            writer.add_message(channel_ids[msg.channel_id], msg.log_time, msg.data,
                               msg.publish_time, msg.sequence)
        writer.finish()
    os.replace(tmp, path)
    metadata = scan_metadata(path)
    write_metadata(bag_dir if bag_dir.is_dir() else path.parent, metadata)
    report = RepairReport(path, metadata, rewritten=True, notes=[note] if note else [])
    _log.info("repaired %s: %d messages kept", path, metadata.message_count)
    return report
