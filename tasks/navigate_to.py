"""Task `navigate_to`: drive APPLE's forklift to a pose or a named zone (APPLE II-A).

    Announce(localise, "Localising")
    & Announce(plan, "Planning the route")         (state lattice, A*, trajectory optimiser)
    & Announce(drive, "Caution, vehicle moving")   (tracking MPC on the localised pose)
    & judge                                         (ground truth: within the tolerances)

Failure reasons: ``invalid_target`` (a goal off the map, inside a rack or too close to one),
``no_path`` (the lattice search found none), ``lost`` (the base left its reference by 0.5 m),
``off_target`` (stopped outside the tolerances), ``estop``, ``safety_stop`` (the safety
layer held the vehicle in a protective stop longer than `robot.safety.STOP_TIMEOUT_S`).

The drive holds while the safety layer's protective stop lasts and then resumes on the rest of
its route, re-timed (`robot.safety.SafetyPause`); the safety layer itself brakes the vehicle
whatever this task commands.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from behaviors import Announce, Behavior, Node
from robot.navigation import NavigationError, Navigator, NoPathError
from robot.safety import STOP_TIMEOUT_S, SafetyPause

from ._catalog import Task
from ._context import TaskContext
from ._params import Finite, Params
from .skills import safety_hold

# The blackboard entry holding the navigator's latest `NavStatus` (the server's `base` event
# reads it; entries are replaced, never mutated).
NAV_STATUS_KEY = "nav_status"

MAX_REPLANS = 2  # re-plans from where the base is, once it fell off its reference
# A goal this close to the believed start (a fraction of the tolerances) needs no route: a
# forklift cannot turn on the spot, and a manoeuvre to shift it by millimetres is the route
# most likely to end further off than it started.
AT_GOAL_FRACTION = 0.5

ZoneName = Literal["loading", "pickup", "target"]  # the warehouse's zones (SceneSpec.zones)


class NavigateToParams(Params):
    zone: ZoneName | None = Field(None, description="a named zone to drive to (or give pose)")
    pose: list[Finite] | None = Field(
        None, min_length=3, max_length=3, description="goal (x [m], y [m], yaw [deg])"
    )
    tolerance_m: float = Field(0.05, gt=0.0, le=0.5, allow_inf_nan=False)
    tolerance_deg: float = Field(3.0, gt=0.0, le=20.0, allow_inf_nan=False)
    safety_timeout_s: float = Field(
        STOP_TIMEOUT_S,
        gt=0.0,
        le=600.0,
        allow_inf_nan=False,
        description="fail with safety_stop after a protective stop this long [s]",
    )

    @model_validator(mode="after")
    def _one_goal(self) -> NavigateToParams:
        if (self.zone is None) == (self.pose is None):
            raise ValueError(
                "give exactly one of 'zone' (a zone name) or 'pose' [x_m, y_m, yaw_deg]"
            )
        return self


def localise_skill(ctx: TaskContext, nav: Navigator, seconds: float = 0.5) -> Behavior:
    """Stand and fold in lidar scans for a moment (the first fix from the start belief)."""

    def run() -> Generator[None, None, bool]:
        with ctx.phase("perception"):
            t_end = ctx.world.now() + seconds
            while ctx.world.now() < t_end:
                nav.localise()
                yield
        return True

    return Behavior(run, name="localise")


def drive_skill(
    ctx: TaskContext, nav: Navigator, name: str = "drive", safety_timeout_s: float = STOP_TIMEOUT_S
) -> Behavior:
    """Track the blackboard's `reference` until done (holding through protective stops); no
    reference (None) means the base stands at its goal already. A base that falls 0.5 m off
    its reference (braked by a protective stop in a turn, pushed) re-plans from where it is
    to the reference's end, up to `MAX_REPLANS` times, before it fails `lost`."""

    def run() -> Generator[None, None, bool]:
        ref = ctx.blackboard["reference"]
        if ref is None:
            return True
        goal = ref.poses[-1].copy()
        replans = 0
        nav.follow(ref)
        pause = SafetyPause(ctx.world, nav, safety_timeout_s)
        try:
            with ctx.phase("motion"):
                while True:
                    if ctx.world.estopped:
                        return ctx.fail("estop", f"{name}: the e-stop is latched")
                    nav.localise()
                    held = safety_hold(ctx, pause, name)
                    if held is not None:
                        if not held:
                            return False
                        yield
                        continue
                    status = nav.track()
                    if status == "lost" and replans < MAX_REPLANS:
                        replans += 1
                        ctx.result["replans"] = replans
                        try:
                            nav.follow(nav.plan(goal))
                        except NavigationError as exc:
                            return ctx.fail(
                                "lost", f"{name}: off the reference by 0.5 m, re-plan failed: {exc}"
                            )
                        yield
                        continue
                    if status == "lost":
                        return ctx.fail("lost", f"{name}: the base left its reference by 0.5 m")
                    if status == "done":
                        return True
                    yield
        finally:
            if not ctx.world.estopped:
                nav.halt()

    return Behavior(run, name=name)


