"""QoS profiles as rosbag2 stores them (metadata version 9), without ROS.

rosbag2 (Jazzy) records each topic's *offered* profiles, one per publisher, as a YAML
sequence of mappings; policies are lower-case names ("reliable", "transient_local", ...)
and durations are ``{sec, nsec}``. The same YAML, dumped to a string, is the MCAP
channel's ``offered_qos_profiles`` metadata; ``metadata.yaml`` holds it as a sequence.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import yaml

#: rmw's infinite duration (RMW_DURATION_INFINITE) as rosbag2 writes it.
INFINITE = {"sec": 9223372036, "nsec": 854775807}

HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
LIVELINESS = ("system_default", "automatic", "manual_by_node", "manual_by_topic", "unknown",
              "best_available")


def _duration() -> dict[str, int]:
    return dict(INFINITE)


@dataclass
class QosProfile:
    """One offered QoS profile; policy names as in rmw's ``*_to_str`` (lower case)."""

    history: str = "unknown"
    depth: int = 0
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline: dict[str, int] = field(default_factory=_duration)
    lifespan: dict[str, int] = field(default_factory=_duration)
    liveliness: str = "automatic"
    liveliness_lease_duration: dict[str, int] = field(default_factory=_duration)
    avoid_ros_namespace_conventions: bool = False

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> QosProfile:
        """Parse a v9 (names) or pre-v9 (integer enums) mapping."""
        def policy(key: str, names: tuple[str, ...], default: str) -> str:
            value = data.get(key, default)
            if isinstance(value, int) and not isinstance(value, bool):
                return names[value] if 0 <= value < len(names) else "unknown"
            return str(value).lower()

        def duration(key: str) -> dict[str, int]:
            value = data.get(key) or INFINITE
            return {"sec": int(value.get("sec", 0)), "nsec": int(value.get("nsec", 0))}

        return cls(
            history=policy("history", HISTORY, "unknown"),
            depth=int(data.get("depth", 0)),
            reliability=policy("reliability", RELIABILITY, "reliable"),
            durability=policy("durability", DURABILITY, "volatile"),
            deadline=duration("deadline"),
            lifespan=duration("lifespan"),
            liveliness=policy("liveliness", LIVELINESS, "automatic"),
            liveliness_lease_duration=duration("liveliness_lease_duration"),
            avoid_ros_namespace_conventions=bool(
                data.get("avoid_ros_namespace_conventions", False)),
        )


def dump_profiles(profiles: list[QosProfile]) -> str:
    """The YAML string of an MCAP channel's ``offered_qos_profiles`` metadata."""
    if not profiles:
        return ""
    return yaml.safe_dump([p.to_dict() for p in profiles], default_flow_style=False,
                          sort_keys=False)


def parse_profiles(value: str | list | None) -> list[QosProfile]:
    """Profiles from a channel metadata string or a metadata.yaml sequence."""
    if not value:
        return []
    items = yaml.safe_load(value) if isinstance(value, str) else value
    return [QosProfile.from_dict(item) for item in items or []]


def playback_profile(profiles: list[QosProfile]) -> QosProfile:
    """The profile a player offers: reliable/transient local only if every recorded
    publisher offered it (what subscribers of the original run could rely on)."""
    result = QosProfile(history="keep_last", depth=10)
    if profiles:
        if any(p.reliability == "best_effort" for p in profiles):
            result.reliability = "best_effort"
        if all(p.durability == "transient_local" for p in profiles):
            result.durability = "transient_local"
    return result
