"""Parameter schemas: one typed, documented, validated parameter set per node.

A schema is a tuple of :class:`Param`; each carries its default, unit, description and
admissible range. ``validate`` turns a mapping of overrides (from YAML or ROS) into a
complete, checked value dict, and raises :class:`ParameterError` with every problem
listed. The ROS side (``nao_ros_common.parameters``) declares the same schema as ROS
parameters with descriptors; the core never needs ROS to use it.
"""

from __future__ import annotations

import math
import pathlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import yaml


class ParameterError(ValueError):
    """One or more parameters are malformed or out of range."""


@dataclass(frozen=True)
class Param:
    """One parameter: name, default (its type is the parameter's type), unit, meaning.

    ``low``/``high`` bound numbers (inclusive) and the elements of number lists;
    ``choices`` restricts strings.
    """

    name: str
    default: Any
    unit: str
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None

    @property
    def kind(self) -> type:
        if isinstance(self.default, (list, tuple)):
            return list
        return type(self.default)

    def describe(self) -> str:
        text = self.description
        if self.unit:
            text += f" [{self.unit}]"
        return text

    def check(self, value: Any) -> Any:
        """Return ``value`` converted to this parameter's type, or raise ParameterError."""
        kind = self.kind
        if kind is bool:
            if not isinstance(value, bool):
                raise ParameterError(f"{self.name}: expected true/false, got {value!r}")
            return value
        if kind in (int, float):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"{self.name}: expected a number, got {value!r}")
            if kind is int and not float(value).is_integer():
                raise ParameterError(f"{self.name}: expected an integer, got {value!r}")
            value = kind(value)
            self._check_range(value)
            return value
        if kind is str:
            if not isinstance(value, str):
                raise ParameterError(f"{self.name}: expected a string, got {value!r}")
            if self.choices is not None and value not in self.choices:
                raise ParameterError(f"{self.name}: {value!r} is not one of {list(self.choices)}")
            return value
        if kind is list:
            if not isinstance(value, (list, tuple)):
                raise ParameterError(f"{self.name}: expected a list, got {value!r}")
            items = list(value)
            if self.default and isinstance(self.default[0], (int, float)):
                for item in items:
                    if isinstance(item, bool) or not isinstance(item, (int, float)):
                        raise ParameterError(f"{self.name}: expected numbers, got {item!r}")
                    self._check_range(float(item))
                items = [float(x) for x in items]
            return items
        raise ParameterError(f"{self.name}: unsupported parameter type {kind.__name__}")

    def _check_range(self, value: float) -> None:
        if not math.isfinite(value):
            raise ParameterError(f"{self.name}: {value!r} is not finite")
        if self.low is not None and value < self.low:
            raise ParameterError(f"{self.name}: {value!r} {self.unit} is below {self.low}")
        if self.high is not None and value > self.high:
            raise ParameterError(f"{self.name}: {value!r} {self.unit} is above {self.high}")


def validate(schema: Iterable[Param], overrides: Mapping[str, Any] | None = None,
             ignore: Iterable[str] = ("use_sim_time",)) -> dict[str, Any]:
    """Complete and check parameter values; unknown names are errors.

    Raises:
        ParameterError: listing every malformed, out-of-range or unknown parameter.
    """
    params = {p.name: p for p in schema}
    overrides = dict(overrides or {})
    errors = [f"{name}: unknown parameter" for name in overrides
              if name not in params and name not in ignore]
    values: dict[str, Any] = {}
    for name, p in params.items():
        try:
            values[name] = p.check(overrides.get(name, p.default))
        except ParameterError as exc:
            errors.append(str(exc))
    if errors:
        raise ParameterError("invalid parameters:\n  " + "\n  ".join(errors))
    return values


def load_yaml(path: str | pathlib.Path, node_name: str) -> dict[str, Any]:
    """The ``ros__parameters`` of ``node_name`` in a ROS 2 parameter file."""
    with open(path) as stream:
        content = yaml.safe_load(stream) or {}
    for key in (node_name, f"/{node_name}", "/**"):
        section = content.get(key)
        if isinstance(section, dict) and "ros__parameters" in section:
            return dict(section["ros__parameters"])
    raise ParameterError(f"{path}: no ros__parameters for node {node_name!r}")
