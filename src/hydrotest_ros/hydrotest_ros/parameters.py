"""Declare ROS parameters once, with description, unit, range and read-only flag."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node


@dataclass(frozen=True)
class Param:
    """One ROS parameter: name, default, description (with unit and paper symbol), bounds."""

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    read_only: bool = True

    def descriptor(self) -> ParameterDescriptor:
        """The rcl descriptor; numeric bounds become a range the parameter server enforces."""
        desc = ParameterDescriptor(description=self.description, read_only=self.read_only)
        if self.low is not None and self.high is not None:
            if isinstance(self.default, bool):
                pass
            elif isinstance(self.default, int):
                desc.integer_range = [IntegerRange(from_value=int(self.low),
                                                   to_value=int(self.high), step=0)]
            elif isinstance(self.default, float):
                desc.floating_point_range = [FloatingPointRange(
                    from_value=float(self.low), to_value=float(self.high), step=0.0)]
        return desc


def declare(node: Node, params: tuple[Param, ...]) -> dict[str, Any]:
    """Declare every parameter on `node` and return their values by name."""
    return {p.name: node.declare_parameter(p.name, p.default, p.descriptor()).value
            for p in params}
