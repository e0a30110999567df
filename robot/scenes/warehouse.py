"""The `warehouse` scene (APPLE): a loading platform with a tightly packed cluster of goods.

`WAREHOUSE` is the fixed scene (a 3 x 4 rectangular cluster of Coke cans, as the MJCF file
stands). `warehouse_scene(product, arrangement, seed)` generates one APPLE Table I scenario:
Beer, Coke or Red Bull cans packed rectangularly or pseudo-randomly, the cluster's position,
yaw and size drawn per seed with spreads like Table I's sigma columns (centre 1-3 cm; cluster
extent 19-24 cm, i.e. a point spread of 5-7 cm). A campaign trial picks all three.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Literal, get_args

import numpy as np

from .._assets import ASSETS_DIR
from .._errors import UnknownNameError
from .._seeds import check_seed, derive_seed
from .._spec import FloorObject, SceneSpec, Zone
from ..fixtures import (
    FixtureSpec,
    WalkerArea,
    Walkers,
    retroreflective_material_mjcf,
    walker_mjcf,
)
from ..robots.apple import APPLE

Product = Literal["beer", "coke", "bull"]
Arrangement = Literal["rect", "random"]
PRODUCT_NAMES: tuple[str, ...] = get_args(Product)
ARRANGEMENTS: tuple[str, ...] = get_args(Arrangement)


@dataclass(frozen=True)
class ProductSpec:
    """One of APPLE Table I's goods: a can of this mass, diameter and (real) height."""

    name: str
    title: str
    mass_kg: float
    diameter_m: float
    height_m: float
    rgba: tuple[float, float, float, float]

    @property
    def radius_m(self) -> float:
        return self.diameter_m / 2.0


# Masses and diameters from APPLE IV; heights of the real cans: a 0.5 l beer can (66 x 168 mm),
# a 330 ml sleek can (58 x 146 mm), a 250 ml Red Bull can (53 x 134 mm).
PRODUCTS: dict[str, ProductSpec] = {
    "beer": ProductSpec("beer", "Beer", 0.522, 0.066, 0.168, (0.85, 0.75, 0.2, 1.0)),
    "coke": ProductSpec("coke", "Coke", 0.358, 0.058, 0.146, (0.75, 0.05, 0.05, 1.0)),
    "bull": ProductSpec("bull", "Red Bull", 0.272, 0.053, 0.134, (0.2, 0.3, 0.75, 1.0)),
}

# The platform stands 0.65 m ahead of the arm's base as it always did (the arm moved 0.4 m
# back on the AGV for palletizing, issue 20: the platform moved with it).
PLATFORM_XY_M = (0.8, 0.0)  # the loading platform's centre in the world
PLATFORM_HALF_M = (0.3, 0.4, 0.01)
PLATFORM_TOP_M = 0.5
# The cluster's nominal centre on the platform: its near corner ~20 cm inside the platform's
# front edge: the pre-grasp pose is then well inside the arm's reach (at 1.17 m the elbow
# ran into its 120 deg limit on near corners; 0.77 m now, with the arm 0.4 m further back).
CLUSTER_XY_M = (0.85, -0.02)
CENTRE_SIGMA_M = 0.02  # per axis (Table I sigma^c: 1-3 cm)
YAW_SPREAD_RAD = math.radians(8.0)
GAP_M = (0.001, 0.004)  # free gaps between neighbours, drawn per row
COKE_CANS: tuple[str, ...] = tuple(f"coke_{k:02d}" for k in range(12))


@dataclass(frozen=True)
class Cluster:
    """Item centres (world xy [m]) of one packed cluster of one product."""

    product: ProductSpec
    arrangement: str
    xy_m: np.ndarray  # (N, 2)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f"{self.product.name}_{k:02d}" for k in range(len(self.xy_m)))


def product_spec(name: str) -> ProductSpec:
    if name not in PRODUCTS:
        raise UnknownNameError("product", name, PRODUCTS)
    return PRODUCTS[name]


def _rect(rng: np.random.Generator, r: float, rows: int, cols: int) -> np.ndarray:
    gap = rng.uniform(*GAP_M)
    pitch = 2 * r + gap
    xs = (np.arange(rows) - (rows - 1) / 2) * pitch
    ys = (np.arange(cols) - (cols - 1) / 2) * pitch
    return np.array([(x, y) for x in xs for y in ys])


