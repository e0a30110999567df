"""The grasp tree, composed in the paper's style::

check_request
& (Announce(Loop(find, 3), "Search for <object>") * move_to_ready)
& plan_grasp & Announce(open_hand & approach, "Caution, moving arm")
& Announce(land & close & lift, "Grasping <object>")     (compliant primitives)
& judge                                                 (grasp)
| & Announce(carry, ...) & Announce(release, "Placing") & retreat & judge   (grasp_and_place)
"""

from __future__ import annotations

from behaviors import Announce, Behavior, Loop, Node
from robot.manipulation import strategy_for

from .._context import TaskContext
from ..skills import move_joints_skill
from ._approach import approach
from ._compliant import grasp_phases
from ._params import GraspAndPlaceParams, GraspParams
from ._place import place_phases
from ._plan import check_request, find_object, plan_grasp
from ._record import GraspRun


def build_grasp(p: GraspParams, ctx: TaskContext, place: GraspAndPlaceParams | None) -> Node:
    g = GraspRun(ctx, p.object, strategy_for(p.object))
    ready = move_joints_skill(ctx, ctx.world.home_configuration(), name="move_to_ready")

    def open_hand() -> bool:
        h = g.hand_open
        ctx.world.set_hand(list(h.prox_rad), h.spread_rad, h.torque_scale)
        return True

    tree: Node = (
        check_request(g, place)
        & (
            Announce(Loop(find_object(g, p.localize), max_attempts=3), f"Search for {g.label}")
            * ready
        )
        & plan_grasp(g, p.localize)
        & Announce(
            Behavior(open_hand, name="open_hand") & approach(g, p.approach, p.servo_hand),
            "Caution, moving arm",
        )
        & Announce(grasp_phases(g), f"Grasping {g.label}")
    )
    if place is not None:
        for step in place_phases(g, place):
            tree = tree & step
        return tree

    def judge() -> bool:
        ctx.result["object_final_z_m"] = float(ctx.world.object_pose(g.obj)[0][2])
        return True

    return tree & Behavior(judge, name="judge")
