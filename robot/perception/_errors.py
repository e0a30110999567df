"""The perception error: bad input to the pipeline (unknown object, empty depth, no table)."""

from __future__ import annotations

from .._errors import RobotError


class PerceptionError(RobotError):
    """Bad perception input; `reason` is a short code a behavior tree can report.

    Reasons: ``unknown_object``, ``no_depth`` (empty or all-NaN depth), ``no_table``
    (no table plane in view), ``bad_input`` (wrong shapes or non-finite values).
    """

    def __init__(self, reason: str, message: str) -> None:
        self.reason = reason
        super().__init__(message)
