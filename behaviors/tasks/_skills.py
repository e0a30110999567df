"""Leaf skills bound to the robot: joint moves, Cartesian moves, neck look-at, hand, hold.

Each returns a generator `Behavior`: it commands the World, yields while the motion runs and
returns True when the robot got there. Pausing holds the arm; resuming restarts the motion
from wherever the arm is then.
"""

from __future__ import annotations

from collections.abc import Callable, Generator

import numpy as np

from behaviors import Behavior
from robot import (
    LimitError,
    RobotError,
    look_at,
    pose_error,
)

from ._context import TaskContext

SETTLE_TOL_RAD = np.deg2rad(0.5)
SETTLE_SPEED_RAD_S = 0.05
MOTION_MARGIN_S = 3.0  # time allowed beyond the trajectory's duration before it's a timeout
NECK_TIMEOUT_S = 4.0
NECK_TOL_RAD = np.deg2rad(1.0)
NECK_STILL_RAD_PER_TICK = 2e-4  # 0.01 rad/s at the 50 Hz tick


Goal = np.ndarray | Callable[[], np.ndarray]


def move_joints_skill(ctx: TaskContext, goal: Goal, name: str = "move_joints") -> Behavior:
    """Move the arm along a smooth joint trajectory to a goal and settle there.

    `goal` is a configuration or a function giving one when the leaf starts (e.g. read from
    the blackboard, where an IK or planning leaf left it).
    """
    flags = {"replan": False}

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        q_goal = np.asarray(goal() if callable(goal) else goal, dtype=float)
        try:
            traj = world.move_joints(q_goal)
        except (LimitError, RobotError) as exc:
            return ctx.fail("invalid_target", str(exc))
        deadline = world.now() + traj.duration_s + MOTION_MARGIN_S
        with ctx.phase("motion"):
            while True:
                if flags["replan"]:  # resumed after a pause: continue from where the arm is
                    flags["replan"] = False
                    traj = world.move_joints(q_goal)
                    deadline = world.now() + traj.duration_s + MOTION_MARGIN_S
                s = world.state()
                if world.trajectory_done() and _settled(s.q_arm_rad, s.dq_arm_rad_s, q_goal):
                    return True
                if world.now() > deadline:
                    err = np.rad2deg(np.abs(s.q_arm_rad - q_goal).max())
                    return ctx.fail("timeout", f"{name}: arm did not settle ({err:.2f} deg off)")
                yield

    def on_pause() -> None:
        ctx.world.hold()

    def on_resume() -> None:
        flags["replan"] = True

    return Behavior(run, name=name, on_pause=on_pause, on_resume=on_resume)


def _settled(q: np.ndarray, dq: np.ndarray, goal: np.ndarray) -> bool:
    return bool(np.abs(q - goal).max() < SETTLE_TOL_RAD and np.abs(dq).max() < SETTLE_SPEED_RAD_S)


def check_pose_skill(
    ctx: TaskContext,
    T_world_target: np.ndarray,
    tol_m: float,
    tol_rad: float,
    name: str = "check_pose",
) -> Behavior:
    """Ground-truth success check: the true tool pose is within tolerance of the target."""

    def run() -> bool:
        e = pose_error(ctx.world.true_ee_pose(), T_world_target)
        pos, rot = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
        ctx.result.update(pos_err_mm=pos * 1e3, rot_err_deg=float(np.rad2deg(rot)))
        if pos > tol_m or rot > tol_rad:
            return ctx.fail(
                "off_target",
                f"tool is {pos * 1e3:.1f} mm / {np.rad2deg(rot):.2f} deg from the target",
            )
        return True

    return Behavior(run, name=name)


def look_at_skill(
    ctx: TaskContext, point_world_m: np.ndarray, camera: str = "tof", name: str = "look_at"
) -> Behavior:
    """Pan and tilt the neck so `camera` centres a world point, and wait until it settles."""
    target = np.asarray(point_world_m, dtype=float)

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        with ctx.phase("planning"):
            s = world.state()
            q = np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck])
            try:
                res = look_at(world.robot, q, target, camera)
            except LimitError as exc:
                return ctx.fail("invalid_target", str(exc))
        if not res.success:
            return ctx.fail(
                "unreachable",
                f"the neck cannot centre that point in {camera} "
                f"({np.rad2deg(res.off_axis_rad):.1f} deg off axis at its limits)",
            )
        world.set_neck(res.q_neck)
        deadline = world.now() + NECK_TIMEOUT_S
        last = world.state().q_neck
        with ctx.phase("motion"):
            while world.now() < deadline:
                s = world.state()
                # Settled: near the target and still. With encoder offsets (realistic preset)
                # the model-based gravity term is slightly off and the neck rests ~0.2° short,
                # so "exactly there" never comes; 1° is ~1.7 cm at a metre, centred enough.
                still = np.abs(s.q_neck - last).max() < NECK_STILL_RAD_PER_TICK
                if np.abs(s.q_neck - res.q_neck).max() < NECK_TOL_RAD and still:
                    ctx.result["q_neck"] = s.q_neck.tolist()
                    return True
                last = s.q_neck
                yield
        return ctx.fail("timeout", "the neck did not reach its target")

    return Behavior(run, name=name)


def hand_skill(
    ctx: TaskContext,
    prox_rad: float,
    spread_rad: float = 0.0,
    name: str = "set_hand",
    settle_s: float = 0.6,
) -> Behavior:
    """Command the fingers and give them `settle_s` of simulated time to get there."""

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            world.set_hand([prox_rad] * 3, spread_rad)
        except (LimitError, RobotError) as exc:
            return ctx.fail("invalid_target", str(exc))
        t_end = world.now() + settle_s
        while world.now() < t_end:
            yield
        return True

    return Behavior(run, name=name)
