"""The `manip` scene: the bench's table with the articulated ARM-S Table I fixtures."""

from __future__ import annotations

from .._assets import ASSETS_DIR
from .._spec import ReachPoint, SceneSpec
from ..fixtures import (
    FLASHLIGHT_BUTTON_OBJ_M,
    KEY_GRIP_KEY_M,
    PHONE_SLOT_OBJ_M,
    STAPLER_PAD_OBJ_M,
    Door,
    FixtureSpec,
    Flashlight,
    Phone,
    Stapler,
)
from ..robots.arms import ARMS

# The hand presses the stapler's pad from above, about 15 cm above the table at the wrist: the
# pad stays within the reach a top grasp of that height has on the bench (its floodlight handle).
STAPLER_PAD_REACH_M = 0.75
# The flashlight's button is pressed by a straight fingertip, the wrist 19 cm above the table; the
# phone's cradle slot is reached with the handset held under the hand, the wrist ~24 cm up.
FLASHLIGHT_BUTTON_REACH_M = 0.75
PHONE_SLOT_REACH_M = 0.74
# The key is taken across its bow by a top grasp like any small object on the table.
DOOR_KEY_REACH_M = 0.75

MANIP = SceneSpec(
    name="manip",
    mjcf=ASSETS_DIR / "scene_manip.xml",
    robot=ARMS,
    surfaces=("table_top",),
    objects=("stapler", "stapler_sheets", "flashlight", "phone", "phone_handset", "door_key"),
    fixtures=(
        FixtureSpec("stapler", make=Stapler, carried=("stapler_sheets",)),
        FixtureSpec("flashlight", make=Flashlight),
        FixtureSpec("phone", make=Phone),
        # The door stands in a fixed frame beside the table (a keep-out for the layout), its
        # key on the table; the scene's door starts unlocked (Door.set_locked for unlock_door).
        FixtureSpec("door", make=Door),
    ),
    description="ARM-S Table I manipulation: table, stapler and sheets, flashlight, phone, "
    "door (lever, latch, lock) and key",
    reach_m=0.80,
    reach_points=(
        ReachPoint("stapler", STAPLER_PAD_OBJ_M, reach_m=STAPLER_PAD_REACH_M),
        ReachPoint("flashlight", FLASHLIGHT_BUTTON_OBJ_M, reach_m=FLASHLIGHT_BUTTON_REACH_M),
        ReachPoint("phone", PHONE_SLOT_OBJ_M, reach_m=PHONE_SLOT_REACH_M),
        ReachPoint("door_key", KEY_GRIP_KEY_M[:2], reach_m=DOOR_KEY_REACH_M),
    ),
)
