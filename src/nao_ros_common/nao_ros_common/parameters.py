"""Declare a core parameter schema as ROS parameters, with descriptors and ranges."""

from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node

from nao_locomotion.parameters import Param, ParameterError, validate


def descriptor(param: Param) -> ParameterDescriptor:
    """A ROS descriptor: description with unit, numeric range, choices as constraints."""
    desc = ParameterDescriptor(name=param.name, description=param.describe(),
                               dynamic_typing=True, read_only=True)
    if param.kind is float and (param.low is not None or param.high is not None):
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(param.low if param.low is not None else -1e308),
            to_value=float(param.high if param.high is not None else 1e308), step=0.0)]
    elif param.kind is int and (param.low is not None or param.high is not None):
        desc.integer_range = [IntegerRange(
            from_value=int(param.low if param.low is not None else -(2**62)),
            to_value=int(param.high if param.high is not None else 2**62), step=0)]
    if param.choices is not None:
        desc.additional_constraints = "one of: " + ", ".join(param.choices)
    return desc


def declare_schema(node: Node, schema: tuple[Param, ...]) -> dict[str, Any]:
    """Declare every parameter of ``schema`` on ``node`` and return the validated values.

    Raises:
        ParameterError: with one line per malformed or out-of-range parameter.
    """
    overrides: dict[str, Any] = {}
    errors: list[str] = []
    for param in schema:
        try:
            value = node.declare_parameter(param.name, param.default, descriptor(param)).value
        except (InvalidParameterValueException, InvalidParameterTypeException,
                ParameterException) as exc:
            errors.append(f"{param.name}: {exc}")
            continue
        overrides[param.name] = list(value) if isinstance(value, (list, tuple)) else value
    if errors:
        raise ParameterError("invalid parameters:\n  " + "\n  ".join(errors))
    return validate(schema, overrides)
