"""Leaf skills on joint trajectories and the hand: move, settle, check the pose, set fingers.

`follow_trajectory` is the one settle loop: it starts a trajectory, yields until the arm is
there and still, and restarts from wherever the arm is after a pause (pausing holds the arm).
"""

from __future__ import annotations

from collections.abc import Callable, Generator

import numpy as np

from behaviors import Behavior
from robot import JointTrajectory, RobotError, pose_error

from .._context import TaskContext
from .._errors import TargetError
from ._controller import ArmDeadline

SETTLE_TOL_RAD = np.deg2rad(0.5)
SETTLE_SPEED_RAD_S = 0.05
MOTION_MARGIN_S = 3.0  # time allowed beyond the trajectory's duration before it's a timeout

Goal = np.ndarray | Callable[[], np.ndarray]
# Called when the leaf starts: the final configuration and a function that starts the motion
# there from where the arm is now (again after a pause), returning its trajectory.
Prepare = Callable[[], tuple[np.ndarray, Callable[[], JointTrajectory]]]


def follow_trajectory(ctx: TaskContext, name: str, prepare: Prepare) -> Behavior:
    """Track a joint trajectory and settle at its end (reasons: invalid_target, estop,
    timeout)."""
    flags = {"restart": False}

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            goal, start = prepare()
            traj = start()
        except (RobotError, TargetError) as exc:
            return ctx.fail("invalid_target", f"{name}: {exc}")
        # Arm time: the safety layer slows trajectories in time near a person.
        deadline = ArmDeadline(world, traj.duration_s + MOTION_MARGIN_S)
        with ctx.phase("motion"):
            while True:
                if world.estopped:
                    return ctx.fail("estop", f"{name}: the e-stop is latched")
                if flags["restart"]:  # resumed after a pause: continue from where the arm is
                    flags["restart"] = False
                    traj = start()
                    deadline.reset(traj.duration_s + MOTION_MARGIN_S)
                s = world.state()
                if world.trajectory_done() and _settled(s.q_arm_rad, s.dq_arm_rad_s, goal):
                    return True
                if deadline.expired():
                    err = np.rad2deg(np.abs(s.q_arm_rad - goal).max())
                    return ctx.fail("timeout", f"{name}: arm did not settle ({err:.2f} deg off)")
                yield

    def on_pause() -> None:
        ctx.world.hold()

    def on_resume() -> None:
        flags["restart"] = True

    return Behavior(run, name=name, on_pause=on_pause, on_resume=on_resume)


def _settled(q: np.ndarray, dq: np.ndarray, goal: np.ndarray) -> bool:
    return bool(np.abs(q - goal).max() < SETTLE_TOL_RAD and np.abs(dq).max() < SETTLE_SPEED_RAD_S)


def move_joints_skill(ctx: TaskContext, goal: Goal, name: str = "move_joints") -> Behavior:
    """Move the arm along a smooth joint trajectory to a goal and settle there.

    `goal` is a configuration or a function giving one when the leaf starts (e.g. read from
    the blackboard, where an IK or planning leaf left it).
    """

    def prepare() -> tuple[np.ndarray, Callable[[], JointTrajectory]]:
        q_goal = np.asarray(goal() if callable(goal) else goal, dtype=float)
        return q_goal, lambda: ctx.world.move_joints(q_goal)

    return follow_trajectory(ctx, name, prepare)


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
        except RobotError as exc:
            return ctx.fail("invalid_target", str(exc))
        t_end = world.now() + settle_s
        while world.now() < t_end:
            yield
        return True

    return Behavior(run, name=name)