def _random(rng: np.random.Generator, r: float, rows: int, cols: int) -> np.ndarray:
    """Rows with random lateral offsets, gaps and lengths, each pushed against the previous
    one as far as it goes: a tight packing between square and hexagonal, as goods end up."""
    pts: list[tuple[float, float]] = []
    x = 0.0
    prev: list[tuple[float, float]] = []
    for k in range(rows):
        gap = rng.uniform(*GAP_M)
        pitch = 2 * r + gap
        n = cols + (int(rng.integers(-1, 1)) if k > 0 else 0)
        y0 = -(n - 1) / 2 * pitch + rng.uniform(-r, r) * (k > 0)
        row_y = [y0 + j * pitch for j in range(n)]
        if prev:
            # The smallest row advance that keeps every pair of circles `gap` apart.
            need = 0.0
            for _, py in prev:
                for y in row_y:
                    dy = abs(y - py)
                    if dy < pitch:
                        need = max(need, math.sqrt(pitch**2 - dy**2))
            x = prev[0][0] + need
        row = [(x, y) for y in row_y]
        pts += row
        prev = row
    xy = np.array(pts)
    return xy - (xy.min(0) + xy.max(0)) / 2


def draw_cluster(product: str, arrangement: str, seed: int | None) -> Cluster:
    """The cluster of a scenario: nominal (3 x 4 rectangular at the nominal place) when
    `seed` is None, else drawn from the seed."""
    p = product_spec(product)
    if arrangement not in ARRANGEMENTS:
        raise UnknownNameError("arrangement", arrangement, ARRANGEMENTS)
    r = p.radius_m
    if seed is None:
        rng = np.random.default_rng(0)
        local = _rect(rng, r, 3, 4) if arrangement == "rect" else _random(rng, r, 3, 4)
        centre, yaw = np.array(CLUSTER_XY_M), 0.0
    else:
        rng = np.random.default_rng(
            derive_seed(check_seed(seed), "warehouse", product, arrangement)
        )
        # Extent ~19-24 cm across (Table I sigma^d 5-7 cm): 3-4 items a side for every product.
        rows, cols = int(rng.integers(3, 5)), int(rng.integers(3, 5))
        make = _rect if arrangement == "rect" else _random
        local = make(rng, r, rows, cols)
        centre = np.array(CLUSTER_XY_M) + rng.normal(0.0, CENTRE_SIGMA_M, 2).clip(-0.05, 0.05)
        yaw = float(rng.uniform(-YAW_SPREAD_RAD, YAW_SPREAD_RAD))
    c, s = math.cos(yaw), math.sin(yaw)
    xy = local @ np.array([[c, s], [-s, c]]) + centre
    return Cluster(p, arrangement, xy)


def scene_mjcf(cluster: Cluster) -> str:
    """The scene's MJCF text: platform and cluster (the robot is composed in by robot.scenes)."""
    p = cluster.product
    bodies = []
    z = PLATFORM_TOP_M + p.height_m / 2 + 0.0005
    for name, (x, y) in zip(cluster.names, cluster.xy_m, strict=True):
        bodies.append(
            f'    <body name="{name}" pos="{x:.5f} {y:.5f} {z:.5f}">\n'
            f'      <freejoint name="{name}_joint"/>\n'
            f'      <geom name="{name}_geom" type="cylinder" size="{p.radius_m:.4f} '
            f'{p.height_m / 2:.4f}" mass="{p.mass_kg}" class="can"/>\n'
            "    </body>"
        )
    hx, hy, hz = PLATFORM_HALF_M
    base_hz = (PLATFORM_TOP_M - 2 * hz) / 2
    rgba = " ".join(f"{v:g}" for v in p.rgba)
    return f"""<!--
  bartop "warehouse" scene (APPLE), generated by robot/scenes/warehouse.py: a loading platform
  {PLATFORM_TOP_M} m high and a {cluster.arrangement} cluster of {len(cluster.xy_m)} {p.title}
  cans ({p.mass_kg * 1e3:.0f} g, diameter {p.diameter_m * 1e3:.0f} mm, {p.height_m * 1e3:.0f} mm
  tall). The robot is not in this file: robot.scenes composes it with its robot.
-->
<mujoco model="warehouse">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <default class="can">
      <geom condim="4" rgba="{rgba}"/>
    </default>
    <default class="env_visual">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>
  <worldbody>
    <light name="hall_light" pos="1 0 4" dir="0 0 -1" directional="true"
           castshadow="false" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="8 8 0.1" rgba="0.45 0.47 0.5 1"/>
    <body name="loading_platform" pos="{PLATFORM_XY_M[0]} {PLATFORM_XY_M[1]} 0">
      <geom name="platform_top" type="box" pos="0 0 {PLATFORM_TOP_M - hz}"
            size="{hx} {hy} {hz}" rgba="0.55 0.4 0.25 1"/>
      <geom name="platform_base" type="box" pos="0 0 {base_hz}"
            size="{hx - 0.02} {hy - 0.02} {base_hz}" class="env_visual" rgba="0.4 0.3 0.2 1"/>
    </body>
{chr(10).join(bodies)}
  </worldbody>
</mujoco>
"""


