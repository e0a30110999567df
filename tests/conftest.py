"""Shared pytest fixtures."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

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


def _run_tree(world: Any, tree: Any, ctx: Any, max_sim_s: float = 60.0) -> Any:
    """Tick a task tree against its world in lockstep (fast mode) until it finishes or
    `max_sim_s` of simulated time pass; returns the executor's result."""
    from behaviors import Executor

    with Executor(tree, clock=world, blackboard=ctx.blackboard) as ex:
        t0 = world.now()
        while not ex.done and world.now() - t0 < max_sim_s:
            if ex.waiting_on_workers:
                ex.wait_for_workers(0.05)
                continue
            world.run_for(0.02)
            ex.step(world.now())
        return ex.result


@pytest.fixture
def run_tree() -> Callable[..., Any]:
    return _run_tree
