"""Leaf skill `reach_envelope`: the reactive stack-of-tasks controller drives the palm into a
grasp envelope (APPLE III-B), with no planning step.

Each tick (50 Hz of simulated time) it solves the hierarchy at the measured joint state and
sends the joint-velocity reference to the arm's impedance servo; between ticks the servo keeps
integrating that reference. It succeeds once the palm has stayed inside the envelope and the
arm has slowed, then holds; it fails with `infeasible` (bad or unreachable envelope, solver
failure: the arm holds) or `timeout`.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Literal, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from behaviors import Announce, Behavior, Node
from robot import BENCH_OBJECTS, BenchObject, RobotError
from robot.grasping import Envelope, ReactiveConfig, ReactiveController, object_envelope

from ._catalog import CATALOG, Task
from ._context import TaskContext

BENCH_OBJECTS_T = BenchObject

REACH_TIMEOUT_S = 8.0
DWELL_TICKS = 3  # consecutive ticks inside the envelope
SETTLED_RAD_S = 0.25  # joint speed below which the arm counts as settled
STUCK_RAD_S = 2e-3  # commanded speed below which an outside palm is not getting anywhere
STUCK_S = 0.6

EnvelopeSource = Envelope | Callable[[], Envelope]


def reach_envelope(
    ctx: TaskContext,
    envelope: EnvelopeSource,
    *,
    target: str | Callable[[], str | None] | None = None,
    config: ReactiveConfig | None = None,
    posture: Callable[[], np.ndarray] | None = None,
    joint_bounds: Callable[[], tuple[np.ndarray, np.ndarray]] | None = None,
    timeout_s: float = REACH_TIMEOUT_S,
    name: str = "reach_envelope",
) -> Behavior:
    """Reach a grasp envelope reactively. `envelope` may be a function giving one when the leaf
    starts (from perception on the blackboard); `target` names the object the hand may touch
    (or a function giving it when the leaf starts);
    `posture` gives the arm configuration the lowest level pulls toward (default: where the
    arm starts) — it picks the elbow branch the 7-DOF arm ends on; `joint_bounds` gives task
    bounds (lower, upper) inside the hardware limits for this reach."""
    state: dict[str, ReactiveController | None] = {"ctl": None}

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            env = envelope() if callable(envelope) else envelope
            lo, hi = joint_bounds() if joint_bounds is not None else (None, None)
            exempt = target() if callable(target) else target
            ctl = ReactiveController.for_world(
                world, env, target=exempt, config=config, q_lower_arm=lo, q_upper_arm=hi
            )
            if posture is not None:
                ctl.reset(q_ref_arm=posture())
        except RobotError as exc:
            world.hold()
            return ctx.fail("infeasible", f"{name}: {exc}")
        state["ctl"] = ctl
        ctx.blackboard["envelope_segments"] = env.wire().tolist()  # the console draws it
        deadline = world.now() + timeout_s
        inside, stuck_since = 0, None
        with ctx.phase("motion"):
            try:
                while True:
                    if world.estopped:
                        return ctx.fail("estop", f"{name}: the e-stop is latched")
                    s = world.state()
                    cmd = ctl.step(np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck]))
                    if not cmd.ok:
                        world.hold()
                        return ctx.fail("infeasible", f"{name}: {cmd.status}")
                    inside = inside + 1 if cmd.contained else 0
                    if inside >= DWELL_TICKS and np.abs(s.dq_arm_rad_s).max() < SETTLED_RAD_S:
                        world.hold()
                        ctx.result.update(
                            envelope=env.kind,
                            reach_s=timeout_s - (deadline - world.now()),
                            min_distance_mm=cmd.min_distance_m * 1e3,
                        )
                        return True
                    if not cmd.contained and np.abs(cmd.qd_arm).max() < STUCK_RAD_S:
                        stuck_since = world.now() if stuck_since is None else stuck_since
                        if world.now() - stuck_since > STUCK_S:
                            world.hold()
                            return ctx.fail(
                                "infeasible",
                                f"{name}: the arm cannot get closer to the {env.kind} envelope "
                                f"(violation {cmd.violation:.3f}, envelope slack "
                                f"{cmd.envelope_slack:.3f})",
                            )
                    else:
                        stuck_since = None
                    if world.now() > deadline:
                        world.hold()
                        return ctx.fail(
                            "timeout",
                            f"{name}: palm not in the {env.kind} envelope after {timeout_s:.1f} s "
                            f"(violation {cmd.violation:.3f})",
                        )
                    ctl.apply(world, cmd)
                    yield
            finally:
                # Halted mid-motion (or any exit): never leave a velocity reference running.
                if not world.estopped:
                    world.hold()

    def on_pause() -> None:
        ctx.world.hold()

    def on_resume() -> None:
        ctl = state["ctl"]
        if ctl is not None:
            ctl.reset()

    return Behavior(run, name=name, on_pause=on_pause, on_resume=on_resume)


def check_in_envelope_skill(
    ctx: TaskContext, envelope: EnvelopeSource, tol: float = 2e-3, name: str = "check_envelope"
) -> Behavior:
    """Ground-truth success check: the true tool pose lies in the envelope (within `tol`)."""

    def run() -> bool:
        env = envelope() if callable(envelope) else envelope
        v = env.violation(ctx.world.site_pose(env.frame))
        ctx.result["envelope_violation"] = float(v.max())
        if v.max() > tol:
            worst = env.terms[int(np.argmax(v))].name
            return ctx.fail("off_target", f"true palm pose violates {worst} by {v.max():.4f}")
        return True

    return Behavior(run, name=name)


class ReachEnvelopeParams(BaseModel):
    """Strict, like every task's params: no coercion, no unknown fields."""

    model_config = ConfigDict(strict=True, extra="forbid")
    object: BENCH_OBJECTS_T = Field(..., description="the object whose envelope to reach")
    kind: Literal["auto", "cylinder_side", "top", "box"] = Field(
        "auto", description="envelope shape (auto: from the object's dimensions)"
    )
    timeout_s: float = Field(REACH_TIMEOUT_S, gt=0.0, le=60.0, allow_inf_nan=False)


def _reach(p: ReachEnvelopeParams, ctx: TaskContext) -> Node:
    cache: dict[str, Envelope] = {}

    def env() -> Envelope:
        # Sized from the object where it is when the leaf starts, then fixed for the approach.
        if "env" not in cache:
            cache["env"] = object_envelope(ctx.world, p.object, p.kind)
        return cache["env"]

    return Announce(
        reach_envelope(ctx, env, target=p.object, timeout_s=p.timeout_s),
        "Caution, moving arm",
    ) & check_in_envelope_skill(ctx, env)


CATALOG.register(
    Task(
        "reach_envelope",
        "Reach grasp envelope",
        "Move the palm into the object's grasp envelope (APPLE Fig. 3) with the reactive "
        "stack-of-tasks controller: joint limits and collision distances first, the envelope "
        "second, posture last; no planning step.",
        ReachEnvelopeParams,
        _reach,
    )
)

assert set(get_args(BENCH_OBJECTS_T)) == set(BENCH_OBJECTS), "keep the object list in step"
