"""Navigation leaves shared by `dock_pallet`, `navigate_to` flows and `pick_and_palletize`: a
docking generator stepped once per tick, route planning onto the blackboard, the fork lift, and
the hold through the safety layer's protective stops (APPLE II-B)."""

from __future__ import annotations

from collections.abc import Callable, Generator

import numpy as np
from numpy.typing import NDArray

from behaviors import Behavior
from robot.navigation import DockOutcome, NavigationError, Navigator, NoPathError
from robot.safety import SafetyPause

from .._context import TaskContext


def safety_hold(ctx: TaskContext, pause: SafetyPause, name: str) -> bool | None:
    """None: drive on. True: hold this tick (a protective stop). False: the stop outlasted its
    timeout, the task failed with `safety_stop`."""
    held = pause.check()
    if held == "go":
        ctx.result["safety_holds"] = pause.holds
        return None
    if held == "timeout":
        status = ctx.world.safety_status()
        why = "; ".join(status.reasons) if status is not None else ""
        ctx.fail(
            "safety_stop",
            f"{name}: held in a protective stop for {pause.stopped_for_s:.0f} s ({why})",
        )
        return False
    return True


def nav_step_skill(
    ctx: TaskContext,
    name: str,
    phase: str,
    make: Callable[[], Generator[None, None, DockOutcome | None]],
    nav: Navigator,
) -> Behavior:
    """A leaf stepping one of robot.navigation's docking generators (approach, insert_forks,
    lift) once per tick; its outcome's reason fails the leaf, the e-stop stops it, and a
    protective stop of the safety layer holds it (localising) until the fields clear."""

    def run() -> Generator[None, None, bool]:
        with ctx.phase(phase):
            gen = make()
            pause = SafetyPause(ctx.world, nav)
            try:
                while True:
                    if ctx.world.estopped:
                        return ctx.fail("estop", f"{name}: the e-stop is latched")
                    held = safety_hold(ctx, pause, name)
                    if held is not None:
                        if not held:
                            return False
                        nav.localise()
                        yield
                        continue
                    next(gen)
                    yield
            except StopIteration as stop:
                out: DockOutcome | None = stop.value
        if out is not None and not out.ok:
            return ctx.fail(out.reason, f"{name}: {out.detail}")
        return True

    return Behavior(run, name=name)


def plan_route_skill(
    ctx: TaskContext, nav: Navigator, goal: Callable[[], NDArray[np.float64]], name: str
) -> Behavior:
    """Plan to `goal()` (x, y, yaw) and leave the reference on the blackboard for the drive
    (reasons ``no_path``, ``invalid_target``)."""

    def run() -> bool:
        with ctx.phase("planning"):
            g = goal()
            try:
                nav.check_goal(g)
                ctx.blackboard["reference"] = nav.plan(g)
            except NoPathError as exc:
                return ctx.fail("no_path", f"{name}: {exc}")
            except NavigationError as exc:
                return ctx.fail("invalid_target", f"{name}: {exc}")
        return True

    return Behavior(run, name=name)


def fork_lift_skill(ctx: TaskContext, nav: Navigator, height_m: float, wait_s: float) -> Behavior:
    """Move the forks to `height_m` and wait for them (localising meanwhile)."""

    def run() -> Generator[None, None, bool]:
        with ctx.phase("motion"):
            nav.set_lift(height_m)
            t_end = ctx.world.now() + wait_s
            while ctx.world.now() < t_end:
                if ctx.world.estopped:
                    return ctx.fail("estop", "forks: the e-stop is latched")
                nav.localise()
                yield
        return True

    return Behavior(run, name=f"forks_to_{height_m * 100:.0f}cm")
