"""Errors of the planning package: bad planner input raises a PlanningError (a RobotError)."""

from __future__ import annotations

from .._errors import RobotError


class PlanningError(RobotError):
    """Bad input to a planner or controller (shapes, NaNs, unknown names, bad parameters)."""
