"""The `manip` scene: the bench's table with the articulated ARM-S Table I fixtures."""

from __future__ import annotations

import math

from .._assets import ASSETS_DIR
from .._spec import ReachPoint, SceneSpec
from ..fixtures import (
    DRILL_GRIP_OBJ_M,
    FLASHLIGHT_BUTTON_OBJ_M,
    KEY_GRIP_KEY_M,
    PHONE_SLOT_OBJ_M,
    STAPLER_PAD_OBJ_M,
    Door,
    Drill,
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
# The drill is captured by its grip from behind, the palm 9 cm above the table (branch drill).
DRILL_GRIP_REACH_M = 0.70
# The drill is set down for the robot as a person hands a tool over (the paper's drill stood
# grip toward the robot): its bit (x axis) 50-90 deg counter-clockwise of the line from the
# shoulder, so the grip's back faces the arm's side. Measured (branch drillfix, capture and
# over-the-dot poses by natural_ik, 25 table positions per 10 deg): every pose reachable for
# |angle| in 50-90 deg, 0 % at 0 +- 10 deg, 12 % at 130 deg; a free yaw left ~30 % unreachable.
DRILL_FACING_RAD = (math.radians(50.0), math.radians(90.0))
# The capture comes in along the drill's x from behind its grip: the open hand (palm r 4.8 cm,
# knuckles proud of it) starts 14 cm behind the grip's back with the wrist and F/T sensor
# another 10 cm behind it, and comes down 2-3 cm onto the battery. With only the drill's own
# footprint kept free, the phone or the flashlight lay in that corridor and the door's wall
# beside its end in 5 of ideal seeds 0-14 (pre-capture poses in collision, a hand that touched
# the phone instead of the grip). The layout keeps this box in the drill's frame free too.
DRILL_CLEAR_OBJ_M = (DRILL_GRIP_OBJ_M[0] - 0.28, DRILL_GRIP_OBJ_M[0], -0.065, 0.065)

MANIP = SceneSpec(
    name="manip",
    mjcf=ASSETS_DIR / "scene_manip.xml",
    robot=ARMS,
    surfaces=("table_top",),
    objects=(
        "stapler",
        "stapler_sheets",
        "flashlight",
        "phone",
        "phone_handset",
        "door_key",
        "drill",
    ),
    fixtures=(
        FixtureSpec("stapler", make=Stapler, carried=("stapler_sheets",)),
        FixtureSpec("flashlight", make=Flashlight),
        FixtureSpec("phone", make=Phone),
        # The door stands in a fixed frame beside the table (a keep-out for the layout), its
        # key on the table; the scene's door starts unlocked (Door.set_locked for unlock_door).
        FixtureSpec("door", make=Door),
        FixtureSpec("drill", make=Drill),
        FixtureSpec("lumber"),
    ),
    description="ARM-S Table I manipulation: table, stapler and sheets, flashlight, phone, "
    "door (lever, latch, lock) and key, drill and lumber",
    reach_m=0.80,
    reach_points=(
        ReachPoint("stapler", STAPLER_PAD_OBJ_M, reach_m=STAPLER_PAD_REACH_M),
        ReachPoint("flashlight", FLASHLIGHT_BUTTON_OBJ_M, reach_m=FLASHLIGHT_BUTTON_REACH_M),
        ReachPoint("phone", PHONE_SLOT_OBJ_M, reach_m=PHONE_SLOT_REACH_M),
        ReachPoint("door_key", KEY_GRIP_KEY_M[:2], reach_m=DOOR_KEY_REACH_M),
        ReachPoint(
            "drill",
            DRILL_GRIP_OBJ_M,
            reach_m=DRILL_GRIP_REACH_M,
            facing_rad=DRILL_FACING_RAD,
            clear_obj_m=DRILL_CLEAR_OBJ_M,
        ),
    ),
)
