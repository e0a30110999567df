"""Shared pytest fixtures."""

from __future__ import annotations

import time
from collections.abc import Callable

import pytest

WaitUntil = Callable[..., None]


def _wait_until(
    cond: Callable[[], bool], timeout_s: float = 20.0, poll_s: float = 0.02, what: str = "condition"
) -> None:
    """Poll a condition until it holds or the deadline passes (then fail, naming it)."""
    deadline = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout_s} s waiting for {what}")
        time.sleep(poll_s)


@pytest.fixture
def wait_until() -> WaitUntil:
    return _wait_until
