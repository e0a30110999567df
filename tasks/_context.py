"""What a running task's leaves share: the world, the blackboard, phase timings and the outcome."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from behaviors import Blackboard
from robot import World

PHASES = ("perception", "planning", "motion", "grasp")


@dataclass
class TaskContext:
    """Handles a task's tree is built against, and the record it fills while running.

    `failure_reason` is a short machine-readable code (e.g. ``unreachable``) and
    `failure_detail` the sentence an operator reads; leaves set both through `fail()`.
    """

    world: World
    blackboard: Blackboard = field(default_factory=Blackboard)
    timings: dict[str, dict[str, float]] = field(
        default_factory=lambda: {p: {"sim_s": 0.0, "wall_s": 0.0} for p in PHASES}
    )
    result: dict[str, Any] = field(default_factory=dict)
    failure_reason: str | None = None
    failure_detail: str | None = None

    def add_time(self, phase: str, sim_s: float, wall_s: float) -> None:
        if phase not in self.timings:
            raise KeyError(f"unknown phase {phase!r}; known: {', '.join(PHASES)}")
        self.timings[phase]["sim_s"] += sim_s
        self.timings[phase]["wall_s"] += wall_s

    @contextmanager
    def phase(self, name: str) -> Iterator[None]:
        """Charge the enclosed simulated and wall time to a phase (works across yields)."""
        sim0, wall0 = self.world.now(), time.perf_counter()
        try:
            yield
        finally:
            self.add_time(name, self.world.now() - sim0, time.perf_counter() - wall0)

    def fail(self, reason: str, detail: str) -> bool:
        """Record why the task failed and return False, so a leaf can `return ctx.fail(...)`."""
        self.failure_reason, self.failure_detail = reason, detail
        return False

    def succeed(self, **result: Any) -> bool:
        self.result.update(result)
        return True
