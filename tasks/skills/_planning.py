"""Leaf skills on the planning hierarchy and operational-space control: plan, execute, servo, guard.

`plan_to` is a worker leaf (planning is compute-heavy) that leaves a PlanResult on the
blackboard; `execute` tracks it with computed torque; `servo_to` and `guarded_move` drive the
arm by resolved-rate control (eq. 5) every tick, through `controller_leaf`. Bad targets become
`ctx.fail(reason, detail)`; anything else raised is a bug, recorded as the task's error.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from behaviors import Behavior
from robot import JointTrajectory, RobotError, RobotState
from robot.manipulation import Command
from robot.planning import (
    AxisConstraint,
    GuardedMove,
    Planner,
    PlanResult,
    PoseServo,
    ResolvedRate,
    SeedRanking,
    arm_chain,
)

from .._context import TaskContext
from .._errors import TargetError
from ._controller import controller_leaf
from ._motion import follow_trajectory

SERVO_TIMEOUT_S = 10.0

Target = np.ndarray | Callable[[], np.ndarray]


def plan_to(
    ctx: TaskContext,
    goal: Target,
    key: str = "plan",
    *,
    ignore: Iterable[str] = (),
    constraint: AxisConstraint | None = None,
    ranking_path: str | Path | None = None,
    name: str = "plan_to",
) -> Behavior:
    """Plan from where the arm is to a tool pose (4×4) or an arm configuration (7,)."""
    ignore = tuple(ignore)

    def run() -> bool:
        world = ctx.world
        with ctx.phase("planning"):
            try:
                target = np.asarray(goal() if callable(goal) else goal, dtype=float)
                planner = Planner.from_world(
                    world,
                    ignore=ignore,
                    seed_ranking=SeedRanking(ranking_path),
                    rng=world.seed,
                )
                q0 = np.clip(world.state().q_arm_rad, planner.scene.q_lower, planner.scene.q_upper)
                res = planner.plan(q0, target, constraint)
            except RobotError as exc:
                return ctx.fail("invalid_target", f"{name}: {exc}")
        if res.reason == "zero_length":  # already there: an empty motion, not a failure
            res = PlanResult(True, "none", q0[None], res.time_ms, "zero_length", res.detail)
        ctx.blackboard[key] = res
        ctx.result["plan"] = {
            "layer": res.layer,
            "time_ms": {k: round(v, 3) for k, v in res.time_ms.items()},
            "attempts": [list(a) for a in res.attempts],
        }
        if res.success:
            return True
        if res.reason == "unreachable":
            return ctx.fail("unreachable", f"no IK solution: {res.detail}")
        return ctx.fail(res.reason, res.detail)

    return Behavior(run, name=name, worker=True)


def execute(ctx: TaskContext, plan: str | Target = "plan", name: str = "execute") -> Behavior:
    """Track a planned path (a blackboard key holding a PlanResult, or waypoints) and settle."""

    def waypoints() -> np.ndarray:
        if isinstance(plan, str) and plan not in ctx.blackboard:
            raise TargetError(f"no plan {plan!r} on the blackboard")
        src = ctx.blackboard[plan] if isinstance(plan, str) else plan
        if callable(src):
            src = src()
        path = src.path if isinstance(src, PlanResult) else src
        if path is None:
            raise TargetError("the plan has no path")
        return np.atleast_2d(np.asarray(path, dtype=float))

    def start(path: np.ndarray) -> JointTrajectory:
        world = ctx.world
        q = np.clip(world.state().q_arm_rad, world.limits.q_lower[:7], world.limits.q_upper[:7])
        # From where the arm is now along the rest of the path (after a pause, the nearest
        # waypoint onward).
        i = int(np.argmin(np.linalg.norm(path - q, axis=1)))
        pts = np.vstack([q, path[i + 1 :]]) if i + 1 < len(path) else np.vstack([q, path[-1]])
        traj = JointTrajectory(pts, world.limits.v_max[:7], world.limits.a_max[:7])
        world.execute_trajectory(traj)
        return traj

    def prepare() -> tuple[np.ndarray, Callable[[], JointTrajectory]]:
        path = waypoints()
        return path[-1], lambda: start(path)

    return follow_trajectory(ctx, name, prepare)


@dataclass
class _Servo:
    """A resolved-rate controller (PoseServo, GuardedMove) as a `LeafController`."""

    ctl: PoseServo | GuardedMove
    failed: str | None = None
    detail: str = ""

    def step(self, state: RobotState) -> Command:
        return Command(self.ctl.step(state))

    @property
    def done(self) -> bool:
        c = self.ctl
        return bool(c.stopped if isinstance(c, GuardedMove) else c.done)


def servo_to(
    ctx: TaskContext,
    T_world_goal: Target,
    name: str = "servo_to",
    timeout_s: float = SERVO_TIMEOUT_S,
) -> Behavior:
    """Servo the tool straight to a pose: xd = −K (x − x_d), resolved by eq. 5."""

    def make() -> _Servo:
        T = np.asarray(T_world_goal() if callable(T_world_goal) else T_world_goal, dtype=float)
        return _Servo(PoseServo(ResolvedRate(arm_chain(ctx.world)), T))

    return controller_leaf(ctx, name, make, timeout_s)


def guarded_move(
    ctx: TaskContext,
    direction: np.ndarray,
    max_force_N: float,
    *,
    speed_m_s: float = 0.02,
    max_distance_m: float = 0.3,
    name: str = "guarded_move",
) -> Behavior:
    """Move the tool along a world direction until the F/T force changes by max_force_N."""

    def make() -> _Servo:
        return _Servo(
            GuardedMove(
                ResolvedRate(arm_chain(ctx.world)),
                np.asarray(direction, dtype=float),
                max_force_N,
                speed_m_s=speed_m_s,
                max_distance_m=max_distance_m,
            )
        )

    def stopped(servo: _Servo) -> bool:
        ctl = servo.ctl
        assert isinstance(ctl, GuardedMove)
        ctx.result["guarded_move"] = {
            "contact": ctl.contact,
            "travelled_m": ctl.travelled_m,
            "force_change_N": ctl.force_change_N,
        }
        if not ctl.contact:
            return ctx.fail("no_contact", f"{name}: moved {ctl.travelled_m:.3f} m without contact")
        return True

    timeout = max_distance_m / max(speed_m_s, 1e-6) * 1.5 + 2.0 if speed_m_s > 0 else 1.0
    return controller_leaf(ctx, name, make, timeout, on_done=stopped)
