"""Task `pick_and_palletize`: APPLE's commissioning run (APPLE IV, Fig. 7).

    record_ground_truth
    & Announce(localise, "Localising")
    & Announce(approach, "Driving to the pickup zone")        (dock_pallet's approach: the fork
                                                              camera finds the pallet on the way)
    & Announce(insert_forks & lift & check_docked, "Picking up the pallet")
    & Announce(plan & drive, "Driving to the loading zone")
    & measure_load                                            (the fork camera: where the pallet
                                                              sits on the forks after the drive)
    & Announce(move_to_sensing_pose, "Taking the sensing pose")
    & Repeat(items) of
        Announce(sensing_pose & capture & detect_cluster, "Detecting the goods")
        & Announce(open & pre_grasp & approach, "Caution, moving arm")     (Fig. 3(c) envelope)
        & Announce(grasp_sequence, "Grasping an item")                      (Fig. 4, soft wrist)
        & Announce(back_out & extraction, "Extracting")       (palm above a plane: the item's
                                                              bottom over its neighbours' tops)
        & Announce(swing & transfer & check_held, "Transferring to the pallet")  (a cylinder
                                                              over the slot, an inequality task)
        & Announce(place, "Placing")               (down with a soft vertical wrist, cone kept)
        & Announce(release & retreat, "Releasing")
    & Announce(home_arm, "Homing the arm")
    & Announce(plan & drive & lower_forks, "Delivering the pallet")
    & judge

Constraint sets switch per phase as Fig. 7 has them: grasp (cluster envelope), extraction
(palm above a plane), transfer (palm in a vertical cylinder over the slot's centre, in a height
band, wrap axis vertical), placement (soft vertical impedance, orientation held). Slots: three
rows of four on the pallet's near half, each on a deck board (tasks.skills.pallet_slots, in the
pallet's frame, placed where the fork camera sees the lifted pallet), filled nearest row first.

Result: `t_drive_s` (localise, to the pickup zone, to the loading zone), `t_dock_s`,
`t_sense_s` (sensing pose and detection, all items), `t_pick_s` (one per item: approach to
retreat), `t_deliver_s` (home, drive, lower), `items_placed`, `pallet_in_target`, and per
placed item its offset from its slot.

Success (ground truth): `items` items resting upright on the pallet's deck, and the pallet
on the floor inside the target zone. Failure reasons: ``no_path`` / ``invalid_target`` /
``lost`` (navigation), ``not_found`` (no pallet, or no goods), ``not_docked`` (the pallet did
not come up on the forks), ``unreachable`` / ``infeasible`` (no grasp envelope, or the stack of
tasks cannot meet one), ``not_grasped``, ``dropped`` (the item left the hand before placing,
or ended off the pallet), ``misplaced`` (it landed on something, or lies on the pallet
fallen), ``not_delivered`` (the pallet is not down inside the target zone), ``timeout``,
``estop``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, ForceSuccess, Node, Repeat
from robot import quat_wxyz_to_matrix
from robot.navigation import Navigator, expected_pose, insert_forks, lift
from robot.scenes import PRODUCTS

from ._catalog import Task
from ._context import TaskContext
from ._errors import TaskError
from ._params import Params
from .dock_pallet import PalletName, approach_pallet_skill
from .navigate_to import drive_skill, localise_skill
from .skills import (
    CLEARANCE_M,
    MAX_ITEMS,
    TRANSFER_LIFT_M,
    GraspSettings,
    PhaseClock,
    approach_and_grasp_skill,
    approach_cluster_skill,
    base_to_world_xy,
    belt_gripper,
    carry_configuration,
    cluster_envelopes,
    deck_top_z,
    detect_cluster_skill,
    extraction_envelope,
    fork_lift_skill,
    linear_move_skill,
    move_joints_skill,
    nav_step_skill,
    pallet_on_forks,
    pallet_slots,
    place_skill,
    plan_route_skill,
    reach_over_pallet_skill,
    sense_cluster_skill,
    slot_in_base,
    transfer_envelope,
)

EXTRACT_M = 0.03  # back out of the cluster before lifting (as cluster_grasp does)
RETREAT_M = 0.12
ON_DECK_TOL_M = 0.015  # an item's bottom this close to the deck top rests on it
UPRIGHT_DEG = 15.0
PALLET_HALF_M = (0.4, 0.6)  # EUR pallet, its own frame (x: 800 mm depth)
PALLET_DOWN_M = 0.01  # a pallet whose origin is this low rests on the floor


class PickAndPalletizeParams(Params):
    items: int = Field(2, ge=1, le=MAX_ITEMS, description="items to put on the pallet")
    pallet: PalletName = Field("pallet_a", description="which pallet of the pickup zone")
    lift_m: float = Field(0.12, ge=0.05, le=0.25, allow_inf_nan=False, description="lift [m]")
    grasp_height_m: float = Field(
        0.085, ge=0.07, le=0.13, allow_inf_nan=False, description="palm over the item bottom [m]"
    )
    wrist_stiffness: float = Field(
        0.05, ge=0.01, le=1.0, allow_inf_nan=False, description="horizontal, while grasping"
    )
    place_stiffness: float = Field(
        0.1, ge=0.01, le=1.0, allow_inf_nan=False, description="vertical, while placing"
    )
    approach_timeout_s: float = Field(8.0, gt=0.0, le=30.0, allow_inf_nan=False)


def _tilt_deg(quat_wxyz: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(quat_wxyz_to_matrix(quat_wxyz)[2, 2], -1, 1))))


def build(p: PickAndPalletizeParams, ctx: TaskContext) -> Node:
    w = ctx.world
    floor = [o.name for o in w.scene_spec.floor_objects]
    if p.pallet not in floor:
        raise TaskError(
            f"pallet {p.pallet!r} is not in scene {w.scene_spec.name!r} (its pallets: "
            f"{', '.join(floor) or 'none'}): run pick_and_palletize on the warehouse hall"
        )
    nav = Navigator(w)
    clock = PhaseClock(ctx)
    prior = expected_pose(w, p.pallet)
    others = [expected_pose(w, o.name) for o in w.scene_spec.floor_objects if o.name != p.pallet]
    goods = [n for n in w.objects if n not in {o.name for o in w.scene_spec.floor_objects}]
    slots = pallet_slots(p.items)
    truth: dict[str, Any] = {}
    # The pallet on the forks (base frame x, y, yaw), measured once it is lifted.
    state: dict[str, Any] = {"item": -1, "placed": [], "pallet_base": None}
    envs: dict[str, Any] = {}
    settings = GraspSettings(wrist_stiffness=p.wrist_stiffness)

    def record() -> bool:
        # Ground truth for the judge only; no leaf that acts reads it.
        belt_gripper(ctx)
        T = w.body_pose(p.pallet)
        truth["pallet_z0"] = float(T[2, 3])
        return True

    def check_docked() -> bool:
        # A judge step mid-flow (ground truth, as dock_pallet's judge measures it): loading
        # goods onto forks that came up without the pallet would only end in `dropped`.
        rise = float(w.body_pose(p.pallet)[2, 3] - truth["pallet_z0"])
        ctx.result["pallet_rise_m"] = rise
        if rise < 0.5 * p.lift_m:
            return ctx.fail("not_docked", f"the pallet rose {rise * 100:.1f} cm only")
        return True

    def measure_load() -> bool:
        # Slots are on deck boards in the pallet's frame: where the docking and the drive
        # really left the pallet on the forks (centimetres off the nominal pose) decides
        # where they are.
        det = pallet_on_forks(ctx)
        if det is None or not det.usable:
            seen = "nothing" if det is None else f"fitness {det.fitness:.2f}, {det.n_points} pts"
            return ctx.fail("not_found", f"the pallet on the forks is not seen ({seen})")
        state["pallet_base"] = det.pose
        ctx.result["pallet_on_forks"] = [round(float(v), 4) for v in det.pose]
        return True

    def begin_item() -> bool:
        state["item"] += 1
        k = state["item"]
        envs.clear()
        ctx.blackboard["slot"] = base_to_world_xy(ctx, slot_in_base(slots[k], state["pallet_base"]))
        ctx.blackboard["item_index"] = k
        return True

    def item_height() -> float:
        return PRODUCTS[ctx.blackboard["cluster"].product].height_m

    def envelope(which: str) -> Any:
        def get() -> Any:
            if "pre" not in envs:
                envs["pre"], envs["grasp"] = cluster_envelopes(
                    ctx.blackboard["cluster"], p.grasp_height_m
                )
            if which == "extraction":
                top = w.surface().top_z_m
                return extraction_envelope(top + p.grasp_height_m + item_height() + CLEARANCE_M)
            if which == "transfer":
                slot = ctx.blackboard["slot"]
                o = w.body_pose("iiwa_base")[:2, 3]
                z_lo = deck_top_z(ctx) + p.grasp_height_m + TRANSFER_LIFT_M
                return transfer_envelope(slot, z_lo, slot - o)
            return envs[which]

        return get

    def check_held() -> bool:
        g = belt_gripper(ctx)
        d = 2 * ctx.blackboard["cluster"].item_radius_m
        if g.finger_gap_m() < 0.3 * d:
            return ctx.fail(
                "dropped", f"the fingers closed on nothing ({g.finger_gap_m() * 1e3:.0f} mm gap)"
            )
        return True

    def release() -> Any:
        def run() -> Any:
            belt_gripper(ctx).open()
            t_end = w.now() + 0.6
            while w.now() < t_end:
                yield
            state["placed"].append(slots[state["item"]])
            return True

        return Behavior(run, name="release")

    def judge() -> bool:
        return _judge(ctx, p, goods, state["placed"], clock)

    t = p.approach_timeout_s
    item = (
        Behavior(begin_item, name="next_item")
        & clock.mark("sense")
        & Announce(
            move_joints_skill(ctx, w.home_configuration(), name="move_to_sensing_pose")
            & sense_cluster_skill(ctx)
            & detect_cluster_skill(ctx, None),
            "Detecting the goods",
        )
        & clock.mark("pick")
        & approach_and_grasp_skill(ctx, envelope, settings, t, "Grasping an item")
        & Announce(
            ForceSuccess(
                linear_move_skill(
                    ctx,
                    lambda: -EXTRACT_M * ctx.blackboard["cluster"].approach_dir,
                    name="back_out",
                    phase="grasp",
                )
            )
            & approach_cluster_skill(
                ctx, "extraction", envelope("extraction"), avoid_goods=False, timeout_s=t
            ),
            "Extracting",
        )
        & Announce(
            move_joints_skill(
                ctx, lambda: carry_configuration(ctx, ctx.blackboard["slot"]), name="swing"
            )
            & reach_over_pallet_skill(
                ctx, "transfer", envelope("transfer"), lambda: deck_top_z(ctx), timeout_s=t
            )
            & Behavior(check_held, name="check_held"),
            "Transferring to the pallet",
        )
        & Announce(
            place_skill(
                ctx,
                lambda: deck_top_z(ctx) + p.grasp_height_m,
                vertical_stiffness=p.place_stiffness,
            ),
            "Placing",
        )
        & Announce(
            release()
            & ForceSuccess(
                linear_move_skill(ctx, lambda: np.array([0.0, 0.0, RETREAT_M]), name="retreat")
            ),
            "Releasing",
        )
    )
    return (
        Behavior(record, name="record_ground_truth")
        & clock.mark("drive")
        & Announce(localise_skill(ctx, nav), "Localising")
        & Announce(approach_pallet_skill(ctx, nav, prior, others), "Driving to the pickup zone")
        & clock.mark("dock")
        & Announce(
            nav_step_skill(ctx, "insert_forks", "grasp", lambda: insert_forks(nav, prior), nav)
            & nav_step_skill(ctx, "lift", "grasp", lambda: lift(nav, p.lift_m), nav)
            & Behavior(check_docked, name="check_docked"),
            "Picking up the pallet",
        )
        & clock.mark("drive")
        & Announce(
            plan_route_skill(ctx, nav, lambda: nav.zone_pose("loading"), "plan_to_loading")
            & drive_skill(ctx, nav, "drive_to_loading"),
            "Driving to the loading zone",
        )
        & clock.mark("sense")
        # Measured here, after the drive: a turn can slide the pallet on the forks.
        & Behavior(measure_load, name="measure_load")
        & Announce(
            move_joints_skill(ctx, w.home_configuration(), name="move_to_sensing_pose"),
            "Taking the sensing pose",
        )
        & Repeat(item, p.items, name="pick_and_place_items")
        & clock.mark("deliver")
        & Announce(
            move_joints_skill(ctx, w.home_configuration(), name="home_arm"), "Homing the arm"
        )
        & Announce(
            plan_route_skill(ctx, nav, lambda: nav.zone_pose("target"), "plan_to_target")
            & drive_skill(ctx, nav, "drive_to_target")
            & fork_lift_skill(ctx, nav, 0.0, 2.0),
            "Delivering the pallet",
        )
        & clock.mark("end")
        & Behavior(judge, name="judge")
    )


def _judge(
    ctx: TaskContext,
    p: PickAndPalletizeParams,
    goods: list[str],
    placed_slots: list[tuple[float, float]],
    clock: PhaseClock,
) -> bool:
    """Ground truth: the items standing on the deck, the pallet down in the target zone."""
    w = ctx.world
    T = w.body_pose(p.pallet)
    R, o = T[:3, :3], T[:3, 3]
    deck_z = o[2] + 0.144  # the deck's top in the pallet's frame (EUR pallet, 144 mm)
    on, fallen = [], []
    for name in goods:
        pos, quat = w.object_pose(name)
        local = R.T @ (pos - o)
        h = PRODUCTS[name.split("_")[0]].height_m if name.split("_")[0] in PRODUCTS else 0.0
        inside = abs(local[0]) <= PALLET_HALF_M[0] and abs(local[1]) <= PALLET_HALF_M[1]
        if not inside or local[2] < 0.0:
            continue
        if _tilt_deg(quat) > UPRIGHT_DEG:
            fallen.append(name)
        elif abs(pos[2] - h / 2 - deck_z) <= ON_DECK_TOL_M:
            on.append(name)
    local_slots = [np.array(xy) for xy in placed_slots]  # pallet frame (tasks.skills)
    offsets = []
    for name in on:
        local = (R.T @ (w.object_pose(name)[0] - o))[:2]
        if local_slots:
            offsets.append(min(float(np.linalg.norm(local - s)) for s in local_slots))
    zone = {z.name: z for z in w.scene_spec.zones}["target"]
    c, s = math.cos(zone.pose[2]), math.sin(zone.pose[2])
    dx, dy = o[0] - zone.pose[0], o[1] - zone.pose[1]
    hx, hy = zone.half_xy_m
    in_zone = abs(c * dx + s * dy) <= hx and abs(-s * dx + c * dy) <= hy
    down = o[2] <= PALLET_DOWN_M
    ctx.result.update(
        clock.summary(),
        items=p.items,
        items_placed=len(on),
        items_fallen=fallen,
        slot_offsets_mm=[round(1e3 * d, 1) for d in offsets],
        pallet_xy_m=[float(o[0]), float(o[1])],
        pallet_in_target=bool(in_zone and down),
    )
    if fallen:
        return ctx.fail("misplaced", f"items lie fallen on the pallet: {', '.join(fallen)}")
    if len(on) < p.items:
        return ctx.fail("dropped", f"{len(on)} of {p.items} items stand on the pallet")
    if not (in_zone and down):
        where = "inside" if in_zone else "outside"
        return ctx.fail(
            "not_delivered",
            f"the pallet is {where} the target zone, {'down' if down else 'still up'} "
            f"(at {o[0]:.2f}, {o[1]:.2f}, {o[2]:.3f} m)",
        )
    return ctx.succeed()


TASK = Task(
    "pick_and_palletize",
    "Pick and palletize",
    "APPLE's commissioning run (Fig. 7): drive to the pickup zone and pick up an empty pallet, "
    "drive to the loading zone, take the sensing pose, detect the goods and pick & place "
    "`items` of them onto the pallet with the constraint sets switched per phase (cluster "
    "grasp, extraction above a plane, transfer into a cylinder over the slot, placement with "
    "a soft vertical wrist), home the arm and deliver the pallet to the target zone; judged on "
    "ground truth (the items on the deck, the pallet down in the zone).",
    PickAndPalletizeParams,
    build,
    requires=frozenset({"arm", "belt_gripper", "depth_camera", "base"}),
)
