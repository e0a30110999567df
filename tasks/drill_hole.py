"""Task `drill_hole` (ARM-S Table I, drill hole: 90 % of 38): capture the drill by the Fig. 8
guarded moves, squeeze its trigger until it *sounds* fast, drill 2 cm into the lumber at the
red dot, withdraw, put the drill back down.

Tree::

    check_request
    & (Announce(find_drill, "Search for the drill") * (move_to_ready * open_hand))
    & Announce(look_at(lumber) & find_red_dot, "Looking for the red dot")
    & plan_capture & Announce(plan_to(pre-capture) & execute, "Caution, moving arm")
    & Announce(capture, "Capturing the drill")     touch shaft, touch sides, touch base, capture
    & Announce(lift & check_held, "Lifting the drill")
    & Announce(plan_to(above the dot) & execute & down_to_dot, "Bringing the drill over ...")
    & Announce(Loop(squeeze & settle & hear("high") & hear("high"), max_squeezes)
               | no_high_speed,
               "Squeezing the trigger")
    & Announce(drill, "Drilling")                        guarded touch, then fed 2 cm by force
    & Announce(withdraw & release_trigger, "Withdrawing the bit")
    & Announce(plan_to(over the drill's place) & execute & put_down & open & back_off,
               "Putting the drill down")
    & judge

The trigger: finger 1 lies on it after the capture; each squeeze moves finger 1's servo
target a step further (robot.manipulation.TriggerSqueeze), and after each the drill is heard
(`hear_drill_speed`, expect "high"): as in the paper, the sound classifier is the *only*
signal that the trigger is pulled far enough — the task never reads the trigger's travel or
the chuck speed. Not heard high after `max_squeezes`: ``no_high_speed``, and the bit is never
pressed.

Where the arm starts each guarded sequence (the capture, the press, the put-down): an IK
solution from which the sequence's straight moves rehearse on the arm's kinematics clear of
the joint limits and of the scene (robot.manipulation.rehearsed_configuration), planned to
in joint space. IK poses for a move's start and end alone did not make the move possible:
from natural_ik's start the capture's approach ran joint 5 into its stop (a third of the
ideal seeds), or an elbow held low swept the flashlight.

The hole's depth as the task knows it: the hand's advance below the point where the bit first
touched the wood (DrillPress: the wrist F/T feels the touch; its kinematics measure the
advance). The bit's tip in the hand frame comes from the capture's two felt contacts (the palm
on the grip's back, finger 2 on the battery) and the drill's model.

Where things are: the drill from `detect_objects` (depth) or its true pose
(`localize="ground_truth"`); the red dot from `robot.perception.find_red_dot` on the head
camera's RGB and depth, the neck first aimed at the (fixed) lumber block (needs GL
rendering), or the dot's true site (`find_dot="ground_truth"`, for tests without GL). The
camera's dot is not used as it lands in the world: the head camera's extrinsics are off by ~1
cm and 0.5 deg (realistic preset), up to 19 mm at the dot. The block's top face is found in
the same depth image (`block_top_centre`) and the dot placed at its measured offset from that
centre on the block's known top (the block is fixed, as the table is): the error is common to
both and cancels (2-3 mm left, measured on 7 seeds; without it a third of realistic trials
were ``off_dot``). If the face is not seen the camera's dot is used (`dot_reference`).

Judged on ground truth (the drill fixture's state): success is a hole ≥ `HOLE_DEPTH_M` deep
whose entry lies within `ON_DOT_M` of the dot's centre, the drill not stalled, and the drill
put back standing on the table. Failure reasons:

- ``not_found``: no drill or dot in the scene, or not localised;
- ``unreachable``: no arm pose for the capture or over the dot;
- ``planning_failed``, ``goal_in_collision``, ``start_in_collision``, ``collision`` ...: the
  planner's own;
- ``capture_failed``: a Fig. 8 step found no grip, no base, or closed on nothing;
- ``dropped``: the drill left the hand, the put-down found no table under it, or it was not
  put back standing on the table;
- ``no_high_speed``: the drill was never heard at high speed (the bit is then never pressed);
- ``no_contact``: the bit touched nothing where the dot should be;
- ``stalled``: the bit stopped cutting before 2 cm (it bound in its hole, or did not bite);
- ``off_dot``: the hole's entry is more than 1 cm from the dot's centre;
- ``shallow``: the hole is less than 2 cm deep;
- ``timeout``, ``estop``, ``invalid_target``.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Literal

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, Loop, Node
from robot import Intrinsics, RobotState, make_transform, quat_wxyz_to_matrix
from robot.manipulation import (
    SENSOR_TO_TOOL_M,
    Command,
    CompliantPress,
    DrillCapture,
    DrillPress,
    HandCommand,
    LinearMove,
    Rehearsal,
    TriggerSqueeze,
    rehearsed_configuration,
)
from robot.perception import Localization, PerceptionError, find_red_dot
from robot.planning import ResolvedRate, arm_chain

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .detect_objects import DetectObjectsParams
from .detect_objects import build as build_detect
from .skills import (
    controller_leaf,
    execute,
    hear_drill_speed_skill,
    look_at_skill,
    move_joints_skill,
    plan_to,
)
from .skills._audio import WINDOW_S

DRILL, LUMBER = "drill", "lumber"
DRILL_BODIES = (DRILL, "drill_trigger", "drill_chuck")  # what the planner ignores once held
DOT_SITE = "lumber_dot_site"
LUMBER_HALF_HEIGHT_M = 0.0445  # the block's top face over its frame (drill.xml)
HOLE_DEPTH_M = 0.02  # the judge: the hole at least this deep ...
ON_DOT_M = 0.01  # ... entering within this of the dot's centre
# The drill's geometry in its own frame (robot/assets/fixtures/drill.xml): what the robot is
# told, as it is told the object models.
BACK_X_M = -0.0175  # the flat back (battery, grip, housing) the palm lies on
APPROACH_Z_M = 0.11  # palm centre height over the drill's base for the approach
BATTERY_TOP_Z_M = 0.06
BIT_TIP_M = np.array([0.19, 0.0, 0.192])
# The hand (arms_robot.xml): finger 2's axis lies 0.025 m below the palm centre, radius 9.5 mm.
F2_BELOW_PALM_M = 0.025 + 0.0095
STANDOFF_M = 0.14  # the pre-capture pose: the palm this far behind the grip (open fingertips clear)
GUARD_M = 0.03  # the approach slows this far short of the perceived grip
LIFT_M = 0.12
LIFT_SPEED_M_S = 0.02  # see `lift`
HOVER_M = 0.03  # the bit tip this far above the dot before the press
ABOVE_DOT_M = 0.12  # the planned transfer ends this far above the hover (see `transfer`)
NEAR_M = 0.01  # a planned move ending this close to its goal (a loaded arm's sag) arrived
WITHDRAW_M = 0.10  # the withdrawal lifts the hand this far over the hover pose
DOWN_BELOW_M = 0.015  # the put-down lowers the drill to this far above its place, then guards
HELD_N = 4.0  # a held drill weighs ~9 N on the wrist: less than this is a dropped one
OPEN = HandCommand(np.zeros(3), 0.0)
MOVE_TIMEOUT_S = 8.0
CAPTURE_TIMEOUT_S = 35.0
DRILL_TIMEOUT_S = 25.0
SETTLE_S = 0.35  # after a squeeze step: the finger's servo and the motor's spin-up
# Trigger steps squeezed past the first heard high: the press loads the motor (its speed droops
# ~10 % at 25 N), and a trigger just past the band's edge fell out of high under the push and
# only rubbed (seed 6515356438699838780: 27 mm fed, no hole).
HIGH_MARGIN_STEPS = 2
UPRIGHT_COS = float(np.cos(np.deg2rad(25.0)))
BLOCK_ROI_M = np.array(
    [0.11, 0.055]
)  # the red dot is looked for this close (xy) to the block's top centre ...
BLOCK_TOP_TOL_M = 0.06  # ... and at its top's height
# Measuring the dot against the block's top face in the same image (block_top_centre):
BLOCK_HALF_XY_M = np.array([0.10, 0.0445])  # the top face's half extents (drill.xml)
BLOCK_SEARCH_M = 0.03  # the face is looked for this far beyond its known place (calibration)
BLOCK_REFINE_M = 0.012  # ... and then this far beyond where the first look found it
TOP_BAND_M = (
    0.009  # points this close to the face's height (70th percentile) are the face (3 mm noise)
)
EDGE_BIN_M = 0.002  # the face's edges from its points' histogram (_face_edges)
EDGE_PLATEAU_M = 0.03
MIN_TOP_POINTS = 200
TOP_PERCENTILE = 70.0  # the face's height: most points near the block are on its top


class DrillHoleParams(Params):
    localize: Literal["perception", "ground_truth"] = Field(
        "perception", description="where the drill's pose comes from (ground_truth: tests)"
    )
    find_dot: Literal["camera", "ground_truth"] = Field(
        "camera",
        description="where the red dot comes from: the head camera's RGB + depth (needs GL "
        "rendering), or its true site (tests without GL)",
    )
    depth_m: float = Field(
        0.028,
        ge=0.02,
        le=0.04,
        description="how far the hand feeds the bit past its first touch [m] (2 cm + margin for "
        "the grasp's give under the push: 3-5 mm measured)",
    )
    press_force_N: float = Field(
        25.0, ge=15.0, le=40.0, description="axial push while drilling [N]"
    )
    squeeze_step_rad: float = Field(
        0.05, ge=0.01, le=0.15, description="finger 1's pull on the trigger per step [rad]"
    )
    max_squeezes: int = Field(
        20, ge=1, le=30, description="trigger steps tried before no_high_speed"
    )
    listen_s: float = Field(
        WINDOW_S, ge=WINDOW_S, le=2.0, description="listening window after each squeeze [s]"
    )


def on_block(
    rgb: np.ndarray, depth: np.ndarray, K: Intrinsics, T_world_cam: np.ndarray, top_m: np.ndarray
) -> np.ndarray:
    """The image with everything but the block's top face greyed out (other red things in the
    scene, the flashlight's button, are not the dot): pixels whose depth point lies within
    `BLOCK_ROI_M` of the top's centre in xy and `BLOCK_TOP_TOL_M` of its height."""
    v, u = np.mgrid[0 : K.height, 0 : K.width]
    z = np.asarray(depth, dtype=float)
    p_cam = np.stack([(u - K.cx) / K.f_px * z, -(v - K.cy) / K.f_px * z, -z], axis=-1)
    p = p_cam @ T_world_cam[:3, :3].T + T_world_cam[:3, 3]
    keep = np.all(np.abs(p[..., :2] - top_m[:2]) < BLOCK_ROI_M, axis=-1)
    keep &= np.abs(p[..., 2] - top_m[2]) < BLOCK_TOP_TOL_M
    keep |= ~np.isfinite(z)  # no depth: not known to be elsewhere (the detector needs depth)
    out = np.asarray(rgb).copy()
    out[~keep] = 128
    return out


