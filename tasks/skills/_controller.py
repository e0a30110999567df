"""`controller_leaf`: the one leaf loop for every controller that commands the robot each tick.

A controller follows the `LeafController` protocol: `step(state)` returns the tick's `Command`
(arm joint velocities — None holds the current reference —, finger targets, an optional servo
compliance), and its
`done` / `failed` flags end the leaf. Per tick, in this order: e-stop check, step, finger
targets, failed, done, the caller's `watch`, the deadline, then the arm command. The leaf
commands the robot only through World methods, and never leaves a velocity reference running.

Deadlines run on arm time (`ArmDeadline`): while the safety layer slows the arm for a person
nearby (APPLE II-B, joint speeds x0.3), a motion takes longer by that factor, so its deadline
stretches by it too, up to `MAX_STRETCH`: a leaf that is stuck still times out.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Protocol, TypeVar

from behaviors import Behavior
from robot import RobotError, RobotState
from robot.manipulation import Command

from .._context import TaskContext
from .._errors import TargetError

# A deadline stretches at most this much (the safety layer's arm scale is 0.3 by default: a
# motion at x0.3 needs 3.3 times as long); below 1 / MAX_STRETCH, time counts at that rate.
MAX_STRETCH = 4.0


class ArmDeadline:
    """`timeout_s` of arm time: simulated time weighted by the safety layer's joint speed
    scale (1 without a person near, or on a robot without the layer), never below
    1 / MAX_STRETCH. `expired()` once per tick advances it."""

    def __init__(self, world: object, timeout_s: float) -> None:
        self.world = world
        self.reset(timeout_s)

    def reset(self, timeout_s: float) -> None:
        self.timeout_s = float(timeout_s)
        self.elapsed_s = 0.0  # arm time
        self._t_s = float(self.world.now())  # type: ignore[attr-defined]
        self._t0_s = self._t_s

    def scale(self) -> float:
        status = self.world.safety_status()  # type: ignore[attr-defined]
        s = 1.0 if status is None else float(status.arm.joint_speed_scale)
        return min(max(s, 1.0 / MAX_STRETCH), 1.0)

    def expired(self) -> bool:
        now = float(self.world.now())  # type: ignore[attr-defined]
        self.elapsed_s += max(now - self._t_s, 0.0) * self.scale()
        self._t_s = now
        return self.elapsed_s > self.timeout_s

    @property
    def sim_elapsed_s(self) -> float:
        return self._t_s - self._t0_s

    def describe(self) -> str:
        """'N s' or, when the safety layer stretched it, 'N s of arm time (M s simulated)'."""
        if self.sim_elapsed_s <= self.timeout_s + 0.05:
            return f"{self.timeout_s:g} s"
        return (
            f"{self.timeout_s:g} s of arm time ({self.sim_elapsed_s:.1f} s simulated, the "
            f"safety layer slowing the arm)"
        )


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
    `timeout_s` of arm time (`ArmDeadline`) passes. A controller with a `status()` method
    describes itself in the timeout message; one with `resume()` is told when a paused job
    resumes."""
    current: list[C] = []

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            ctl = make()
        except (RobotError, TargetError) as exc:
            world.hold()
            return ctx.fail(make_failure, f"{name}: {exc}")
        current[:] = [ctl]
        deadline = ArmDeadline(world, timeout_s)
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
                    if deadline.expired():
                        world.hold()
                        status = getattr(ctl, "status", None)
                        extra = f" ({status()})" if status is not None else ""
                        return ctx.fail(
                            "timeout", f"{name}: did not finish in {deadline.describe()}{extra}"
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
