"""rosbag2 ``metadata.yaml`` (version 9, as ROS 2 Jazzy writes it): build, write, read."""

from __future__ import annotations

import os
import pathlib
from dataclasses import dataclass, field
from typing import Any

import yaml

from nao_locomotion.bag.errors import BagReadError
from nao_locomotion.bag.qos import QosProfile, parse_profiles

METADATA_FILE = "metadata.yaml"
METADATA_VERSION = 9
ROS_DISTRO = "jazzy"


@dataclass
class TopicInfo:
    """One recorded topic: name, ``pkg/msg/Type``, offered QoS, RIHS01 hash, count."""

    name: str
    type: str
    offered_qos_profiles: list[QosProfile] = field(default_factory=list)
    type_description_hash: str = ""
    serialization_format: str = "cdr"
    message_count: int = 0


@dataclass
class BagMetadata:
    """The information a rosbag2 bag directory's metadata.yaml carries (times in ns)."""

    relative_file_paths: list[str]
    topics: list[TopicInfo]
    starting_time: int = 0
    duration: int = 0
    message_count: int = 0
    storage_identifier: str = "mcap"
    custom_data: dict[str, str] = field(default_factory=dict)
    ros_distro: str = ROS_DISTRO

    def to_dict(self) -> dict[str, Any]:
        topics = [{
            "topic_metadata": {
                "name": t.name,
                "type": t.type,
                "serialization_format": t.serialization_format,
                "offered_qos_profiles": [q.to_dict() for q in t.offered_qos_profiles],
                "type_description_hash": t.type_description_hash,
            },
            "message_count": t.message_count,
        } for t in self.topics]
        files = [{
            "path": path,
            "starting_time": {"nanoseconds_since_epoch": self.starting_time},
            "duration": {"nanoseconds": self.duration},
            "message_count": self.message_count,
        } for path in self.relative_file_paths]
        return {"rosbag2_bagfile_information": {
            "version": METADATA_VERSION,
            "storage_identifier": self.storage_identifier,
            "duration": {"nanoseconds": self.duration},
            "starting_time": {"nanoseconds_since_epoch": self.starting_time},
            "message_count": self.message_count,
            "topics_with_message_count": topics,
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": list(self.relative_file_paths),
            "files": files,
            "custom_data": dict(self.custom_data) or None,
            "ros_distro": self.ros_distro,
        }}

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.to_dict(), default_flow_style=False, sort_keys=False)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> BagMetadata:
        info = data["rosbag2_bagfile_information"]
        topics = []
        for entry in info.get("topics_with_message_count") or []:
            meta = entry["topic_metadata"]
            topics.append(TopicInfo(
                name=meta["name"], type=meta["type"],
                serialization_format=meta.get("serialization_format", "cdr"),
                offered_qos_profiles=parse_profiles(meta.get("offered_qos_profiles")),
                type_description_hash=meta.get("type_description_hash", "") or "",
                message_count=int(entry.get("message_count", 0))))
        return cls(
            relative_file_paths=list(info.get("relative_file_paths") or []),
            topics=topics,
            starting_time=int(info["starting_time"]["nanoseconds_since_epoch"]),
            duration=int(info["duration"]["nanoseconds"]),
            message_count=int(info.get("message_count", 0)),
            storage_identifier=info.get("storage_identifier", "mcap"),
            custom_data=dict(info.get("custom_data") or {}),
            ros_distro=info.get("ros_distro", ""))


def write_metadata(bag_dir: str | os.PathLike, metadata: BagMetadata) -> pathlib.Path:
    """Write ``metadata.yaml`` atomically (temp file + rename) and return its path."""
    path = pathlib.Path(bag_dir) / METADATA_FILE
    tmp = path.with_suffix(".yaml.tmp")
    tmp.write_text(metadata.to_yaml())
    os.replace(tmp, path)
    return path


def read_metadata(bag_dir: str | os.PathLike) -> BagMetadata:
    """Parse ``metadata.yaml`` of a bag directory.

    Raises:
        BagReadError: if the file is missing or malformed.
    """
    path = pathlib.Path(bag_dir) / METADATA_FILE
    if not path.is_file():
        raise BagReadError(f"{path} missing (a killed recording? repair it with "
                           f"`recorder --repair {bag_dir}`)")
    try:
        return BagMetadata.from_dict(yaml.safe_load(path.read_text()))
    except (yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
        raise BagReadError(f"{path}: malformed rosbag2 metadata: {exc}") from exc