def block_top_centre(
    depth: np.ndarray, K: Intrinsics, T_world_cam: np.ndarray, T_world_block: np.ndarray
) -> np.ndarray:
    """The block's top-face centre as the camera sees it, in the camera's *believed* world
    frame (the same frame the dot is measured in, so the extrinsic error cancels in their
    difference). The depth points near the block's known pose (`BLOCK_SEARCH_M` beyond its
    top's half extents, above its mid-height) whose height lies within `TOP_BAND_M` of the
    face's height (`TOP_PERCENTILE`) are the top face; its centre is the middle of their edges
    (`_face_edges`) along the block's axes, found twice, the second time in a window re-centred
    on the first (the error may shift the face past the first window). A vertical
    side face seen at the edge adds points at the edge's xy only, not beyond it."""
    v, u = np.mgrid[0 : K.height, 0 : K.width]
    z = np.asarray(depth, dtype=float)
    ok = np.isfinite(z) & (z > 0)
    zc = z[ok]
    p_cam = np.stack([(u[ok] - K.cx) / K.f_px * zc, -(v[ok] - K.cy) / K.f_px * zc, -zc], axis=-1)
    p = p_cam @ T_world_cam[:3, :3].T + T_world_cam[:3, 3]
    R_b, c_b = T_world_block[:3, :3], T_world_block[:3, 3]
    local = (p - c_b) @ R_b  # block frame: x along its length, z up
    centre = np.zeros(2)
    margin = BLOCK_SEARCH_M
    top_z = LUMBER_HALF_HEIGHT_M
    for _ in range(2):
        near = np.all(np.abs(local[:, :2] - centre) < BLOCK_HALF_XY_M + margin, axis=1)
        near &= (local[:, 2] > 0.0) & (local[:, 2] < LUMBER_HALF_HEIGHT_M + BLOCK_SEARCH_M)
        if np.count_nonzero(near) < MIN_TOP_POINTS:
            raise PerceptionError(
                "no_depth", f"the block's top: {np.count_nonzero(near)} depth points"
            )
        top_z = float(np.percentile(local[near, 2], TOP_PERCENTILE))
        top = near & (np.abs(local[:, 2] - top_z) < TOP_BAND_M)
        if np.count_nonzero(top) < MIN_TOP_POINTS:
            raise PerceptionError(
                "no_depth", f"the block's top: {np.count_nonzero(top)} face points"
            )
        lo_hi = [_face_edges(local[top, k], centre[k], BLOCK_HALF_XY_M[k] + margin) for k in (0, 1)]
        lo, hi = np.array([e[0] for e in lo_hi]), np.array([e[1] for e in lo_hi])
        centre, margin = (lo + hi) / 2.0, BLOCK_REFINE_M
    return np.asarray(R_b @ np.array([centre[0], centre[1], top_z]) + c_b)


