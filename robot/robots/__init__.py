"""The robots bartop simulates, as values (`RobotSpec`), by name."""

from __future__ import annotations

from .._spec import RobotSpec, by_name
from .apple import APPLE
from .arms import ARMS

ROBOTS: dict[str, RobotSpec] = {r.name: r for r in (ARMS, APPLE)}


def robot_spec(robot: str | RobotSpec) -> RobotSpec:
    """A robot by name (or the value itself), or an UnknownNameError listing the robots."""
    return by_name("robot", robot, ROBOTS, RobotSpec)


__all__ = ["APPLE", "ARMS", "ROBOTS", "RobotSpec", "robot_spec"]
