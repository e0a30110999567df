"""Per-object grasp strategies: where the hand goes relative to the localised object, how it
lands, how the fingers are spread and closed, and how hard they squeeze.

Hand geometry (robot/assets/arms_robot.xml): palm z out of the palm, x toward finger 3; the
fingers close in the palm's x-z plane; open fingers point straight out, their tips
`FINGER_REACH_M` beyond the palm face, 0.093 m apart between the inner tip surfaces. A top
grasp has the palm facing down, so the fingers land on the table (compliant finger placement)
and sweep along it while closing (compliant grasping) — caging small objects. Objects with a
handle are held by the handle; the pelican case's handle is on its side: the hand comes down
over the bar with finger 3 in the 30 mm bar-shell gap and fingers 1-2 outside, closes around
the bar; the distal links tuck under the bar against the shell, so the case stays level.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from .._scene import compile_scene
from .._spatial import FloatArray, make_transform
from .._spec import SceneSpec
from ..scenes.bench import HAMMER_GRIP_OBJ_M, PELICAN_HANDLE_OBJ_M

if TYPE_CHECKING:
    from .._world import World

FINGER_REACH_M = 0.135  # palm face to the open fingertips' ends
Landing = Literal["table", "object", "none"]


@dataclass(frozen=True)
class GraspStrategy:
    """How to grasp one object.

    `offset_obj_m`: grasp point (x, y) in the object frame (the handle, or near the centre of
    mass); `hand_yaw_obj_rad`: the palm x axis (toward finger 3) relative to the object's x in
    the table plane; `landing`: what the fingertips are brought down onto ("table": the
    support; "object": a surface of the object, e.g. the floodlight housing under its handle;
    "none": the hand goes straight to `palm_height_m` above the table); `side`: approach
    horizontally (palm facing the object's +y side) instead of from above.
    """

    name: str
    offset_obj_m: tuple[float, float] = (0.0, 0.0)
    hand_yaw_obj_rad: float = np.pi / 2
    spread_rad: float = 0.0
    torque_scale: float = 1.0
    landing: Landing = "table"
    palm_height_m: float = 0.0  # for landing "none"/side: palm centre height above the table
    prox_max_rad: tuple[float, float, float] = (2.44, 2.44, 2.44)
    pre_close_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    side: bool = False
    side_standoff_m: float = 0.0  # side: palm distance outside the handle axis
    land_z_m: float = 0.0  # landing "object": height of the landed-on surface above the table
    keep_contact: bool = True  # compliant grasping: tips kept on the support while closing
    hover_m: float = 0.06  # pre-grasp: fingertips this far above what they land on
    lift_m: float = 0.10
    flip_ok: bool = True  # the yaw may turn by pi (False: finger 3 must be on one side)
    close_rate_rad_s: float = 1.5  # how fast the fingers close (slower: a gentler first touch)
    plan_ignores_object: bool = True  # the approach planner may touch the object (False: not)
    yaw_free: bool = False  # round about its vertical axis: any hand yaw grasps it alike
    release_sink_m: float = 0.0  # after touch-down, lower the hand this much before opening
    release_open_rad_s: float = 1.0  # how fast the fingers open at release
    note: str = ""

    @property
    def yaw_flips(self) -> bool:
        """The hand may take the grasp turned by pi about the vertical (a two-sided pinch from
        above; not a tripod spread, a side grasp or a finger-3-on-one-side hook)."""
        return self.flip_ok and self.spread_rad == 0.0 and not self.side


STRATEGIES: dict[str, GraspStrategy] = {
    s.name: s
    for s in (
        GraspStrategy("rock", note="pinch across its 8 cm width, tips on the table"),
        GraspStrategy("maglite", offset_obj_m=(-0.02, 0.0), note="across the barrel"),
        GraspStrategy(
            "ball",
            spread_rad=np.pi / 3,
            torque_scale=0.6,
            yaw_free=True,
            release_open_rad_s=0.4,
            note="tripod cage under the equator",
        ),
        GraspStrategy("radio", note="across its 6 cm width"),
        GraspStrategy(
            "screwdriver",
            offset_obj_m=(-0.035, 0.0),
            torque_scale=0.5,
            close_rate_rad_s=0.8,
            note="the handle at the CoM; soft slow close (a hard pinch squirts it out)",
        ),
        GraspStrategy(
            "hammer", offset_obj_m=HAMMER_GRIP_OBJ_M, note="the handle next to the head (CoM)"
        ),
        GraspStrategy("shovel", offset_obj_m=(-0.04, 0.0), note="the shaft at the CoM"),
        GraspStrategy(
            "pelican_case",
            offset_obj_m=PELICAN_HANDLE_OBJ_M,
            hand_yaw_obj_rad=np.pi / 2,
            landing="none",
            palm_height_m=0.150,
            keep_contact=False,
            flip_ok=False,
            hover_m=0.12,
            plan_ignores_object=False,
            prox_max_rad=(2.0, 2.0, 1.6),
            release_sink_m=0.015,
            note="top hook: finger 3 down the bar-shell gap, fingers 1-2 outside",
        ),
        GraspStrategy(
            "floodlight",
            landing="object",
            land_z_m=0.141,
            keep_contact=False,
            # Just past the bar: a hook the bar hangs on. Squeezing on to 1.65-2.2 rad pulled the
            # bar up into the palm with the fingers wrapped flat under it; then they could not
            # open without lifting it (realistic, 16 trials: 15 at 0.8 and 1.0, 13 at 1.2).
            prox_max_rad=(1.0, 1.0, 1.0),
            release_sink_m=0.02,
            note="top handle: tips land on the housing, hook under the bar",
        ),
        GraspStrategy(
            "door_key",
            hand_yaw_obj_rad=np.pi / 2,
            # The blade's side is fixed (tool +y): the turn in the lock is reachable with the
            # palm up under the lock, which takes the blade on that side (tasks/unlock_door.py).
            flip_ok=False,
            # A pinch, not a squeeze: curling on toward a full close tucked the tips under
            # the 25 mm bow and rolled the key (as the handset's grip did).
            prox_max_rad=(1.2, 1.2, 1.2),
            # Landing with the fingers curled in a little (tips ~2 cm closer each side, still
            # ~6 mm clear of the bow): wide open, a finger came down on the phone or its
            # handset lying a few cm from the key and the pinch closed in the air above it
            # (realistic bench seeds 8090982684050577574, 6044448993046831821).
            pre_close_rad=(0.15, 0.15, 0.15),
            note="pinch across the bow's 40 mm width (finger 3 against 1-2), tips on the table",
        ),
    )
}


def strategy_for(name: str) -> GraspStrategy:
    if name not in STRATEGIES:
        raise KeyError(f"no grasp strategy for {name!r}; known: {', '.join(STRATEGIES)}")
    return STRATEGIES[name]


def _yaw_of(T_world_object: FloatArray) -> float:
    R = np.asarray(T_world_object)[:3, :3]
    return float(np.arctan2(R[1, 0], R[0, 0]))


def top_hand_rotation(yaw_rad: float) -> FloatArray:
    """Palm facing down (z = −world z), palm x at `yaw_rad` in the table plane."""
    x = np.array([np.cos(yaw_rad), np.sin(yaw_rad), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    return np.column_stack([x, np.cross(z, x), z])


def grasp_frame(
    strategy: GraspStrategy,
    T_world_object: FloatArray,
    table_height_m: float,
    object_height_m: float,
    reference_yaw_rad: float | None = None,
) -> tuple[FloatArray, FloatArray]:
    """(T_pre, T_grasp): the pre-grasp tool pose and where the primitive should end up.

    For a top grasp T_grasp has the fingertips on the landing surface (the landing primitive
    finds the real one); T_pre is `hover_m` above it. The yaw is the strategy's, flipped by π
    when that brings it closer to `reference_yaw_rad` (the hand is symmetric enough for most
    objects, and the wrist turns less).
    """
    T = np.asarray(T_world_object, dtype=float)
    yaw_obj = _yaw_of(T)
    c, s = np.cos(yaw_obj), np.sin(yaw_obj)
    ox, oy = strategy.offset_obj_m
    p = T[:3, 3] + np.array([c * ox - s * oy, s * ox + c * oy, 0.0])
    if strategy.side:
        # Palm faces the object's +y side (tool z = object +y), finger 3 down (tool x = −z).
        zt = np.array([-s, c, 0.0])
        xt = np.array([0.0, 0.0, -1.0])
        R = np.column_stack([xt, np.cross(zt, xt), zt])
        h = table_height_m + strategy.palm_height_m if strategy.palm_height_m else p[2]
        o = np.array([p[0], p[1], h]) - zt * (FINGER_REACH_M - 0.012)
        T_grasp = make_transform(R, o)
        T_pre = make_transform(R, o - zt * strategy.hover_m)
        return T_pre, T_grasp
    yaw = yaw_obj + strategy.hand_yaw_obj_rad
    if reference_yaw_rad is not None and strategy.yaw_flips:
        d = np.angle(np.exp(1j * (yaw - reference_yaw_rad)))
        if abs(d) > np.pi / 2:
            yaw += np.pi
    R = top_hand_rotation(yaw)
    if strategy.landing == "table":
        z_land = table_height_m
    elif strategy.landing == "object":
        z_land = table_height_m + strategy.land_z_m
    else:
        z_land = table_height_m + strategy.palm_height_m - FINGER_REACH_M
    o = np.array([p[0], p[1], z_land + FINGER_REACH_M])
    T_grasp = make_transform(R, o)
    T_pre = make_transform(R, o + np.array([0.0, 0.0, strategy.hover_m]))
    return T_pre, T_grasp


@functools.cache
def _nominal_masses_kg(scene: SceneSpec) -> dict[str, float]:
    model = compile_scene(scene)
    return {model.body(i).name: float(model.body_mass[i]) for i in range(model.nbody)}


def object_mass_kg(world: World, name: str, default: float = 0.5) -> float:
    """The nominal mass of a scene body [kg], from the scene's MJCF: what the robot is told
    about its objects. Never this episode's mass (the realism preset perturbs it by ±10 %):
    strategies see nominal values only."""
    return _nominal_masses_kg(world.scene_spec).get(name, default)
