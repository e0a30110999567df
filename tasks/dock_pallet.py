"""Task `dock_pallet`: pick up an EUR pallet with the forks (APPLE II-A).

    Announce(localise, "Localising")
    & Announce(approach, "Approaching the pallet")   (plan to the pre-dock pose around the
                                                      pallets' expected poses; the fork camera
                                                      detects the pallet on the way and the
                                                      route is re-planned once it is confident)
    & Announce(insert, "Inserting the forks")        (detect again standing, lower the forks to
                                                      the pockets, straight reverse stroke)
    & Announce(lift, "Lifting")
    & judge                                           (ground truth, below)

Success: the base ends within `tolerance_m` / `tolerance_deg` of the ideal insertion pose
(forks fully in the pockets, centred, of the pallet's pose before docking) and the pallet rose
by at least `min_lift_m`. Failure reasons: ``unreachable``/``no_path`` (no route), ``lost``,
``off_target`` (stopped wide of the pre-dock pose, or the end pose is outside the
tolerances), ``not_found`` (no confident detection), ``not_lifted``, ``estop``,
``safety_stop`` (held in a protective stop past its timeout; a shorter stop pauses the leaf
and the route resumes re-timed, as in `navigate_to`).
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import Literal

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, Loop, Node
from robot.navigation import (
    PRE_DOCK_TRIES,
    DockOutcome,
    Navigator,
    PalletApproach,
    expected_pose,
    insert_forks,
    insertion_pose,
    lift,
)

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .navigate_to import NAV_STATUS_KEY, localise_skill
from .skills import nav_step_skill

APPROACH_ATTEMPTS = 2
PalletName = Literal["pallet_a", "pallet_b"]  # the warehouse's pallets (SceneSpec.floor_objects)


def approach_pallet_skill(
    ctx: TaskContext, nav: Navigator, prior: np.ndarray, others: list[np.ndarray]
) -> Node:
    """The approach to the pallet expected at `prior` (robot.navigation.PalletApproach):

        Loop(plan_to_staging & drive_to_staging
             & Loop(plan_to_pre_dock & drive_to_pre_dock, PRE_DOCK_TRIES), APPROACH_ATTEMPTS)

    Route planning runs in worker leaves (DESIGN: compute-heavy leaves; a route's search
    takes longer than a tick may block the loop, and fast mode's simulated time waits for
    it); the drives are stepped once per tick and hold through protective stops. A second
    approach plans again from where the first stopped: the tight last manoeuvres can lose
    the reference (a small change to the robot's geometry flipped seed 0 between docking
    and `lost`)."""
    steps: dict[str, PalletApproach] = {}

    def plan_leaf(name: str, step: str) -> Behavior:
        def run() -> bool:
            if step == "staging":
                steps["a"] = PalletApproach(nav, prior, others)
            a = steps["a"]
            with ctx.phase("planning"):
                out: DockOutcome | None = (
                    a.plan_to_staging() if step == "staging" else a.plan_to_pre_dock()
                )
            if out is not None:
                return ctx.fail(out.reason, f"{name}: {out.detail}")
            return True

        return Behavior(run, name=name, worker=True)

    return Loop(
        plan_leaf("plan_to_staging", "staging")
        & nav_step_skill(
            ctx, "drive_to_staging", "motion", lambda: steps["a"].drive_to_staging(), nav
        )
        & Loop(
            plan_leaf("plan_to_pre_dock", "pre_dock")
            & nav_step_skill(
                ctx, "drive_to_pre_dock", "motion", lambda: steps["a"].drive_to_pre_dock(), nav
            ),
            max_attempts=PRE_DOCK_TRIES,
        ),
        max_attempts=APPROACH_ATTEMPTS,
    )


class DockPalletParams(Params):
    pallet: PalletName = Field("pallet_a", description="which pallet of the pickup zone")
    lift_m: float = Field(0.12, ge=0.05, le=0.25, allow_inf_nan=False, description="lift [m]")
    min_lift_m: float = Field(0.04, ge=0.01, le=0.2, allow_inf_nan=False)
    tolerance_m: float = Field(0.03, gt=0.0, le=0.2, allow_inf_nan=False)
    tolerance_deg: float = Field(1.0, gt=0.0, le=10.0, allow_inf_nan=False)


def build(p: DockPalletParams, ctx: TaskContext) -> Node:
    w = ctx.world
    # What the base plans and tracks, for the console (the server's `base` event).
    nav = Navigator(w, publish=lambda s: ctx.blackboard.set(NAV_STATUS_KEY, s))
    prior = expected_pose(w, p.pallet)
    others = [expected_pose(w, o.name) for o in w.scene_spec.floor_objects if o.name != p.pallet]
    truth: dict[str, np.ndarray] = {}

    def record_truth() -> bool:
        T = w.body_pose(p.pallet)
        truth["pallet"] = np.array([T[0, 3], T[1, 3], math.atan2(T[1, 0], T[0, 0])])
        truth["z0"] = np.array([T[2, 3]])
        return True

    def lift_gen() -> Generator[None, None, None]:
        yield from lift(nav, p.lift_m)

    def judge() -> bool:
        ideal = insertion_pose(truth["pallet"])
        true = w.true_base_pose()
        e = true - ideal
        c, s = math.cos(ideal[2]), math.sin(ideal[2])
        along, cross = c * e[0] + s * e[1], -s * e[0] + c * e[1]
        yaw = abs(math.degrees((e[2] + math.pi) % (2 * math.pi) - math.pi))
        pos = math.hypot(along, cross)
        rise = float(w.body_pose(p.pallet)[2, 3] - truth["z0"][0])
        st = nav.stats
        ctx.result.update(
            end_pos_err_m=pos,
            end_along_err_m=along,
            end_cross_err_m=cross,
            end_yaw_err_deg=yaw,
            pallet_rise_m=rise,
            lattice_ms=[float(x) for x in st.lattice_ms],
            mpc_ms_median=float(np.median(st.mpc_ms)) if st.mpc_ms else None,
            loc_err_m_median=float(np.median(st.loc_err_m)) if st.loc_err_m else None,
            detect_ms_median=float(np.median(st.detect_ms)) if st.detect_ms else None,
        )
        if pos > p.tolerance_m or yaw > p.tolerance_deg:
            return ctx.fail(
                "off_target",
                f"the base ended {pos * 100:.1f} cm / {yaw:.2f} deg from the ideal insertion pose",
            )
        if rise < p.min_lift_m:
            return ctx.fail("not_lifted", f"the pallet rose {rise * 100:.1f} cm only")
        return ctx.succeed()

    return (
        Behavior(record_truth, name="record_ground_truth")
        & Announce(localise_skill(ctx, nav), "Localising")
        & Announce(approach_pallet_skill(ctx, nav, prior, others), "Approaching the pallet")
        & Announce(
            nav_step_skill(ctx, "insert_forks", "grasp", lambda: insert_forks(nav, prior), nav),
            "Inserting the forks",
        )
        & Announce(nav_step_skill(ctx, "lift", "grasp", lift_gen, nav), "Lifting")
        & Behavior(judge, name="judge")
    )


TASK = Task(
    "dock_pallet",
    "Dock a pallet",
    "Pick up an EUR pallet with the forks: approach, detect, re-plan, insert, lift.",
    DockPalletParams,
    build,
    requires=frozenset({"base", "depth_camera"}),
)
