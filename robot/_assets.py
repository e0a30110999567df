"""Where the MJCF files live and which names the robot model promises (joints, sensors, cameras)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Literal, get_args

from ._errors import UnknownNameError

ASSETS_DIR = Path(str(resources.files("robot") / "assets"))
ROBOT_XML = ASSETS_DIR / "arms_robot.xml"

# Scene name → MJCF file. Each scene includes the robot file, then adds its fixtures and objects.
SCENES: dict[str, str] = {"bench": "scene_bench.xml"}

# The nine ARM-S Table I objects, in the paper's table order: one list, as a type for strict
# params models (pydantic lists the names in its errors) and as a tuple for everything else.
BenchObject = Literal[
    "rock",
    "maglite",
    "ball",
    "radio",
    "screwdriver",
    "hammer",
    "shovel",
    "pelican_case",
    "floodlight",
]
BENCH_OBJECTS: tuple[str, ...] = get_args(BenchObject)

ARM_JOINTS: tuple[str, ...] = tuple(f"wam_j{i}" for i in range(1, 8))
HAND_JOINTS: tuple[str, ...] = (
    "hand_f1_spread",
    "hand_f1_prox",
    "hand_f1_dist",
    "hand_f2_spread",
    "hand_f2_prox",
    "hand_f2_dist",
    "hand_f3_prox",
    "hand_f3_dist",
)
NECK_JOINTS: tuple[str, ...] = ("neck_pan", "neck_tilt", "neck_forward", "neck_tilt2")
ROBOT_JOINTS: tuple[str, ...] = ARM_JOINTS + HAND_JOINTS + NECK_JOINTS

TACTILE_PADS: tuple[str, ...] = ("palm", "f1", "f2", "f3")
TACTILE_CELLS = 24

CAMERA_NAMES: tuple[str, ...] = ("head_rgb", "stereo_left", "stereo_right", "tof")

EE_SITE = "ee_site"
GRASP_SITE = "grasp_site"
FT_SITE = "ft_site"
TABLE_GEOM = "table_top"


def scene_path(scene: str) -> Path:
    """MJCF path of a scene, or an UnknownNameError listing the scenes that exist."""
    if not isinstance(scene, str) or scene not in SCENES:
        raise UnknownNameError("scene", scene, SCENES)
    return ASSETS_DIR / SCENES[scene]
