"""ros2msg schema text and RIHS01 type hashes of ROS 2 message types, from installed files.

A message type ``pkg/msg/Type`` is defined by ``share/pkg/msg/Type.msg`` under one of the
prefixes of ``AMENT_PREFIX_PATH`` (the venv here, ``/opt/ros/jazzy`` on a full install).
The schema rosbag2 writes into MCAP (encoding ``ros2msg``) is the type's own ``.msg`` text
followed, for every type it depends on (transitively, each once), by a line of 80 ``=``,
a line ``MSG: pkg/Type`` and that type's ``.msg`` text. The type hash is the one the
interface generator stored in ``share/pkg/msg/Type.json`` under ``type_hashes``.
"""

from __future__ import annotations

import functools
import json
import os
import pathlib
import re

from nao_locomotion.bag.errors import MessageDefinitionError

SEPARATOR = "=" * 80
PRIMITIVE_TYPES = frozenset((
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
))
_ARRAY_OR_BOUND = re.compile(r"(\[[^\]]*\])$|(<=\d+)$")
_CONSTANT = re.compile(r"^\w+\s*=")


def split_type_name(type_name: str) -> tuple[str, str]:
    """``"pkg/msg/Type"`` or ``"pkg/Type"`` -> ``("pkg", "Type")``."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise MessageDefinitionError(f"not a message type name: {type_name!r}")


def full_type_name(type_name: str) -> str:
    """Canonical ``pkg/msg/Type`` form."""
    package, name = split_type_name(type_name)
    return f"{package}/msg/{name}"


def prefixes() -> list[pathlib.Path]:
    """The install prefixes searched for interface files, in AMENT_PREFIX_PATH order."""
    value = os.environ.get("AMENT_PREFIX_PATH", "")
    return [pathlib.Path(p) for p in value.split(os.pathsep) if p]


def interface_file(type_name: str, suffix: str) -> pathlib.Path:
    """Path of ``share/<pkg>/msg/<Type><suffix>`` in the first prefix that has it."""
    package, name = split_type_name(type_name)
    for prefix in prefixes():
        path = prefix / "share" / package / "msg" / f"{name}{suffix}"
        if path.is_file():
            return path
    raise MessageDefinitionError(
        f"{package}/msg/{name}{suffix} not found under AMENT_PREFIX_PATH "
        f"({os.environ.get('AMENT_PREFIX_PATH', '') or 'unset'})")


def field_dependencies(msg_text: str, package: str) -> list[str]:
    """Non-primitive field types of a .msg text, as ``pkg/Type``, in order of appearance."""
    deps: list[str] = []
    for raw in msg_text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        field_type, _, rest = line.partition(" ")
        if _CONSTANT.match(rest.strip()):
            continue  # a constant: always of primitive type
        base = _ARRAY_OR_BOUND.sub("", _ARRAY_OR_BOUND.sub("", field_type))
        if base in PRIMITIVE_TYPES:
            continue
        if "/" in base:
            dep_package, dep_name = split_type_name(base)
        elif base == "Header":
            dep_package, dep_name = "std_msgs", "Header"
        else:
            dep_package, dep_name = package, base
        name = f"{dep_package}/{dep_name}"
        if name not in deps:
            deps.append(name)
    return deps


@functools.cache
def msg_text(type_name: str) -> str:
    """The ``.msg`` file text of a type."""
    return interface_file(type_name, ".msg").read_text()


@functools.cache
def ros2msg_schema(type_name: str) -> str:
    """Full ros2msg schema text of ``type_name`` with all dependencies (breadth first)."""
    package, _ = split_type_name(type_name)
    text = msg_text(type_name)
    sections = [text]
    seen = {"/".join(split_type_name(type_name))}
    queue = field_dependencies(text, package)
    while queue:
        dep = queue.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dep_text = msg_text(dep)
        sections.append(f"{SEPARATOR}\nMSG: {dep}\n{dep_text}")
        queue.extend(field_dependencies(dep_text, split_type_name(dep)[0]))
    return "\n".join(section.rstrip("\n") for section in sections) + "\n"


@functools.cache
def type_hash(type_name: str) -> str:
    """RIHS01 hash of ``type_name`` (``""`` if the interface files carry none)."""
    try:
        path = interface_file(type_name, ".json")
    except MessageDefinitionError:
        return ""
    wanted = full_type_name(type_name)
    for entry in json.loads(path.read_text()).get("type_hashes", []):
        if entry.get("type_name") == wanted:
            return str(entry["hash_string"])
    return ""
