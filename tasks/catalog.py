"""The task catalog: every task module's `TASK`, registered here and nowhere else.

Importing a task module registers nothing; this list is the one place a task is added.
"""

from __future__ import annotations

from . import (
    cluster_grasp,
    detect_objects,
    dock_pallet,
    drill_hole,
    flashlight_on,
    grasp,
    hang_up_phone,
    hear_drill_speed,
    home,
    look_at,
    move_joints,
    move_to_pose,
    navigate_to,
    open_door,
    pick_and_palletize,
    reach_envelope,
    staple,
    track_hand,
    unlock_door,
)
from ._catalog import TaskCatalog

CATALOG = TaskCatalog(
    [
        home.TASK,
        move_joints.TASK,
        move_to_pose.TASK,
        look_at.TASK,
        detect_objects.TASK,
        reach_envelope.TASK,
        grasp.GRASP,
        grasp.GRASP_AND_PLACE,
        hear_drill_speed.TASK,
        track_hand.TASK,
        staple.TASK,
        flashlight_on.TASK,
        drill_hole.TASK,
        hang_up_phone.TASK,
        open_door.TASK,
        unlock_door.TASK,
        cluster_grasp.TASK,
        navigate_to.TASK,
        dock_pallet.TASK,
        pick_and_palletize.TASK,
    ]
)
