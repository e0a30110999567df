"""Placing (grasp_and_place): carry without dragging, compliant release, retreat, judge.

Judged on simulated ground truth: no object-table contact during the carry (else
``dragged``), still in the hand until touch-down (else ``dropped``), not carried up by the
opened hand (``not_released``), at rest on the target sheet after release (else
``off_target``).
"""

from __future__ import annotations

import numpy as np

from behaviors import Announce, Behavior, Node
from robot.manipulation import CompliantRelease, CompliantRetreat, LinearMove, object_mass_kg

from ..skills import controller_leaf
from ._params import GraspAndPlaceParams
from ._record import GraspRun

CARRY_HEIGHT_M = 0.12  # object bottom above the table while carried
CARRY_SPEED_M_S = 0.25
CARRY_TIMEOUT_S = 10.0
DROPPED_M = 0.05  # the hand-object distance growing this much during the carry: dropped
RELEASE_TIMEOUT_S = 10.0
RETREAT_TIMEOUT_S = 8.0
HOOK_FLOOR_N = 3.0  # the least wrist load the retreat takes for a hooked object
NOT_RELEASED_M = 0.06  # the object carried this far up by the opened hand: not released
PLACE_TOL_M = 0.1  # a target_xy placement: this close counts
SHEET_SURFACE = "target_paper_geom"  # the target_paper fixture's sheet, a scene surface


def place_phases(g: GraspRun, place: GraspAndPlaceParams) -> list[Node]:
    """The steps after the lift, in order (the tree chains them onto the grasp's sequence)."""
    return [
        Announce(_carry(g), "Caution, moving arm"),
        Announce(_release(g), "Placing"),
        _retreat(g),
        Behavior(lambda: _judge(g, place), name="judge"),
    ]


def _carry(g: GraspRun) -> Behavior:
    world, obj, rec, bb = g.world, g.obj, g.rec, g.ctx.blackboard

    def watch() -> str | None:
        if world.contact_force_between(obj, "table") > 0.0:
            return "dragged"
        d = np.linalg.norm(world.object_pose(obj)[0] - world.true_ee_pose()[:3, 3])
        if rec.hand_dist_m is None:
            rec.hand_dist_m = float(d)
        if d > rec.hand_dist_m + DROPPED_M:
            return "dropped"
        return None

    def make() -> LinearMove:
        assert rec.target_xy is not None
        T = world.state().T_world_ee.copy()
        # The hand-object offset is estimated from the localised pose, not the true one.
        off = T[:3, 3] - bb["object_pose"][:3, 3]
        T[:2, 3] = rec.target_xy + off[:2]
        T[2, 3] = max(T[2, 3], rec.z_grasp_m + CARRY_HEIGHT_M - 0.02)
        rec.carry_from = world.state().T_world_ee[:3, 3].copy()
        return LinearMove(g.rr(), T[:3, 3], speed_m_s=CARRY_SPEED_M_S, hand=g.hand_closed)

    def carried(_: LinearMove) -> bool:
        assert rec.carry_from is not None
        g.ctx.result["carry_m"] = float(
            np.linalg.norm(world.state().T_world_ee[:2, 3] - rec.carry_from[:2])
        )
        return True

    return controller_leaf(g.ctx, "carry", make, CARRY_TIMEOUT_S, on_done=carried, watch=watch)


def _release(g: GraspRun) -> Behavior:
    st, world = g.strategy, g.world

    def make() -> CompliantRelease:
        mass = object_mass_kg(world, g.obj)
        table_z = world.table_height_m()
        surface_z = table_z  # the sheet lies flush on the table
        return CompliantRelease(
            g.rr(),
            g.hand_open,
            contact_N=max(0.4, 0.4 * 9.81 * mass),
            expected_palm_z_m=surface_z + (g.rec.z_grasp_m - table_z),
            max_below_m=0.12,
            sink_m=st.release_sink_m,
            open_rate_rad_s=st.release_open_rad_s,
        )

    return controller_leaf(g.ctx, "compliant_release", make, RELEASE_TIMEOUT_S, phase="grasp")


def _retreat(g: GraspRun) -> Behavior:
    world, obj, rec = g.world, g.obj, g.rec

    def make() -> CompliantRetreat:
        rec.rest_z_m = float(world.object_pose(obj)[0][2])
        mass = object_mass_kg(world, obj)
        return CompliantRetreat(
            g.rr(),
            g.hand_open,
            # A hooked object hangs its whole weight on the wrist; the F/T wanders ~2 N as
            # the tips leave the surface, so light objects (the 60 g ball) need the floor.
            load_N=max(HOOK_FLOOR_N, 0.5 * 9.81 * mass),
            free_f_z_N=rec.free_f_z_N,
        )

    def came_along() -> str | None:
        # Ground truth: an object carried up with the opened hand was not released, even if it
        # falls off later and lands on the sheet (the retreat's own recovery acts at 4 cm).
        up = world.object_pose(obj)[0][2] > rec.rest_z_m + NOT_RELEASED_M
        return "not_released" if up else None

    return controller_leaf(g.ctx, "retreat", make, RETREAT_TIMEOUT_S, watch=came_along)


def _judge(g: GraspRun, place: GraspAndPlaceParams) -> bool:
    ctx, world, obj = g.ctx, g.world, g.obj
    world.run_for(0.0)
    pos, _ = world.object_pose(obj)
    sheet = world.surface(SHEET_SURFACE) if place.target == "target_paper" else None
    xy = g.rec.target_xy
    assert xy is not None
    ctx.result["placed_xy"] = pos[:2].tolist()
    ctx.result["place_error_m"] = float(np.linalg.norm(pos[:2] - xy))
    if pos[2] - world.table_height_m() > g.object_height_m() + 0.02:
        return ctx.fail("dropped", f"{obj} is not resting on the table")
    if sheet is not None:
        if not sheet.contains_xy(pos[:2]):
            d = pos[:2] - np.asarray(sheet.center_xy_m)
            return ctx.fail("off_target", f"{obj} landed off the sheet ({d.round(3)})")
    elif ctx.result["place_error_m"] > PLACE_TOL_M:
        return ctx.fail("off_target", f"{obj} is {ctx.result['place_error_m']:.2f} m off")
    return True
