"""Neck leaf skills: centre a world point in a camera and wait for the neck to settle.

`look_at_skill` (the `look_at` task) and `aim_neck_skill` (perception's survey and
re-centring) share one loop; they differ only in what counts as still.
"""

from __future__ import annotations

from collections.abc import Callable, Generator

import numpy as np

from behaviors import Behavior
from robot import LimitError, World, look_at

from .._context import TaskContext

NECK_TIMEOUT_S = 4.0
# The neck's PD holds a small steady-state gravity error (with encoder offsets, realistic
# preset, it rests ~0.2 deg short), so "exactly there" never comes: settle near the target and
# still. 1 deg is ~1.7 cm at a metre, centred enough.
NECK_TOL_RAD = np.deg2rad(1.0)
NECK_STILL_RAD_PER_TICK = 2e-4  # look_at: 0.01 rad/s at the 50 Hz tick
NECK_STILL_RAD_S = 0.02  # aim_neck: joint speed

# Still this tick, given the neck angles measured the tick before (None on the first tick).
Stillness = Callable[[World, np.ndarray, np.ndarray | None], bool]


def _moved_little(world: World, q_neck: np.ndarray, last: np.ndarray | None) -> bool:
    return last is not None and bool(np.abs(q_neck - last).max() < NECK_STILL_RAD_PER_TICK)


def _slow(world: World, q_neck: np.ndarray, last: np.ndarray | None) -> bool:
    return bool(
        np.abs(world.joint_velocities()[world.robot_spec.neck_slice]).max() < NECK_STILL_RAD_S
    )


def _neck_leaf(
    ctx: TaskContext,
    name: str,
    point: Callable[[], np.ndarray | None],
    camera: str,
    still: Stillness,
    record: bool,
) -> Behavior:
    def run() -> Generator[None, None, bool]:
        world = ctx.world
        p = point()
        if p is None:
            return ctx.fail("not_detected", "no point to look at")
        with ctx.phase("planning"):
            s = world.state()
            q = s.q_rad
            try:
                res = look_at(world.robot, q, np.asarray(p, dtype=float), camera)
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
        last: np.ndarray | None = world.state().q_neck
        with ctx.phase("motion"):
            while world.now() < deadline:
                s = world.state()
                near = np.abs(s.q_neck - res.q_neck).max() < NECK_TOL_RAD
                if near and still(world, s.q_neck, last):
                    if record:
                        ctx.result["q_neck"] = s.q_neck.tolist()
                    return True
                last = s.q_neck
                yield
        return ctx.fail("timeout", f"{name}: the neck did not settle on its target")

    return Behavior(run, name=name)


def look_at_skill(
    ctx: TaskContext, point_world_m: np.ndarray, camera: str = "tof", name: str = "look_at"
) -> Behavior:
    """Pan and tilt the neck so `camera` centres a world point, and wait until it settles
    (its angles change by less than NECK_STILL_RAD_PER_TICK); records result["q_neck"]."""
    target = np.asarray(point_world_m, dtype=float)
    return _neck_leaf(ctx, name, lambda: target, camera, _moved_little, record=True)


def aim_neck_skill(
    ctx: TaskContext, target: Callable[[], np.ndarray | None], name: str = "aim_neck"
) -> Behavior:
    """Centre a world point (given when the leaf starts) in the depth camera; wait until the
    neck turns slower than NECK_STILL_RAD_S."""
    return _neck_leaf(ctx, name, target, "tof", _slow, record=False)
