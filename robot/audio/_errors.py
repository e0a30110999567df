"""The audio error: bad input to synthesis or classification (short window, NaN block, model)."""

from __future__ import annotations

from .._errors import RobotError


class AudioError(RobotError):
    """Bad audio input; `reason` is a short code a behavior tree can report.

    Reasons: ``bad_input`` (wrong shape, dtype or non-finite values), ``short_window`` (fewer
    samples than the FFT length), ``bad_model`` (a model file of another version or format),
    ``not_enough_audio`` (the stream holds less than the requested window yet).
    """

    def __init__(self, reason: str, message: str) -> None:
        self.reason = reason
        super().__init__(message)
