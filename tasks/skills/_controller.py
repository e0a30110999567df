"""`controller_leaf`: the one leaf loop for every controller that commands the robot each tick.

A controller follows the `LeafController` protocol: `step(state)` returns the tick's `Command`
(arm joint velocities — None holds the current reference —, finger targets, an optional servo
compliance), and its
`done` / `failed` flags end the leaf. Per tick, in this order: e-stop check, step, finger
targets, failed, done, the caller's `watch`, the deadline, then the arm command. The leaf
commands the robot only through World methods, and never leaves a velocity reference running.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Protocol, TypeVar

from behaviors import Behavior
from robot import RobotError, RobotState
from robot.manipulation import Command

from .._context import TaskContext
from .._errors import TargetError


class LeafController(Protocol):
    """What `controller_leaf` steps: a failure sets `failed` (a reason) and `detail`."""

    @property
    def done(self) -> bool: ...

    @property
    def failed(self) -> str | None: ...

    @property
    def detail(self) -> str: ...

    def step(self, state: RobotState) -> Command: ...


C = TypeVar("C", bound=LeafController)


def controller_leaf(
    ctx: TaskContext,
    name: str,
    make: Callable[[], C],
    timeout_s: float,
    *,
    phase: str = "motion",
    on_done: Callable[[C], bool] | None = None,
    watch: Callable[[], str | None] | None = None,
    make_failure: str = "invalid_target",
) -> Behavior:
    """A generator leaf that builds a controller when it starts (`make`; a RobotError or
    TargetError there fails the leaf with reason `make_failure`) and steps it every tick until
    it is done (`on_done(controller)` decides success), fails, `watch` names a failure, or
    `timeout_s` passes. A controller with a `status()` method describes itself in the timeout
    message; one with `resume()` is told when a paused job resumes."""
    current: list[C] = []

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            ctl = make()
        except (RobotError, TargetError) as exc:
            world.hold()
            return ctx.fail(make_failure, f"{name}: {exc}")
        current[:] = [ctl]
        deadline = world.now() + timeout_s
        with ctx.phase(phase):
            try:
                while True:
                    if world.estopped:
                        return ctx.fail("estop", f"{name}: the e-stop is latched")
                    s = world.state()
                    cmd = ctl.step(s)
                    if cmd.hand is not None:
                        h = cmd.hand
                        world.set_hand(list(h.prox_rad), h.spread_rad, h.torque_scale)
                    if ctl.failed:
                        world.hold()
                        return ctx.fail(ctl.failed, f"{name}: {ctl.detail}")
                    if ctl.done:
                        world.hold()
                        return on_done(ctl) if on_done is not None else True
                    if watch is not None and (why := watch()) is not None:
                        world.hold()
                        return ctx.fail(why, f"{name}: {why}")
                    if world.now() > deadline:
                        world.hold()
                        status = getattr(ctl, "status", None)
                        extra = f" ({status()})" if status is not None else ""
                        return ctx.fail(
                            "timeout", f"{name}: did not finish in {timeout_s} s{extra}"
                        )
                    try:
                        if cmd.qd_arm is None:
                            world.hold_reference()
                        else:
                            world.set_arm_velocity(cmd.qd_arm, s.q_arm_rad, cmd.stiffness_scale)
                    except RobotError:
                        if not world.estopped:
                            raise
                        # Latched from another thread (the API) since the check above.
                        return ctx.fail("estop", f"{name}: the e-stop is latched")
                    yield
            finally:
                if not world.estopped and world.arm_mode == "velocity":
                    world.hold()  # halted or failed mid-motion: stop where we are

    def on_resume() -> None:
        resume = getattr(current[0], "resume", None) if current else None
        if resume is not None:
            resume()

    return Behavior(run, name=name, on_pause=lambda: ctx.world.hold(), on_resume=on_resume)
