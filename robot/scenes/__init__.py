"""The scenes a World can be built in, by name (each names the robot it hosts)."""

from __future__ import annotations

from .._spec import SceneSpec, by_name
from .bench import BENCH, BENCH_OBJECTS, BenchObject
from .manip import MANIP
from .warehouse import (
    ARRANGEMENTS,
    HALL_WALKER_AREA,
    PRODUCT_NAMES,
    PRODUCTS,
    WAREHOUSE,
    Arrangement,
    Cluster,
    Product,
    ProductSpec,
    draw_cluster,
    product_spec,
    walker_names,
    warehouse_scene,
    warehouse_with_walkers,
)

SCENES: dict[str, SceneSpec] = {s.name: s for s in (BENCH, MANIP, WAREHOUSE)}


def scene_spec(scene: str | SceneSpec) -> SceneSpec:
    """A scene by name (or the value itself), or an UnknownNameError listing the scenes."""
    return by_name("scene", scene, SCENES, SceneSpec)


__all__ = [
    "ARRANGEMENTS",
    "BENCH",
    "BENCH_OBJECTS",
    "HALL_WALKER_AREA",
    "MANIP",
    "PRODUCTS",
    "PRODUCT_NAMES",
    "SCENES",
    "WAREHOUSE",
    "Arrangement",
    "BenchObject",
    "Cluster",
    "Product",
    "ProductSpec",
    "SceneSpec",
    "draw_cluster",
    "product_spec",
    "scene_spec",
    "walker_names",
    "warehouse_scene",
    "warehouse_with_walkers",
]