def build(p: NavigateToParams, ctx: TaskContext) -> Node:
    # What the base plans and tracks, for the console (the server's `base` event).
    nav = Navigator(ctx.world, publish=lambda s: ctx.blackboard.set(NAV_STATUS_KEY, s))
    if p.zone is not None:
        goal = nav.zone_pose(p.zone)
    else:
        assert p.pose is not None
        goal = np.array([p.pose[0], p.pose[1], math.radians(p.pose[2])])

    def plan() -> bool:
        with ctx.phase("planning"):
            try:
                nav.check_goal(goal)
                here = nav.pose
                d_m = float(math.hypot(*(here[:2] - goal[:2])))
                d_yaw = abs((here[2] - goal[2] + math.pi) % (2 * math.pi) - math.pi)
                if (
                    d_m <= AT_GOAL_FRACTION * p.tolerance_m
                    and math.degrees(d_yaw) <= AT_GOAL_FRACTION * p.tolerance_deg
                ):
                    ctx.blackboard["reference"] = None  # there already
                    return True
                ctx.blackboard["reference"] = nav.plan(goal)
            except NoPathError as exc:
                return ctx.fail("no_path", str(exc))
            except NavigationError as exc:
                return ctx.fail("invalid_target", str(exc))
        return True

    def judge() -> bool:
        true = ctx.world.true_base_pose()
        err = float(math.hypot(*(true[:2] - goal[:2])))
        yaw = abs(math.degrees((true[2] - goal[2] + math.pi) % (2 * math.pi) - math.pi))
        ctx.result.update(
            goal=[float(goal[0]), float(goal[1]), math.degrees(float(goal[2]))],
            end_pos_err_m=err,
            end_yaw_err_deg=yaw,
            lattice_ms=nav.stats.lattice_ms[-1] if nav.stats.lattice_ms else None,
            mpc_ms_median=float(np.median(nav.stats.mpc_ms)) if nav.stats.mpc_ms else None,
        )
        if err > p.tolerance_m or yaw > p.tolerance_deg:
            return ctx.fail(
                "off_target", f"stopped {err * 100:.1f} cm / {yaw:.1f} deg from the goal"
            )
        return ctx.succeed()

    return (
        Announce(localise_skill(ctx, nav), "Localising")
        # In the worker pool (DESIGN: compute-heavy leaves): a long route's search takes
        # longer than a tick may block the loop; fast mode's simulated time waits for it.
        & Announce(Behavior(plan, name="plan_route", worker=True), "Planning the route")
        & Announce(
            drive_skill(ctx, nav, safety_timeout_s=p.safety_timeout_s), "Caution, vehicle moving"
        )
        & Behavior(judge, name="judge")
    )


TASK = Task(
    "navigate_to",
    "Navigate to",
    "Drive the forklift to a pose or a named zone (lattice planner, optimiser, MPC, lidar "
    "localisation).",
    NavigateToParams,
    build,
    requires=frozenset({"base"}),
)