def _cache_dir() -> Path:
    d = Path(os.environ.get("BARTOP_SCENE_CACHE", Path(tempfile.gettempdir()) / "bartop-scenes"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def _write_once(text: str) -> Path:
    """The text as a file named by its hash (MjSpec reads files); written atomically, so
    parallel trials generating the same scene never read half a file."""
    path = _cache_dir() / f"warehouse-{hashlib.sha256(text.encode()).hexdigest()[:20]}.xml"
    if not path.exists():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path


def warehouse_scene(
    product: str = "coke", arrangement: str = "rect", seed: int | None = None
) -> SceneSpec:
    """The `warehouse` scene with one APPLE Table I scenario's cluster (see `draw_cluster`)."""
    cluster = draw_cluster(product, arrangement, seed)
    return SceneSpec(
        name="warehouse",
        mjcf=_write_once(scene_mjcf(cluster)),
        robot=APPLE,
        surfaces=("platform_top",),
        objects=cluster.names,
        description=(
            f"APPLE loading zone: a {arrangement} cluster of {len(cluster.names)} "
            f"{cluster.product.title} cans"
        ),
        reach_m=1.2,
        randomize_layout=False,  # the cluster stands as packed; the seed varies it here
    )


# The hall of scene_warehouse.xml (assets/warehouse_hall.xml): EUR pallets at the pickup zone
# at uncertain poses (APPLE II-A: +-0.3 m, +-10 deg), and the named zones navigation goes to.
PALLETS: tuple[str, ...] = ("pallet_a", "pallet_b")
PALLET_SPREAD_M = 0.3
PALLET_SPREAD_YAW_RAD = math.radians(10.0)
WAREHOUSE_ZONES: tuple[Zone, ...] = (
    Zone("loading", (0.0, 0.0, 0.0), (0.5, 0.5)),
    # The pickup zone's pose is where the forklift stands to dock (forks towards the pallets,
    # 1.4 m from them; the pallets themselves are not on the map, so a goal among them
    # would drive into them, and at their centre the fork tips touched the west wall);
    # the area spans the pallets and that standing place.
    Zone("pickup", (-7.5, -1.4, 0.0), (2.9, 2.6)),
    Zone("target", (0.5, -3.5, 0.0), (1.0, 1.0)),
)

WAREHOUSE = SceneSpec(
    name="warehouse",
    mjcf=ASSETS_DIR / "scene_warehouse.xml",
    robot=APPLE,
    surfaces=("platform_top",),
    objects=COKE_CANS + PALLETS,
    zones=WAREHOUSE_ZONES,
    floor_objects=tuple(FloorObject(p, PALLET_SPREAD_M, PALLET_SPREAD_YAW_RAD) for p in PALLETS),
    description="APPLE loading zone: a 3 x 4 cluster of Coke cans on a platform",
    reach_m=1.2,
    randomize_layout=False,  # the cluster stands as packed; warehouse_scene varies it per seed
)


# -- walking people (issue 20) -------------------------------------------------------------------
# The hall's free floor for walkers: inside the walls, clear of the racks, pillars, the loading
# platform, the AGV's start pose and the pickup zone's pallets (warehouse_hall.xml's geometry).
HALL_WALKER_AREA = WalkerArea(
    bounds=(-11.0, 4.0, -6.0, 6.0),
    keepouts=(
        (-9.0, -2.0, 4.35, 5.45),  # rack_north
        (-9.0, -2.0, -5.45, -4.35),  # rack_south
        (-4.4, -2.0, -0.5, 0.5),  # rack_island
        (1.8, 2.2, 3.8, 4.2),  # pillar_ne
        (1.8, 2.2, -4.2, -3.8),  # pillar_se
        (0.9, 1.5, -0.4, 0.4),  # loading_platform
        (-1.45, 0.85, -0.45, 0.45),  # the AGV at its start (forks to x -1.4)
        (-10.5, -8.7, -4.0, 1.2),  # the pickup zone with its pallets
    ),
    # Step-out routes: wait behind a rack (out of sight of an AGV in the aisle beyond it),
    # then walk round its end into the aisle.
    hides=(
        ((-3.2, 0.9), (-4.85, 0.9), (-4.85, -3.0)),  # behind the island, out at its west end
        ((-3.2, -0.9), (-4.85, -0.9), (-4.85, 3.0)),
        ((-1.5, -5.3), (-1.5, -2.8)),  # beside rack_south's east end, out northwards
        ((-1.5, 5.3), (-1.5, 2.8)),  # beside rack_north's east end, out southwards
        ((-9.5, 5.3), (-9.5, 2.5)),  # beside rack_north's west end
    ),
)
MAX_WALKERS = 12


def walker_names(n_walkers: int) -> tuple[str, ...]:
    return tuple(f"walker_{k}" for k in range(n_walkers))


def warehouse_with_walkers(n_walkers: int = 3, hall: bool = True) -> SceneSpec:
    """`WAREHOUSE` with `n_walkers` walking people (0: the plain `WAREHOUSE`): mocap bodies
    `walker_0...` in reflective vests, moved by the `walkers` fixture on routes drawn from the
    World's seed (`robot.fixtures.Walkers`; `world.fixtures["walkers"]` scripts them).

    `hall=False` leaves the hall out (walls, racks, pallets): an open floor around the
    loading platform, for sensor tests that need long clear lines of sight (the hall is 15 m
    long, and its rack island cuts every longer diagonal)."""
    if isinstance(n_walkers, bool) or not isinstance(n_walkers, int):
        raise UnknownNameError("walker count (an int)", n_walkers, [f"0..{MAX_WALKERS}"])
    if not 0 <= n_walkers <= MAX_WALKERS:
        raise UnknownNameError("walker count", n_walkers, [f"0..{MAX_WALKERS}"])
    if n_walkers == 0 and hall:
        return WAREHOUSE
    names = walker_names(n_walkers)
    base = WAREHOUSE.mjcf.read_text()
    include = '<include file="warehouse_hall.xml"/>'
    if include not in base or "<worldbody>" not in base:
        raise UnknownNameError("scene_warehouse.xml layout", "include/worldbody", [include])
    # Park each walker apart at first; the fixture places it on its route before step one.
    bodies = "\n".join(walker_mjcf(n, (3.0, -5.0 + k * 0.8)) for k, n in enumerate(names))
    hall_file = (ASSETS_DIR / "warehouse_hall.xml").resolve()
    hall_xml = f'<include file="{hall_file}"/>' if hall else ""
    text = base.replace(include, f"{hall_xml}\n{bodies}").replace(
        "<worldbody>",
        f"<asset>\n    {retroreflective_material_mjcf()}\n  </asset>\n  <worldbody>",
        1,
    )
    fixtures = WAREHOUSE.fixtures
    if names:
        fixtures = (
            *fixtures,
            FixtureSpec("walkers", make=lambda: Walkers(names, HALL_WALKER_AREA)),
        )
    where = "in the hall" if hall else "on an open floor (no hall)"
    return dataclasses.replace(
        WAREHOUSE,
        mjcf=_write_once(text),
        objects=WAREHOUSE.objects if hall else COKE_CANS,
        floor_objects=WAREHOUSE.floor_objects if hall else (),
        fixtures=fixtures,
        description=f"{WAREHOUSE.description}; {n_walkers} people walking {where}",
    )
