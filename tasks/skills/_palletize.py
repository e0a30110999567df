"""Palletizing leaves (APPLE IV, Fig. 7): the pallet's placement slots, the constraint sets of the
pick & place phases (extraction above a plane, transfer into a cylinder over the slot), the
compliant placement, the navigation steps shared with `dock_pallet`, and a phase clock.

Frames: slots are given in the base frame (x forward to the arm end, y left, the pallet on the
forks behind the arm at x < 0) and turned into the world through the base's joint state, as
the arm's own kinematics are. Blackboard entries: "slot" (the current slot's world xy [m]),
"placed" (the slots used so far, world xy), "held_offset_m" (the palm's height above the
held item's bottom, from the grasp).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from behaviors import Behavior
from robot import RobotState
from robot.grasping import (
    AxisCone,
    CartesianImpedance,
    Envelope,
    KinematicState,
    PlaneBand,
    RadialBand,
    ReactiveConfig,
    ReactiveController,
    scene_from_world,
)
from robot.manipulation import Command
from robot.navigation import (
    PALLET_HEIGHT_M,
    PalletDetection,
    detect_lifted_pallet,
    detect_pallet,
    fork_camera_points,
)

from .._context import TaskContext
from ._cluster import arm_limits
from ._controller import controller_leaf
from ._reactive import EnvelopeReach

TICK_S = 0.02

UP = np.array([0.0, 0.0, 1.0])
# EUR pallet on the forks (robot.navigation docks it with the fork root 2 cm short of the
# entry face): its centre 0.64 m behind the base origin. The deck top stands 22 mm over the
# forks' top face: over the pockets the deck boards (122..144 mm up the pallet) rest on them.
PALLET_CENTRE_X_M = -0.64
DECK_OVER_FORK_TOP_M = 0.022
FORK_HALF_THICKNESS_M = 0.025
# The fork tines in the base frame (assets/apple_robot.xml): from the root at x -0.2 back,
# centred at y +-0.285, 5 cm half-wide.
FORK_ROOT_X_M = -0.2
FORK_Y_M = 0.285
FORK_HALF_WIDTH_M = 0.05
LIFTED_Z_MIN_M = 0.112  # over a lifted pallet's bottom: its stringer and deck tops only
FORKS_BODY = "agv_forks"
ARM_BASE_BODY = "iiwa_base"
# Twelve slots on the pallet's near half, in the PALLET's frame (x toward the entry face, the
# robot), three rows of four, 15 cm apart: an open belt finger sweeps ~9 cm to the side
# of the item it lets go, so neighbours sit beyond that. No slot straight behind the arm: j1
# reaches +-170 deg, a slot at 180 deg is out of reach. Each row stands on one deck board, the
# can's whole base on it (x 0.32 on the 145 mm edge board, 0.17 on the 100 mm one, 0.02 on
# the centre one): a can straddling a board's edge or gap rests on two edges and tips or
# walks off as the AGV drives (seen: cans spun up to 21 rad/s, slid off and were flung).
SLOT_ROWS_X_M = (0.32, 0.17, 0.02)
SLOT_COLS_Y_M = (0.22, -0.22, 0.36, -0.36)
MAX_ITEMS = len(SLOT_ROWS_X_M) * len(SLOT_COLS_Y_M)
AXIS_CONE_DEG = 12.0
APPROACH_CONE_DEG = 20.0
TRANSFER_RADIUS_M = 0.015  # the cylinder over the slot the palm origin must enter
TRANSFER_BAND_M = 0.06  # its height band: from the item's bottom TRANSFER_LIFT_M over the deck
# The transfer ends low over the deck: from the swing (high, over everything) it comes down
# the cylinder, never across a placed item; a band as high as the placed items' tops folded
# the elbow into its 120 deg limit over the near row.
TRANSFER_LIFT_M = 0.04
CLEARANCE_M = 0.04  # the held item's bottom over its neighbours' tops when it is lifted out
# The held item's axis sits this far behind the palm origin along the approach axis after the
# pull-in (measured on Coke cans: 41-50 mm): the cylinder is centred that far beyond the slot.
HELD_BEHIND_PALM_M = 0.045


def pallet_slots(n: int) -> list[tuple[float, float]]:
    """The first `n` placement slots (pallet frame x, y [m]), nearest row first."""
    if not 1 <= n <= MAX_ITEMS:
        raise ValueError(f"items must be 1..{MAX_ITEMS}, got {n}")
    return [(x, y) for x in SLOT_ROWS_X_M for y in SLOT_COLS_Y_M][:n]


NOMINAL_PALLET_ON_FORKS = np.array([PALLET_CENTRE_X_M, 0.0, 0.0])


def slot_in_base(
    slot_pallet: tuple[float, float], pallet_base: NDArray[np.float64]
) -> tuple[float, float]:
    """A pallet-frame slot in the base frame, the pallet at `pallet_base` (x, y, yaw)."""
    c, s = math.cos(pallet_base[2]), math.sin(pallet_base[2])
    x, y = slot_pallet
    return (float(pallet_base[0] + c * x - s * y), float(pallet_base[1] + s * x + c * y))


def pallet_on_forks(ctx: TaskContext) -> PalletDetection | None:
    """The lifted pallet's pose in the base frame (x, y, yaw), seen by the fork camera: where
    the docking really left it on the forks (centimetres off the nominal pose), and where
    driving moved it since (a turn slid one 10 cm and turned it 9 deg, seen), so the slots
    land on the deck boards the task means. None when the camera does not see it."""
    pts = fork_camera_points(ctx.world)
    # The robot's own forks out first: their top faces stand level with the deck boards'
    # undersides, and the tips reach 36 cm past the pallet (a fit that took them for the
    # pallet slid it 4-14 cm out along the forks, seen).
    fork_top = ctx.world.body_pose(FORKS_BODY)[2, 3] + FORK_HALF_THICKNESS_M
    on_fork = (
        (pts[:, 0] < FORK_ROOT_X_M + 0.02)
        & (np.abs(np.abs(pts[:, 1]) - FORK_Y_M) < FORK_HALF_WIDTH_M + 0.02)
        & (pts[:, 2] < fork_top + 0.015)
    )
    pts, floor_z = pts[~on_fork], deck_top_z(ctx) - PALLET_HEIGHT_M
    # The outline first (unambiguous, to 1-4 cm: the far edge's last pixel row falls short),
    # then the boards' edges fitted from there, within half a board of it.
    outline = detect_lifted_pallet(pts, NOMINAL_PALLET_ON_FORKS, floor_z_m=floor_z)
    if outline is None:
        return None
    return detect_pallet(
        pts,
        outline.pose,
        search_radius_m=0.9,
        yaw_sweep_rad=math.radians(1.0),
        truncation_m=(0.03, 0.015),
        floor_z_m=floor_z,
        shift_sweep_m=0.02,
        z_min_m=LIFTED_Z_MIN_M,
    )


def base_to_world_xy(ctx: TaskContext, xy_base: tuple[float, float]) -> NDArray[np.float64]:
    x, y, yaw = ctx.world.true_base_pose()  # the base joints: the arm's own kinematics
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([x + c * xy_base[0] - s * xy_base[1], y + s * xy_base[0] + c * xy_base[1]])


def deck_top_z(ctx: TaskContext) -> float:
    """The deck's height [m] from the forks' height (the robot's own fork joint)."""
    return float(
        ctx.world.body_pose(FORKS_BODY)[2, 3] + FORK_HALF_THICKNESS_M + DECK_OVER_FORK_TOP_M
    )


def extraction_envelope(plane_z_m: float) -> Envelope:
    """Fig. 7 extraction: the palm origin above a plane, the wrap axis (palm x) vertical."""
    return Envelope(
        "extraction",
        (
            PlaneBand(UP.copy(), float(plane_z_m), np.inf, name="above_plane"),
            AxisCone(0, UP.copy(), math.radians(AXIS_CONE_DEG), symmetric=True, name="axis_cone"),
        ),
    )


def transfer_envelope(
    slot_xy_m: NDArray[np.float64], z_lo_m: float, approach_dir: NDArray[np.float64]
) -> Envelope:
    """Fig. 7 transfer: the palm origin in a vertical cylinder over the slot (the held item's
    axis over its centre), in a height band from `z_lo_m` up; the wrap axis vertical, the
    approach axis in a cone about the horizontal direction from the arm to the slot."""
    v = np.array([approach_dir[0], approach_dir[1], 0.0])
    v /= np.linalg.norm(v)
    c = np.array([slot_xy_m[0], slot_xy_m[1], 0.0]) + HELD_BEHIND_PALM_M * v
    return Envelope(
        "transfer",
        (
            RadialBand(c, UP.copy(), 0.0, TRANSFER_RADIUS_M, name="cylinder"),
            PlaneBand(UP.copy(), float(z_lo_m), float(z_lo_m) + TRANSFER_BAND_M, name="height"),
            AxisCone(0, UP.copy(), math.radians(AXIS_CONE_DEG), symmetric=True, name="axis_cone"),
            AxisCone(2, v, math.radians(APPROACH_CONE_DEG), name="approach_cone"),
        ),
        meta={"slot_x": float(slot_xy_m[0]), "slot_y": float(slot_xy_m[1])},
    )


def carry_configuration(ctx: TaskContext, slot_xy_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """The arm as it is, turned about j1 so the palm faces the slot from the arm's base: the
    bulk of the transfer, as one joint motion (a Cartesian path from the platform to the
    pallet would pass through the arm's own shoulder)."""
    w = ctx.world
    q = w.state().q_arm_rad.copy()
    o = w.body_pose(ARM_BASE_BODY)[:2, 3]
    palm = w.site_pose(w.robot_spec.ee_site)[:2, 3]
    d_az = math.atan2(*(slot_xy_m - o)[::-1]) - math.atan2(*(palm - o)[::-1])
    d_az = (d_az + math.pi) % (2 * math.pi) - math.pi
    lim, arm = w.limits, w.robot_spec.arm_slice
    q[0] = float(np.clip(q[0] + d_az, lim.q_lower[arm][0] + 0.02, lim.q_upper[arm][0] - 0.02))
    return q


def reach_over_pallet_skill(
    ctx: TaskContext,
    name: str,
    envelope: Callable[[], Envelope],
    deck_z_m: Callable[[], float],
    timeout_s: float,
) -> Behavior:
    """Reach an envelope over the pallet with the reactive stack of tasks. The World's obstacle
    scene takes the platform's top as the table plane the arm stays above; over the pallet the
    plane is the deck (`deck_z_m()`, read when the leaf starts). The goods and the pallet are
    not obstacles: the hand holds one, and the deck plane stands for the pallet."""

    def make() -> EnvelopeReach:
        w = ctx.world
        env = envelope()
        scene = replace(scene_from_world(w, exclude=w.objects), table_z_m=deck_z_m())
        ctl = ReactiveController(
            w.robot,
            env,
            arm_limits(ctx),
            scene=scene,
            q_ref_arm=w.state().q_arm_rad,
            config=ReactiveConfig(dt_s=TICK_S),
        )
        ctx.blackboard["envelope_segments"] = env.wire().tolist()
        return EnvelopeReach(ctl, env, timeout_s)

    def reached(reach: EnvelopeReach) -> bool:
        ctx.result[f"{name}_s"] = reach.reach_s
        return True

    return controller_leaf(ctx, name, make, timeout_s, on_done=reached, make_failure="unreachable")


class PlaceController:
    """Lower the tool frame straight down at `speed_m_s` with a soft vertical wrist (the
    servo's vertical stiffness scaled by `vertical_stiffness`), holding the start orientation
    (the cone on the wrap axis) and xy; done when the tool stops sinking (the item stands on
    the deck) or reaches `floor_z_m`."""

    def __init__(
        self,
        ctx: TaskContext,
        floor_z_m: float,
        vertical_stiffness: float = 0.1,
        speed_m_s: float = 0.08,
    ) -> None:
        self.w = ctx.world
        self.frame = self.w.robot_spec.ee_site
        T = self.w.site_pose(self.frame)
        self.xy0, self.R0 = T[:2, 3].copy(), T[:3, :3].copy()
        self.floor_z = float(floor_z_m)
        self.speed = speed_m_s
        self.imp = CartesianImpedance(vertical_stiffness, ((0.0, 0.0, 1.0),))
        self.done, self.failed, self.detail = False, None, ""
        self._z_hist: list[float] = []
        self.stopped_z_m: float | None = None

    def step(self, state: RobotState) -> Command:
        kin = KinematicState(self.w.robot, state.q_rad)
        fid = kin.frame_id(self.frame)
        R, p = kin.pose(fid)
        self._z_hist.append(float(p[2]))
        # Contact: over 0.2 s (10 ticks) the tool sank less than 2 mm while commanded down.
        if len(self._z_hist) > 10 and self._z_hist[-11] - p[2] < 0.002:
            self.done, self.stopped_z_m = True, float(p[2])
            return Command(None)
        if p[2] <= self.floor_z:
            self.done, self.stopped_z_m = True, float(p[2])
            return Command(None)
        v = np.array([*(3.0 * (self.xy0 - p[:2])), -self.speed])
        Re = self.R0 @ R.T
        w_err = 0.5 * np.array([Re[2, 1] - Re[1, 2], Re[0, 2] - Re[2, 0], Re[1, 0] - Re[0, 1]])
        J = kin.jacobian(fid)
        qd = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(6), np.concatenate([v, 2.0 * w_err]))
        vmax = self.w.limits.v_max[self.w.robot_spec.arm_slice]
        S = self.imp.stiffness_scale(kin)
        return Command(np.clip(qd, -0.5 * vmax, 0.5 * vmax), stiffness_scale=S)

    def status(self) -> str:
        z = self.w.site_pose(self.frame)[2, 3]
        return f"the tool frame is at {z:.3f} m, still sinking toward {self.floor_z:.3f} m"


def place_skill(
    ctx: TaskContext,
    contact_z_m: Callable[[], float],
    *,
    vertical_stiffness: float,
    max_early_m: float = 0.06,
    timeout_s: float = 8.0,
) -> Behavior:
    """Lower the held item onto the deck compliantly. `contact_z_m()` (read when the leaf
    starts) is the palm height where the item's bottom meets the deck if it sits in the hand
    as grasped; stopping more than `max_early_m` above it means the item landed on something
    else (reason ``misplaced``: an item's top is 13-17 cm up). Items slip down in the hand by
    up to ~3 cm between grasp and placement (measured), hence the margin."""
    expect: dict[str, float] = {}

    def make() -> PlaceController:
        expect["z"] = contact_z_m()
        return PlaceController(ctx, expect["z"] - 0.02, vertical_stiffness)

    def landed(ctl: PlaceController) -> bool:
        assert ctl.stopped_z_m is not None
        ctx.result.setdefault("place_stop_above_expected_mm", []).append(
            round(1e3 * (ctl.stopped_z_m - expect["z"]), 1)
        )
        if ctl.stopped_z_m > expect["z"] + max_early_m:
            return ctx.fail(
                "misplaced",
                f"place: the item stopped {1e3 * (ctl.stopped_z_m - expect['z']):.0f} mm above "
                "the deck (it landed on something)",
            )
        return True

    return controller_leaf(ctx, "place", make, timeout_s, phase="grasp", on_done=landed)


# -- the flow's clock ---------------------------------------------------------------------------
@dataclass
class PhaseClock:
    """Simulated (and wall) seconds per flow phase: `mark(phase)` leaves close the running
    phase and open the next; a phase marked again accumulates. `items` holds one pick time
    per item (from its `mark_item` to the next mark)."""

    ctx: TaskContext
    sim_s: dict[str, float] = field(default_factory=dict)
    wall_s: dict[str, float] = field(default_factory=dict)
    items: list[float] = field(default_factory=list)
    _open: tuple[str, float, float] | None = None

    def _close(self) -> None:
        if self._open is None:
            return
        name, t0, w0 = self._open
        dt, dw = self.ctx.world.now() - t0, time.perf_counter() - w0
        if name == "pick":
            self.items.append(dt)
        self.sim_s[name] = self.sim_s.get(name, 0.0) + dt
        self.wall_s[name] = self.wall_s.get(name, 0.0) + dw
        self._open = None

    def mark(self, phase: str) -> Behavior:
        def run() -> bool:
            self._close()
            # The times so far in the result: a run that fails later still reports them.
            self.ctx.result.update(self._times())
            if phase != "end":
                self._open = (phase, self.ctx.world.now(), time.perf_counter())
            return True

        return Behavior(run, name=f"clock_{phase}")

    def summary(self) -> dict[str, Any]:
        self._close()
        return self._times()

    def _times(self) -> dict[str, Any]:
        out: dict[str, Any] = {f"t_{k}_s": round(v, 3) for k, v in self.sim_s.items()}
        out["t_pick_s"] = [round(t, 3) for t in self.items]
        return out
