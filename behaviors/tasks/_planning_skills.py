"""Leaf skills on the planning hierarchy and operational-space control: plan, execute, servo, guard.

`plan_to` is a worker leaf (planning is compute-heavy) that leaves a PlanResult on the
blackboard; `execute` tracks it with computed torque; `servo_to` and `guarded_move` drive the
arm by resolved-rate control (eq. 5) every tick. Every failure becomes `ctx.fail(reason,
detail)`; nothing raises out of the tree.
"""

from __future__ import annotations

from collections.abc import Callable, Generator, Iterable
from pathlib import Path

import numpy as np

from behaviors import Behavior
from robot import JointTrajectory, RobotError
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

from ._context import TaskContext

SETTLE_TOL_RAD = np.deg2rad(0.5)
SETTLE_SPEED_RAD_S = 0.05
MOTION_MARGIN_S = 3.0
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
            except (RobotError, KeyError, TypeError, ValueError) as exc:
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
    flags = {"resume": False}

    def waypoints() -> np.ndarray:
        src = ctx.blackboard[plan] if isinstance(plan, str) else plan
        if callable(src):
            src = src()
        path = src.path if isinstance(src, PlanResult) else src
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

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            path = waypoints()
            traj = start(path)
        except (KeyError, RobotError, ValueError, AttributeError) as exc:
            return ctx.fail("invalid_target", f"{name}: {exc}")
        goal = path[-1]
        deadline = world.now() + traj.duration_s + MOTION_MARGIN_S
        with ctx.phase("motion"):
            while True:
                if world.estopped:
                    return ctx.fail("estop", f"{name}: the e-stop is latched")
                if flags["resume"]:
                    flags["resume"] = False
                    traj = start(path)
                    deadline = world.now() + traj.duration_s + MOTION_MARGIN_S
                s = world.state()
                if world.trajectory_done() and _settled(s.q_arm_rad, s.dq_arm_rad_s, goal):
                    return True
                if world.now() > deadline:
                    err = np.rad2deg(np.abs(s.q_arm_rad - goal).max())
                    return ctx.fail("timeout", f"{name}: arm did not settle ({err:.2f} deg off)")
                yield

    def on_pause() -> None:
        ctx.world.hold()

    def on_resume() -> None:
        flags["resume"] = True

    return Behavior(run, name=name, on_pause=on_pause, on_resume=on_resume)


def _settled(q: np.ndarray, dq: np.ndarray, goal: np.ndarray) -> bool:
    return bool(np.abs(q - goal).max() < SETTLE_TOL_RAD and np.abs(dq).max() < SETTLE_SPEED_RAD_S)


def _velocity_loop(
    ctx: TaskContext,
    name: str,
    controller: Callable[[], PoseServo | GuardedMove],
    finished: Callable[[PoseServo | GuardedMove], bool],
    timeout_s: float,
) -> Behavior:
    """Call a resolved-rate controller every tick and send its joint velocities to the arm."""

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            ctl = controller()
        except RobotError as exc:
            return ctx.fail("invalid_target", f"{name}: {exc}")
        deadline = world.now() + timeout_s
        with ctx.phase("motion"):
            try:
                while True:
                    if world.estopped:
                        return ctx.fail("estop", f"{name}: the e-stop is latched")
                    s = world.state()
                    qd = ctl.step(s)
                    if finished(ctl):
                        world.hold()
                        return _outcome(ctx, name, ctl)
                    if world.now() > deadline:
                        world.hold()
                        return ctx.fail("timeout", f"{name}: did not finish in {timeout_s} s")
                    with world.lock:
                        world.controller.set_arm_velocity(qd, s.q_arm_rad)
                    yield
            finally:
                if not world.estopped and world.controller.mode.value == "velocity":
                    world.hold()  # halted or failed mid-motion: stop where we are

    return Behavior(run, name=name, on_pause=lambda: ctx.world.hold())


def _outcome(ctx: TaskContext, name: str, ctl: PoseServo | GuardedMove) -> bool:
    if isinstance(ctl, GuardedMove):
        ctx.result["guarded_move"] = {
            "contact": ctl.contact,
            "travelled_m": ctl.travelled_m,
            "force_change_N": ctl.force_change_N,
        }
        if not ctl.contact:
            return ctx.fail("no_contact", f"{name}: moved {ctl.travelled_m:.3f} m without contact")
    return True


def servo_to(
    ctx: TaskContext,
    T_world_goal: Target,
    name: str = "servo_to",
    timeout_s: float = SERVO_TIMEOUT_S,
) -> Behavior:
    """Servo the tool straight to a pose: xd = −K (x − x_d), resolved by eq. 5."""

    def make() -> PoseServo:
        T = np.asarray(T_world_goal() if callable(T_world_goal) else T_world_goal, dtype=float)
        return PoseServo(ResolvedRate(arm_chain(ctx.world)), T)

    return _velocity_loop(ctx, name, make, lambda c: bool(c.done), timeout_s)  # type: ignore[union-attr]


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

    def make() -> GuardedMove:
        return GuardedMove(
            ResolvedRate(arm_chain(ctx.world)),
            np.asarray(direction, dtype=float),
            max_force_N,
            speed_m_s=speed_m_s,
            max_distance_m=max_distance_m,
        )

    timeout = max_distance_m / max(speed_m_s, 1e-6) * 1.5 + 2.0 if speed_m_s > 0 else 1.0
    return _velocity_loop(ctx, name, make, lambda c: bool(c.stopped), timeout)  # type: ignore[union-attr]
