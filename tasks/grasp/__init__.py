"""Tasks `grasp(object)` and `grasp_and_place(object, target)` (ARM-S III, Table I).

`find` is the `detect_objects` tree restricted to the object (phase "perception"), or its true
pose (`localize="ground_truth"`). The approach to the pre-grasp pose is `planned` (the
three-layer planner, then tracking) or `reactive` (the reach_envelope skill, then a straight
descent); the compliant primitives of robot.manipulation run in `controller_leaf`s. Success is
judged on simulated ground truth: lifted >= 5 cm (else ``slipped``), then for grasp_and_place
no object-table contact between lift and place (else ``dragged``), still in the hand until
touch-down (else ``dropped``), at rest on the target sheet after release (else
``off_target``). A grasp that fails while the localised pose was > 2 cm off is classified
``mislocalized``. Other reasons: ``not_detected``, ``already_grasped``, ``invalid_target``,
``unreachable``, ``planning_failed``, ``no_contact``, ``empty``, ``not_released``, ``timeout``,
``estop``.

Blackboard keys for the console: "planned_path_world" (N×3 tool positions of the approach)
and "grasp_pose" (4×4 list), besides the perception keys.
"""

from __future__ import annotations

from behaviors import Node

from .._catalog import Task
from .._context import TaskContext
from ._params import GraspAndPlaceParams, GraspParams
from ._tree import build_grasp

REQUIRES = frozenset({"arm", "hand", "neck", "depth_camera"})


def _grasp(p: GraspParams, ctx: TaskContext) -> Node:
    return build_grasp(p, ctx, None)


def _grasp_and_place(p: GraspAndPlaceParams, ctx: TaskContext) -> Node:
    return build_grasp(p, ctx, p)


GRASP = Task(
    "grasp",
    "Grasp object",
    "Find the object, approach it (planned or reactive), land the fingertips on the table "
    "compliantly, close while keeping the table contact, and lift it >= 5 cm.",
    GraspParams,
    _grasp,
    requires=REQUIRES,
)
GRASP_AND_PLACE = Task(
    "grasp_and_place",
    "Grasp and place",
    "ARM-S Table I: grasp the object, carry it without dragging, set it down on the target "
    "sheet with a compliant release, open and retreat; judged on ground truth.",
    GraspAndPlaceParams,
    _grasp_and_place,
    requires=REQUIRES,
)

__all__ = ["GRASP", "GRASP_AND_PLACE", "GraspAndPlaceParams", "GraspParams"]
