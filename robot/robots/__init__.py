"""The robots bartop simulates, as values (`RobotSpec`), by name."""

from __future__ import annotations

from .._errors import UnknownNameError
from .._spec import RobotSpec
from .arms import ARMS

ROBOTS: dict[str, RobotSpec] = {r.name: r for r in (ARMS,)}


def robot_spec(robot: str | RobotSpec) -> RobotSpec:
    """A robot by name (or the value itself), or an UnknownNameError listing the robots."""
    if isinstance(robot, RobotSpec):
        return robot
    if not isinstance(robot, str) or robot not in ROBOTS:
        raise UnknownNameError("robot", robot, ROBOTS)
    return ROBOTS[robot]


__all__ = ["ARMS", "ROBOTS", "RobotSpec", "robot_spec"]
