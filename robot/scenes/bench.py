"""The `bench` scene: a table, a letter-size target sheet and the nine ARM-S Table I objects."""

from __future__ import annotations

from typing import Literal, get_args

from .._assets import ASSETS_DIR
from .._spec import SceneSpec
from ..robots.arms import ARMS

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

BENCH = SceneSpec(
    name="bench",
    mjcf=ASSETS_DIR / "scene_bench.xml",
    robot=ARMS,
    surfaces=("table_top", "target_paper_geom"),  # the work surface first, then the sheet
    objects=BENCH_OBJECTS,
    fixtures=("target_paper",),
    description="ARM-S Table I grasping: table, target sheet, nine objects",
    reach_m=0.80,
)
