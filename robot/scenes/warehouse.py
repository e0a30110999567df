"""The `warehouse` scene (APPLE): a loading platform with a rectangular cluster of cans."""

from __future__ import annotations

from .._assets import ASSETS_DIR
from .._spec import SceneSpec
from ..robots.apple import APPLE

COKE_CANS: tuple[str, ...] = tuple(f"coke_{k:02d}" for k in range(12))

WAREHOUSE = SceneSpec(
    name="warehouse",
    mjcf=ASSETS_DIR / "scene_warehouse.xml",
    robot=APPLE,
    surfaces=("platform_top",),
    objects=COKE_CANS,
    description="APPLE loading zone: a 3 x 4 cluster of Coke-like cans on a platform",
    reach_m=1.2,
    randomize_layout=False,  # the cluster stands as packed; per-seed variation comes with it
)
