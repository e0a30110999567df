"""The grasping package's one exception family (a RobotError, so callers catch one base)."""

from __future__ import annotations

from .._errors import RobotError


class GraspingError(RobotError):
    """Bad input to the reactive controller: a degenerate envelope, a NaN target, bad rows."""