def _face_edges(x: np.ndarray, c: float, half: float) -> tuple[float, float]:
    """Where a face's points along one axis begin and end: the first and last crossing of half
    the count of the face's own points next to each edge (`EDGE_BIN_M` bins; the plateau is
    the mean of the bins `EDGE_PLATEAU_M` inward). Density-independent: the face's near part
    shows more pixels per metre than its far part, so percentiles of the points would pull
    the centre toward the camera (~2 mm measured); depth noise smears both edges alike."""
    edges = np.arange(c - half, c + half + EDGE_BIN_M, EDGE_BIN_M)
    counts, _ = np.histogram(x, edges)
    mid = (edges[:-1] + edges[1:]) / 2.0
    filled = np.flatnonzero(counts >= 0.2 * np.median(counts[counts > 0]))
    i0, i1 = int(filled[0]), int(filled[-1])
    n_in = max(1, round(EDGE_PLATEAU_M / EDGE_BIN_M))

    def crossing(order: np.ndarray) -> float:
        plateau = float(np.mean(counts[order[n_in // 2 : n_in]]))
        for j in range(1, len(order)):
            a, b = counts[order[j - 1]], counts[order[j]]
            if b >= 0.5 * plateau:
                t = (0.5 * plateau - a) / max(b - a, 1e-9) if a < 0.5 * plateau else 0.0
                return float(mid[order[j - 1]] + t * (mid[order[j]] - mid[order[j - 1]]))
        return float(mid[order[0]])

    start = max(i0 - 3, 0)
    stop = min(i1 + 3, len(counts) - 1)
    lo = crossing(np.arange(start, stop + 1))
    hi = crossing(np.arange(stop, start - 1, -1))
    return lo, hi


def _why(r: Rehearsal | None) -> str:
    """Why no configuration passed its rehearsal, for a failure's detail."""
    if r is None:
        return " (no collision-free IK solution)"
    return (
        f" (best rehearsal: {r.margin_rad:.2f} rad from a joint limit, "
        f"{r.off_line_m * 1e3:.1f} mm off its line)"
    )


class _Renamed:
    """A primitive whose failures this task reports under one reason of its own list (the
    primitive's own reason stays in the detail)."""

    def __init__(self, prim: DrillCapture | CompliantPress, reason: str) -> None:
        self.prim, self.reason = prim, reason
        self.failed: str | None = None
        self.detail = ""

    @property
    def done(self) -> bool:
        return self.prim.done

    def step(self, state: RobotState) -> Command:
        cmd = self.prim.step(state)
        if self.prim.failed:
            self.failed = self.reason
            self.detail = f"{self.prim.failed}: {self.prim.detail}"
        return cmd

    def status(self) -> str:
        return self.prim.status()


def _rr(ctx: TaskContext) -> ResolvedRate:
    return ResolvedRate(arm_chain(ctx.world))


def capture_rotation(approach_world: np.ndarray) -> np.ndarray:
    """The tool rotation for the capture: z (out of the palm) along the approach, y up (finger
    1 above finger 2), x = y × z."""
    z = np.array([approach_world[0], approach_world[1], 0.0])
    z /= np.linalg.norm(z)
    y = np.array([0.0, 0.0, 1.0])
    x = np.cross(y, z)
    return np.column_stack([x, y, z])


def drill_rotation(R_capture: np.ndarray) -> np.ndarray:
    """The captured hand turned a quarter about its x: the palm (and the bit) points down."""
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    return R_capture @ Rx


def build(p: DrillHoleParams, ctx: TaskContext) -> Node:
    world, bb = ctx.world, ctx.blackboard
    run: dict[str, object] = {}

    def check_request() -> bool:
        if DRILL not in world.objects or DRILL not in world.fixtures:
            return ctx.fail("not_found", f"scene {world.scene!r} has no drill")
        run["t0_s"] = world.now()
        run["start_pos"] = world.object_pose(DRILL)[0]
        return True

    # -- perception ---------------------------------------------------------------------------
    def drill_truth() -> bool:
        with ctx.phase("perception"):
            pos, quat = world.object_pose(DRILL)
            bb["localizations"] = {
                DRILL: Localization(
                    DRILL, make_transform(quat_wxyz_to_matrix(quat), pos), 1.0, 1.0, 0.0
                )
            }
        return True

    if p.localize == "perception":
        find_drill: Node = build_detect(
            DetectObjectsParams.model_construct(survey=True, objects=[DRILL], tolerance_m=0.2),
            ctx,
        )
    else:
        find_drill = Behavior(drill_truth, name=f"localize({DRILL})")

    def find_dot() -> bool:
        with ctx.phase("perception"):
            if p.find_dot == "ground_truth":
                bb["dot_world"] = world.site_pose(DOT_SITE)[:3, 3].copy()
                return True
            if not world.gl_available:
                return ctx.fail("not_found", "the red dot needs the RGB camera (no GL rendering)")
            cam = "head_rgb"
            assert world.cameras is not None
            rgb, depth = world.render_rgb(cam), world.depth_image(cam)
            K, T_cam = world.cameras.intrinsics(cam), world.T_world_camera(cam)
            try:
                dot = find_red_dot(on_block(rgb, depth, K, T_cam, lumber_top), depth, K, T_cam)
            except PerceptionError as exc:
                return ctx.fail("not_found", f"red dot: {exc}")
            dot_seen = np.asarray(dot.point_world_m, dtype=float)
            T_block = world.body_pose(LUMBER)
            true_dot = world.site_pose(DOT_SITE)[:3, 3]
            ctx.result["dot_error_camera_mm"] = float(np.linalg.norm(dot_seen - true_dot) * 1e3)
            try:
                top_seen = block_top_centre(depth, K, T_cam, T_block)
            except PerceptionError as exc:  # the dot as the camera places it, error and all
                ctx.result["dot_reference"] = f"camera ({exc})"
                bb["dot_world"] = dot_seen
            else:
                # The dot's offset from the block's top centre, both seen in one image: the
                # head camera's extrinsic error cancels; the block's place is known (fixed).
                top_known = T_block[:3, :3] @ np.array([0.0, 0.0, LUMBER_HALF_HEIGHT_M])
                top_known = top_known + T_block[:3, 3]
                offset = dot_seen - top_seen
                ctx.result["dot_reference"] = "block"
                ctx.result["dot_offset_on_block_mm"] = np.round(offset[:2] * 1e3, 1).tolist()
                bb["dot_world"] = np.array([*(top_known[:2] + offset[:2]), top_known[2]])
        ctx.result["dot_error_mm"] = float(
            np.linalg.norm(bb["dot_world"] - world.site_pose(DOT_SITE)[:3, 3]) * 1e3
        )
        return True

    # -- the capture ----------------------------------------------------------------------------
    def plan_capture() -> bool:
        with ctx.phase("planning"):
            locs = bb.get("localizations", {})
            if DRILL not in locs:
                return ctx.fail("not_found", "the drill was not localised")
            T = np.asarray(locs[DRILL].T_world_object, dtype=float)
            if T[2, 2] < UPRIGHT_COS:
                return ctx.fail("not_found", "the drill was localised lying down")
            a = T[:3, 0].copy()
            a[2] = 0.0
            a /= np.linalg.norm(a)
            R = capture_rotation(a)
            # Ground truth for the record (never used): how far perception put the drill off.
            pos, quat = world.object_pose(DRILL)
            x_true = quat_wxyz_to_matrix(quat)[:3, 0]
            ctx.result["drill_error_mm"] = np.round((T[:3, 3] - pos) * 1e3, 1).tolist()
            yaw_err = np.arctan2(a[1], a[0]) - np.arctan2(x_true[1], x_true[0])
            ctx.result["drill_yaw_error_deg"] = round(
                float(np.degrees(np.angle(np.exp(1j * yaw_err)))), 2
            )
            p_back = T[:3, :3] @ np.array([BACK_X_M, 0.0, APPROACH_Z_M]) + T[:3, 3]
            pre = make_transform(R, p_back - STANDOFF_M * a)
            # The capture's guarded moves and the lift, rehearsed on the arm's kinematics:
            # the pre-capture configuration is one from which they stay clear of the limits.
            moves = [
                (STANDOFF_M + 0.02) * a,
                -0.01 * a,
                np.array([0.0, 0.0, -0.03]),
                0.015 * a,
                np.array([0.0, 0.0, LIFT_M]),
            ]
            q_pre, why = rehearsed_configuration(world, pre, moves, ignore=DRILL_BODIES)
            if q_pre is None:
                return ctx.fail(
                    "unreachable", f"no arm pose behind the drill's grip at {p_back}{_why(why)}"
                )
            bb["drill_pose"], bb["approach"], bb["R_capture"], bb["pre_capture"] = T, a, R, pre
            bb["pre_capture_q"] = q_pre
            touch = make_transform(R, p_back + 0.01 * a)
            bb["grasp_pose"] = touch.tolist()  # the console draws it as the target pose
        return True

    def make_capture() -> _Renamed:
        prim = DrillCapture(
            _rr(ctx),
            np.asarray(bb["approach"]),
            max_approach_m=STANDOFF_M + 0.04,
            fast_for_m=STANDOFF_M - GUARD_M,
        )
        return _Renamed(prim, "capture_failed")

    def captured(leaf: _Renamed) -> bool:
        prim = leaf.prim
        assert isinstance(prim, DrillCapture)
        assert prim.shaft_contact_m is not None and prim.base_contact_z_m is not None
        # The bit's tip in the tool frame, from the two felt contacts: the palm is on the
        # drill's back (tool z = drill x), finger 2 on the battery (tool y = drill z).
        palm_z_drill = BATTERY_TOP_Z_M + F2_BELOW_PALM_M
        tip_tool = np.array([0.0, BIT_TIP_M[2] - palm_z_drill, BIT_TIP_M[0] - BACK_X_M])
        run["squeeze"] = TriggerSqueeze(prim.hold_targets, step_rad=p.squeeze_step_rad)
        bb["tip_tool"] = tip_tool
        ctx.result.update(
            capture_fingers_rad=np.round(prim.prox_at_contact, 3).tolist(),
            shaft_contact_m=np.round(prim.shaft_contact_m, 4).tolist(),
            base_contact_z_m=round(prim.base_contact_z_m, 4),
            side_shift_mm=None if prim.side_shift_m is None else round(prim.side_shift_m * 1e3, 1),
        )
        run["put_down_z"] = float(world.state().T_world_ee[2, 3])
        run["put_down_xy"] = world.state().T_world_ee[:2, 3].copy()
        return True

    def hold() -> HandCommand:
        sq = run["squeeze"]
        assert isinstance(sq, TriggerSqueeze)
        return HandCommand(sq.targets.copy(), 0.0)

    def lift() -> LinearMove:
        # Slowly: the capture leaves finger 2's knuckle pressing the battery into the table
        # (20-55 N); let go of at 6 cm/s the drill snapped round in the grasp off finger 3
        # (2 of 15 ideal seeds, 1 of 10 realistic trials: off_dot, stalled); at 2 cm/s none.
        p0 = world.state().T_world_ee[:3, 3]
        up = p0 + np.array([0.0, 0.0, LIFT_M])
        return LinearMove(_rr(ctx), up, hand=hold(), speed_m_s=LIFT_SPEED_M_S)

    def check_held() -> bool:
        # What the wrist feels: a held drill's weight (the hand alone reads its own).
        f_now = float(-(world.state().T_world_ee[:3, :3] @ world.state().ft_force_N)[2])
        ctx.result["held_load_N"] = f_now - float(run.get("free_load_N", 0.0))  # type: ignore[arg-type]
        if ctx.result["held_load_N"] < HELD_N:
            return ctx.fail("dropped", f"the wrist feels {ctx.result['held_load_N']:.1f} N")
        return True

    def free_load() -> bool:
        s = world.state()
        run["free_load_N"] = float(-(s.T_world_ee[:3, :3] @ s.ft_force_N)[2])
        return True

    def hover_pose() -> np.ndarray:
        R = drill_rotation(np.asarray(bb["R_capture"]))
        dot = np.asarray(bb["dot_world"])
        tip = dot + np.array([0.0, 0.0, HOVER_M])
        return make_transform(R, tip - R @ np.asarray(bb["tip_tool"]))

    def plan_hover() -> bool:
        with ctx.phase("planning"):
            T = hover_pose()
            T_above = T.copy()
            T_above[2, 3] += ABOVE_DOT_M
            # Down to the hover, the press (past the hover by the feed and a margin) and the
            # withdrawal, rehearsed from the pose the planned transfer ends at.
            down = HOVER_M + p.depth_m + 0.015
            moves = [
                np.array([0.0, 0.0, -ABOVE_DOT_M]),
                np.array([0.0, 0.0, -down]),
                np.array([0.0, 0.0, down + WITHDRAW_M]),
            ]
            q, why = rehearsed_configuration(world, T_above, moves, ignore=DRILL_BODIES)
            if q is None:
                return ctx.fail(
                    "unreachable",
                    f"no arm pose holds the bit over the dot at {T[:3, 3]}{_why(why)}",
                )
            bb["hover"], bb["above_dot"], bb["above_dot_q"] = T, T_above, q
        return True

    def down_to_dot() -> LinearMove:
        T = np.asarray(bb["hover"])
        return LinearMove(_rr(ctx), T[:3, 3], hand=hold(), speed_m_s=0.05, R_goal=T[:3, :3])

    # -- the trigger ----------------------------------------------------------------------------
    def squeeze() -> Generator[None, None, bool]:
        sq = run["squeeze"]
        assert isinstance(sq, TriggerSqueeze)
        if not sq.squeeze():
            return ctx.fail("no_high_speed", "finger 1 is at its limit and the drill is not high")
        world.set_hand(list(sq.targets), 0.0)
        ctx.result["squeezes"] = sq.steps
        t_end = world.now() + SETTLE_S
        while world.now() < t_end:
            yield
        return True

    def no_high_speed() -> bool:
        heard = ctx.result.get("heard_band", "nothing")
        return ctx.fail(
            "no_high_speed",
            f"the drill still sounded {heard} after {p.max_squeezes} trigger steps",
        )

    def squeeze_margin() -> Generator[None, None, bool]:
        sq = run["squeeze"]
        assert isinstance(sq, TriggerSqueeze)
        for _ in range(HIGH_MARGIN_STEPS):
            if not sq.squeeze():  # finger 1 at its limit: as far as the trigger goes
                break
        world.set_hand(list(sq.targets), 0.0)
        t_end = world.now() + SETTLE_S
        while world.now() < t_end:
            yield
        return True

    def heard_high() -> bool:
        waited = sum(ctx.timings[k]["wall_s"] for k in ("perception", "planning"))
        ctx.result["t_high_speed_s"] = world.now() - float(run["t0_s"]) + waited  # type: ignore[arg-type]
        return True

    # -- drilling -------------------------------------------------------------------------------
    def make_drill() -> DrillPress:
        tip = np.asarray(bb["tip_tool"])
        return DrillPress(
            _rr(ctx),
            hold(),
            p.depth_m,
            p.press_force_N,
            max_distance_m=HOVER_M + 0.03,
            tip_sensor_z_m=float(tip[2]) + SENSOR_TO_TOOL_M,
            target_xy_m=np.asarray(bb["dot_world"])[:2],
            tip_prior_y_m=float(tip[1]),
        )

    def drilled(prim: DrillPress) -> bool:
        ctx.result.update(
            felt_tip_xy_mm=None
            if prim.tip_xy_sensor_m is None
            else np.round(prim.tip_xy_sensor_m * 1e3, 1).tolist(),
            felt_depth_mm=prim.advance_m * 1e3,
            peak_press_N=prim.peak_force_N,
            bit_contact_z_m=prim.contact_z_m,
        )
        return True

    def withdraw() -> LinearMove:
        # Straight up, the bit clear above the block before any sideways move (the planner
        # does not see the held drill).
        up = np.asarray(bb["hover"])[:3, 3] + np.array([0.0, 0.0, WITHDRAW_M])
        return LinearMove(_rr(ctx), up, hand=hold(), speed_m_s=0.05)

    def release_trigger() -> Generator[None, None, bool]:
        sq = run["squeeze"]
        assert isinstance(sq, TriggerSqueeze)
        world.set_hand(list(sq.release()), 0.0)
        t_end = world.now() + 0.5
        while world.now() < t_end:
            yield
        return True

    # -- putting it down ------------------------------------------------------------------------
    def above_place() -> np.ndarray:
        xy = np.asarray(run["put_down_xy"])
        z = float(run["put_down_z"]) + LIFT_M  # type: ignore[arg-type]
        return make_transform(np.asarray(bb["R_capture"]), np.array([xy[0], xy[1], z]))

    def plan_place() -> bool:
        with ctx.phase("planning"):
            T = above_place()
            a = np.asarray(bb["approach"])
            moves = [
                np.array([0.0, 0.0, -(LIFT_M - DOWN_BELOW_M + 0.03)]),
                -0.08 * a + np.array([0.0, 0.0, 0.05]),
            ]
            q, why = rehearsed_configuration(world, T, moves, ignore=DRILL_BODIES)
            if q is None:
                return ctx.fail("unreachable", f"no arm pose over the drill's place{_why(why)}")
            bb["place_q"] = q
        return True

    def lower() -> LinearMove:
        xy = np.asarray(run["put_down_xy"])
        z = float(run["put_down_z"]) + DOWN_BELOW_M  # type: ignore[arg-type]
        return LinearMove(_rr(ctx), np.array([xy[0], xy[1], z]), hand=hold(), speed_m_s=0.06)

    def set_down() -> _Renamed:
        # A guarded touch-down: down until the table takes the drill, then a light press held.
        prim = CompliantPress(
            _rr(ctx), hold(), 4.0, contact_N=2.5, max_distance_m=0.05, max_stroke_m=0.02
        )
        return _Renamed(prim, "dropped")

    def open_hand() -> Generator[None, None, bool]:
        world.set_hand([0.0, 0.0, 0.0], 0.0)
        t_end = world.now() + 0.8
        while world.now() < t_end:
            yield
        return True

    def back_off() -> LinearMove:
        p0 = world.state().T_world_ee[:3, 3]
        a = np.asarray(bb["approach"])
        return LinearMove(_rr(ctx), p0 - 0.08 * a + np.array([0.0, 0.0, 0.05]), hand=OPEN)

    # -- judge -------------------------------------------------------------------------------------
    def judge() -> bool:
        st = world.fixture_state(DRILL)
        dot = np.asarray(st["dot_world_m"])
        entry = st["entry_xy_m"]
        off = float("inf") if entry is None else float(np.linalg.norm(np.asarray(entry) - dot[:2]))
        pos, quat = world.object_pose(DRILL)
        upright = quat_wxyz_to_matrix(quat)[2, 2] > UPRIGHT_COS
        on_table = world.surface().contains_xy(pos[:2]) and pos[2] > world.table_height_m() - 0.01
        ctx.result.update(
            hole_depth_mm=st["hole_depth_m"] * 1e3,
            entry_to_dot_mm=off * 1e3 if np.isfinite(off) else None,
            stalled=st["stalled"],
            max_bit_force_N=st["max_bit_force_N"],
            drill_upright=bool(upright),
        )
        if entry is None or off > ON_DOT_M:
            return ctx.fail("off_dot", f"the hole's entry is {off * 1e3:.0f} mm from the dot")
        if st["hole_depth_m"] < HOLE_DEPTH_M:
            depth_mm = st["hole_depth_m"] * 1e3
            if st["stalled"]:  # a bit that binds once the hole is deep enough spoils nothing
                return ctx.fail("stalled", f"the bit bound in its hole at {depth_mm:.1f} mm")
            return ctx.fail("shallow", f"the hole is {depth_mm:.1f} mm deep")
        if not (upright and on_table):
            return ctx.fail("dropped", "the drill was not put back standing on the table")
        return True

    def wait(s: float, name: str) -> Behavior:
        def run_wait() -> Generator[None, None, bool]:
            t_end = world.now() + s
            while world.now() < t_end:
                yield
            return True

        return Behavior(run_wait, name=name)

    def move(name: str, make, timeout: float = MOVE_TIMEOUT_S) -> Behavior:  # type: ignore[no-untyped-def]
        return controller_leaf(ctx, name, make, timeout)

    def near(target: Callable[[], np.ndarray], name: str) -> Behavior:
        """After a planned move that did not settle on its goal: the arm carrying the drill
        sags a fraction of a degree under the load, which the next guarded or straight-line
        move takes up; within `NEAR_M` of the goal tool position counts as arrived."""

        def check() -> bool:
            if world.estopped:
                return False
            err = float(np.linalg.norm(world.state().T_world_ee[:3, 3] - target()[:3, 3]))
            if err > NEAR_M:
                return False
            ctx.failure_reason, ctx.failure_detail = None, ""
            return True

        return Behavior(check, name=name)

    def set_open() -> bool:
        world.set_hand([0.0, 0.0, 0.0], 0.0)
        return True

    # The block is a fixed part of the scene, as the table is: where to look is known.
    lumber_top = world.body_pose(LUMBER)[:3, 3] if LUMBER in world.body_names() else np.zeros(3)
    ready = move_joints_skill(ctx, world.home_configuration(), name="move_to_ready")
    approach = plan_to(ctx, lambda: np.asarray(bb["pre_capture_q"]), "capture_plan") & execute(
        ctx, "capture_plan", name="approach"
    )
    capture = controller_leaf(
        ctx, "capture", make_capture, CAPTURE_TIMEOUT_S, phase="grasp", on_done=captured
    )

    def above_target() -> np.ndarray:
        return np.asarray(bb["above_dot"])

    # The planner does not see the held drill: the transfer ends high over the dot (a path
    # ending at the hover swept the bit across the block's top and knocked the drill 14 deg
    # round in the hand), and a straight move takes the bit down to the hover.
    transfer = (
        Behavior(plan_hover, name="plan_over_dot")
        & plan_to(ctx, lambda: np.asarray(bb["above_dot_q"]), "hover_plan", ignore=DRILL_BODIES)
        & (execute(ctx, "hover_plan", name="over_dot") | near(above_target, "near_dot"))
        & move("down_to_dot", down_to_dot)
    )
    hear = hear_drill_speed_skill(ctx, p.listen_s, expect="high")
    # High is taken once heard in two windows running: one window over the motor's start (the
    # trigger just past its dead band) was once classified high at 340 rpm, and the bit then
    # pressed a drill turning in the low band until it stalled.
    confirm = hear_drill_speed_skill(ctx, p.listen_s, expect="high", name="confirm_high")
    squeeze_until_high = (
        Loop(
            Behavior(squeeze, name="squeeze_trigger") & hear & confirm,
            max_attempts=p.max_squeezes,
            name="squeeze_until_high",
        )
        & Behavior(heard_high, name="heard_high")
        & Behavior(squeeze_margin, name="squeeze_margin")
    ) | Behavior(no_high_speed, name="no_high_speed")
    drill = controller_leaf(
        ctx, "drill", make_drill, DRILL_TIMEOUT_S, phase="grasp", on_done=drilled
    )
    put_down = (
        Behavior(plan_place, name="plan_place")
        & plan_to(ctx, lambda: np.asarray(bb["place_q"]), "place_plan", ignore=DRILL_BODIES)
        & (execute(ctx, "place_plan", name="over_place") | near(above_place, "near_place"))
        & move("lower", lower)
        & controller_leaf(ctx, "set_down", set_down, MOVE_TIMEOUT_S, phase="grasp")
        & Behavior(open_hand, name="open_hand")
        & move("back_off", back_off)
    )
    return (
        Behavior(check_request, name="check_request")
        & (
            Announce(
                Loop(find_drill, max_attempts=3),
                "Search for the drill",
            )
            * (ready * Behavior(set_open, name="open_hand"))
        )
        # The arm at its ready pose, out of the view: the head looks at the block.
        & Announce(
            look_at_skill(ctx, lumber_top, camera="head_rgb", name="look_at_lumber")
            & Behavior(find_dot, name="find_red_dot"),
            "Looking for the red dot",
        )
        & Behavior(free_load, name="free_load")
        & Behavior(plan_capture, name="plan_capture")
        & Announce(approach, "Caution, moving arm")
        & Announce(capture, "Capturing the drill")
        & Announce(
            move("lift", lift) & wait(0.3, "steady") & Behavior(check_held, name="check_held"),
            "Lifting the drill",
        )
        & Announce(transfer, "Bringing the drill over the red dot")
        & Announce(squeeze_until_high, "Squeezing the trigger")
        & Announce(drill, "Drilling")
        & Announce(
            move("withdraw", withdraw) & Behavior(release_trigger, name="release_trigger"),
            "Withdrawing the bit",
        )
        & Announce(put_down, "Putting the drill down")
        & Behavior(judge, name="judge")
    )


TASK = Task(
    "drill_hole",
    "Drill a hole",
    "ARM-S Table I: capture the drill by guarded moves (touch the shaft, touch the base, "
    "capture the shaft), squeeze the trigger until the drill sounds high speed, drill 2 cm "
    "into the lumber at the red dot, withdraw, put the drill down; judged on ground truth.",
    DrillHoleParams,
    build,
    requires=frozenset({"arm", "hand", "neck", "depth_camera", "microphones"}),
    fixtures=frozenset({DRILL}),
)
