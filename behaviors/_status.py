"""Node statuses and the engine's exception: the vocabulary every module shares."""

from __future__ import annotations

import enum


class Status(enum.StrEnum):
    """What a node reported on its last tick (IDLE: not run yet, or halted).

    A str enum, so deltas and snapshots are JSON as they are (``"success"``); the engine compares
    members by identity, which is as cheap as comparing small ints.
    """

    IDLE = "idle"
    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"


IDLE, RUNNING, SUCCESS, FAILURE = Status.IDLE, Status.RUNNING, Status.SUCCESS, Status.FAILURE
STATUS_NAMES = {s: s.value for s in Status}


class BehaviorError(ValueError):
    """A request the engine refuses (bad argument, invalid retry/skip, unknown node id)."""


Delta = tuple[int, Status, float]  # (node id, new status, simulated time)
