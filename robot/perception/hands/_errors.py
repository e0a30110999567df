"""The hand tracker's error: bad input (unknown camera, wrong shapes), never a tracking miss."""

from __future__ import annotations

from ..._errors import RobotError


class HandTrackingError(RobotError):
    """Bad input to the hand tracker; `reason` is a short code (``bad_input``,
    ``unknown_camera``, ``no_gl``). A hand that is not seen is a result, not an error."""

    def __init__(self, reason: str, message: str) -> None:
        self.reason = reason
        super().__init__(message)
