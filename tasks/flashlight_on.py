"""Task `flashlight_on` (ARM-S Table I, "flashlight on"): find the flashlight, press its button.

How it presses (the choice the issue leaves open): the flashlight is pressed against the table.
It lies on the table on its anti-roll flats with the button on top, so the table is the
reaction surface and no grasp is needed to hold it: the hand curls fingers 1 and 2 away and
keeps finger 3 straight, its tip the lowest point of the hand, 13.6 cm below the palm. The
arm plans to above the button, descends to 5 cm over it, and presses with that fingertip by
a guarded move (paper II-F, Fig. 8): fast down to a guard band above the button's expected
top, slowly on until the wrist F/T sensor feels the button (its pose uncertainty along the
press axis is cut there), then force-controlled in until the force passes what the button's
spring can give at the bottom of its travel (4.4 N), i.e. past the 3 mm click, briefly held,
then lifted off. A thumb press on a held flashlight needs a thumb the BarrettHand-like hand
does not have (its finger 3 opposes the other two), and lifting and setting the flashlight
down only adds ways to drop it. "Put it down" is therefore letting go of it where it lies:
the judge checks that it still lies on the table as it did.

The light is checked after each press (ground truth of the fixture, as a look at the lens
render would tell); a press that did not switch it on is repeated, up to `max_presses`.

Tree::

    check_request
    & (Announce(Loop(find, 3), "Search for the flashlight") * (move_to_ready * finger_shape))
    & plan_press & Announce(approach, "Caution, moving arm")
    & Announce(Loop(press & lift_off & light_on, max_presses), "Pressing the flashlight button")
    & retreat & judge

Failure reasons: ``not_found`` (no flashlight in the scene or not localised), ``unreachable``
(no arm pose over the button), ``planning_failed``, ``no_contact`` (the press found nothing
where the button should be), ``slipped`` (the fingertip went on past the button without the
force rising: it slid off the cap), ``not_pressed`` (the light is still off after the last
press), ``misplaced`` (the flashlight was pushed off its place, turned over or off the table),
``timeout``, ``estop``, ``invalid_target``.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Literal

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, Loop, Node
from robot import (
    Flashlight,
    RobotState,
    make_transform,
    quat_wxyz_to_matrix,
    yaw_matrix,
)
from robot.manipulation import (
    Command,
    CompliantPress,
    GraspStrategy,
    HandCommand,
    LinearMove,
    natural_ik,
    top_hand_rotation,
)
from robot.perception import Localization
from robot.planning import Planner

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .detect_objects import DetectObjectsParams
from .detect_objects import build as build_detect
from .grasp._approach import approach
from .grasp._record import GraspRun
from .skills import controller_leaf, move_joints_skill

OBJECT = "flashlight"
FIXTURE = "flashlight"
SCENE = "manip"
REQUIRES = frozenset({"arm", "hand", "neck", "depth_camera"})

# The pressing hand: fingers 1-2 curled out of the way, finger 3 straight (its tip leads).
PRESS_HAND = HandCommand(np.array([2.44, 2.44, 0.0]), 0.0, 1.0)
# Finger 3's tip (straight, distal cap end) in the tool frame (ee_site): 0.055 m toward
# finger 3 (knuckle 0.025 + link offset 0.03), 0.1365 m out of the palm (0.008 + 0.07 +
# 0.05 links + 0.0085 cap). tests/tasks/test_tasks_flashlight_phone.py checks it on the model.
TIP_TOOL_M = np.array([0.055, 0.0, 0.1365])
HOVER_M = 0.05  # the fingertip this far above the button before the press
GUARD_M = 0.015  # fast down to this far above the button's expected top, slowly from there
FAST_M_S = 0.05
SLOW_M_S = 0.012
CONTACT_N = 1.5  # the button's 1.2 N preload: a touch shows as this much and more
MAX_BELOW_M = 0.02  # below the expected top without contact: nothing there
SLIP_M = 0.010  # this far in past the contact with the force still low: slid off the cap
HOLD_TICKS = 8  # the press force held this long (0.16 s) before lifting off
PRESS_TOL_N = 1.0  # within this of the press force counts as holding it
LIFT_OFF_M = 0.04
RETREAT_M = 0.10
PRESS_TIMEOUT_S = 8.0
MOVE_TIMEOUT_S = 5.0
FINGER_SETTLE_S = 0.6
MOVED_M = 0.03  # the flashlight pushed further than this from where it was found: misplaced
UPRIGHT_COS = float(np.cos(np.deg2rad(20.0)))
FLIP_CHECK = 0.5  # flashlight pose z axis: the button faces up
BUTTON_SIDE_RADIUS_M = 0.012  # points this close (xy) to the button's place tell its height


class FlashlightOnParams(Params):
    localize: Literal["perception", "ground_truth"] = Field(
        "perception", description="where the flashlight pose comes from (ground_truth: tests)"
    )
    press_force_N: float = Field(
        7.0, ge=5.0, le=15.0, description="fingertip force that ends a press [N] (> 4.4 N)"
    )
    max_presses: int = Field(3, ge=1, le=5, description="presses tried before not_pressed")


class FingertipPress(CompliantPress):
    """The guarded press with this task's reason for a stroke that found no stop: the
    fingertip slid off the button's cap (``slipped``)."""

    def step(self, state: RobotState) -> Command:
        cmd = super().step(state)
        if self.failed == "no_stop":
            self.failed = "slipped"
        return cmd


def _press_strategy() -> GraspStrategy:
    """What the grasp approach needs to know about the hand it brings over the button."""
    return GraspStrategy(
        OBJECT,
        pre_close_rad=(2.44, 2.44, 0.0),
        prox_max_rad=(2.44, 2.44, 0.0),
        flip_ok=False,
        note="finger 3 straight, its tip presses the button against the table",
    )


def button_end(
    points_world_m: np.ndarray, T_world_object: np.ndarray, button_obj_m: np.ndarray
) -> tuple[np.ndarray, float]:
    """Check which end the button is at against the seen points (the button side): the cap
    is the flashlight's highest point, 1 cm above the barrel at the mirrored place, so the
    points near the predicted button must stand higher than those near its mirror image.
    Returns the pose (turned by pi about its z when the mirror side stands higher: head and
    tail differ by only 6 mm in radius, so a flipped match is possible) and the height
    difference [m] (NaN where too few points were seen at either place)."""
    T = np.asarray(T_world_object, dtype=float)
    P = np.asarray(points_world_m, dtype=float)
    heights = []
    for sign in (1.0, -1.0):
        b = np.array([sign * button_obj_m[0], sign * button_obj_m[1], button_obj_m[2], 1.0])
        xy = (T @ b)[:2]
        near = P[np.linalg.norm(P[:, :2] - xy, axis=1) < BUTTON_SIDE_RADIUS_M, 2]
        heights.append(float(np.percentile(near, 90)) if near.size >= 5 else np.nan)
    diff = heights[0] - heights[1]
    if diff < 0.0:  # NaN compares false: keep the pose
        return T @ make_transform(yaw_matrix(np.pi), np.zeros(3)), diff
    return T, diff


def press_pose(T_world_object: np.ndarray, button_obj_m: np.ndarray, yaw_rad: float) -> np.ndarray:
    """The tool pose with finger 3's tip on the button's top, palm down, palm x at `yaw_rad`."""
    p_button = (np.asarray(T_world_object) @ np.append(button_obj_m, 1.0))[:3]
    R = top_hand_rotation(yaw_rad)
    return make_transform(R, p_button - R @ TIP_TOOL_M)


def build(p: FlashlightOnParams, ctx: TaskContext) -> Node:
    world = ctx.world
    g = GraspRun(ctx, OBJECT, _press_strategy())
    found: dict[str, np.ndarray] = {}

    def check_request() -> bool:
        if OBJECT not in world.objects or FIXTURE not in getattr(world, "fixtures", {}):
            return ctx.fail("not_found", f"no {OBJECT} in scene {world.scene!r} (needs {SCENE!r})")
        g.rec.t0_s = world.now()
        found["start"] = world.object_pose(OBJECT)[0]
        ctx.result["light_on_at_start"] = bool(world.fixture_state(FIXTURE)["on"])
        return True

    def finger_shape() -> Generator[None, None, bool]:
        h = PRESS_HAND
        world.set_hand(list(h.prox_rad), h.spread_rad, h.torque_scale)
        t_end = world.now() + FINGER_SETTLE_S
        while world.now() < t_end:
            yield
        return True

    def find() -> Node:
        if p.localize == "perception":
            # model_construct: the params model's object list is the bench's; this scene's
            # flashlight is a perception model all the same (object_models of the scene).
            dp = DetectObjectsParams.model_construct(survey=True, objects=[OBJECT], tolerance_m=0.2)
            return build_detect(dp, ctx)

        def truth() -> bool:
            with ctx.phase("perception"):
                pos, quat = world.object_pose(OBJECT)
                ctx.blackboard["localizations"] = {
                    OBJECT: Localization(
                        OBJECT, make_transform(quat_wxyz_to_matrix(quat), pos), 1.0, 1.0, 0.0
                    )
                }
            return True

        return Behavior(truth, name=f"localize({OBJECT})")

    def plan_press() -> bool:
        with ctx.phase("planning"):
            locs = ctx.blackboard.get("localizations", {})
            if OBJECT not in locs:
                return ctx.fail("not_found", f"the {OBJECT} was not localised")
            T_obj = np.asarray(locs[OBJECT].T_world_object, dtype=float)
            if T_obj[2, 2] < FLIP_CHECK:
                return ctx.fail("not_found", f"the {OBJECT} was localised lying on its side")
            fixture = world.fixtures[FIXTURE]
            if not isinstance(fixture, Flashlight):
                return ctx.fail("invalid_target", f"fixture {FIXTURE!r} is not a flashlight")
            button = fixture.button_top_obj_m
            cand = locs[OBJECT].candidate
            if cand is not None:
                T_obj, rise = button_end(cand.points_world_m, T_obj, button)
                ctx.result["button_rise_mm"] = None if np.isnan(rise) else rise * 1e3
                ctx.result["button_end_flipped"] = bool(rise < 0.0)
            ctx.blackboard["object_pose"] = T_obj
            pos, _ = world.object_pose(OBJECT)
            ctx.result["localization_error_mm"] = float(np.linalg.norm(T_obj[:3, 3] - pos) * 1e3)
            p_button = (T_obj @ np.append(button, 1.0))[:3]
            ctx.result["button_world_m"] = np.round(p_button, 4).tolist()
            # Which end the button is at (its side of the centre along the axis): the head's.
            ctx.result["button_side"] = "head" if button[0] > 0 else "tail"
            yaw_obj = float(np.arctan2(T_obj[1, 0], T_obj[0, 0]))
            R_now = world.state().T_world_ee[:3, :3]
            yaw_now = float(np.arctan2(R_now[1, 0], R_now[0, 0]))
            # Finger 3 across the barrel first (the palm beside it), then along it; nearest
            # to the hand's present yaw first among equals.
            yaws = [yaw_obj + d for d in (np.pi / 2, -np.pi / 2, 0.0, np.pi)]
            yaws = sorted(yaws[:2], key=lambda y: abs(np.angle(np.exp(1j * (y - yaw_now)))))
            yaws += [yaw_obj, yaw_obj + np.pi]
            # A press pose whose hand touches a neighbour (a curled finger on the drill's
            # housing standing beside the flashlight) presses that instead of the button: such
            # poses go last. The check ignores the flashlight, which the fingertip must touch.
            checker = Planner.from_world(world, ignore=(OBJECT,)).scene.checker
            clear: list[tuple[np.ndarray, np.ndarray]] = []
            blocked: list[tuple[np.ndarray, np.ndarray]] = []
            for y in yaws:
                T_press = press_pose(T_obj, button, y)
                T_pre = T_press.copy()
                T_pre[2, 3] += HOVER_M
                q_press = natural_ik(world, T_press)
                if natural_ik(world, T_pre) is None or q_press is None:
                    continue
                hits = checker.contacts(q_press)
                (blocked if hits else clear).append((T_pre, T_press))
                if hits:
                    ctx.result.setdefault("press_blocked_by", []).append(
                        sorted({h.env_geom for h in hits})
                    )
            cands = clear + blocked
            if not cands:
                return ctx.fail("unreachable", f"no arm pose presses the button at {p_button}")
            g.rec.candidates = cands
            g.rec.T_pre, g.rec.T_grasp = cands[0]
            ctx.blackboard["grasp_pose"] = cands[0][1].tolist()
        return True

    def make_press() -> FingertipPress:
        # The fingertip's guarded press (robot.manipulation's CompliantPress, the stapler's
        # too): fast to GUARD_M above the button's expected top, slowly on until the button's
        # spring shows, then force-controlled in to press_force_N, held. A stroke SLIP_M past
        # the contact at a low force is the fingertip sliding off the cap.
        return FingertipPress(
            g.rr(),
            PRESS_HAND,
            p.press_force_N,
            expected_z_m=float(g.rec.grasp()[2, 3]),
            speed_m_s=SLOW_M_S,
            fast_m_s=FAST_M_S,
            guard_m=GUARD_M,
            contact_N=CONTACT_N,
            max_distance_m=HOVER_M + MAX_BELOW_M,
            ramp_N_s=30.0,
            admittance_m_s_N=0.004,
            press_speed_m_s=0.012,
            tol_N=PRESS_TOL_N,
            hold_ticks=HOLD_TICKS,
            max_stroke_m=SLIP_M,
        )

    def pressed(prim: FingertipPress) -> bool:
        ctx.result["presses"] = ctx.result.get("presses", 0) + 1
        ctx.result["press_depth_mm"] = prim.stroke_m * 1e3
        ctx.result["press_peak_N"] = prim.peak_force_N
        return True

    def lift(dz: float, name: str) -> Behavior:
        def make() -> LinearMove:
            p0 = world.state().T_world_ee[:3, 3]
            return LinearMove(g.rr(), p0 + np.array([0.0, 0.0, dz]), hand=PRESS_HAND)

        return controller_leaf(ctx, name, make, MOVE_TIMEOUT_S)

    def light_on() -> bool:
        # What a look at the lens would tell (the fixture's ground truth: the lit lens).
        if world.fixture_state(FIXTURE)["on"]:
            return True
        return ctx.fail("not_pressed", f"the {OBJECT} is still off after the press")

    def judge() -> bool:
        s = world.fixture_state(FIXTURE)
        ctx.result["light_on"] = bool(s["on"])
        ctx.result["toggles"] = int(s["toggles"])
        pos, quat = world.object_pose(OBJECT)
        moved = float(np.linalg.norm((pos - found["start"])[:2]))
        ctx.result["flashlight_moved_m"] = moved
        up = quat_wxyz_to_matrix(quat)[2, 2]
        on_table = world.surface().contains_xy(pos[:2]) and abs(pos[2] - found["start"][2]) < 0.01
        if not (on_table and up > UPRIGHT_COS) or moved > MOVED_M:
            return ctx.fail(
                "misplaced", f"the {OBJECT} moved {moved * 100:.1f} cm or left its rest"
            )
        if not s["on"]:
            return ctx.fail("not_pressed", f"the {OBJECT} is off")
        return True

    ready = move_joints_skill(ctx, world.home_configuration(), name="move_to_ready")
    press_once = (
        controller_leaf(
            ctx, "press_button", make_press, PRESS_TIMEOUT_S, phase="grasp", on_done=pressed
        )
        & lift(LIFT_OFF_M, "lift_off")
        & Behavior(light_on, name="light_on")
    )
    return (
        Behavior(check_request, name="check_request")
        & (
            Announce(Loop(find(), max_attempts=3), "Search for the flashlight")
            * (ready * Behavior(finger_shape, name="finger_shape"))
        )
        & Behavior(plan_press, name="plan_press")
        & Announce(approach(g, "planned"), "Caution, moving arm")
        & Announce(
            Loop(press_once, max_attempts=p.max_presses, name="press_until_on"),
            "Pressing the flashlight button",
        )
        & lift(RETREAT_M - LIFT_OFF_M, "retreat")
        & Behavior(judge, name="judge")
    )


TASK = Task(
    "flashlight_on",
    "Flashlight on",
    "ARM-S Table I: find the flashlight lying on the table, press its latching button with a "
    "fingertip against the table by a guarded move until the latch clicks, check the light "
    "came on, let go; judged on ground truth (light on, flashlight still lying on the table).",
    FlashlightOnParams,
    build,
    requires=REQUIRES,
    fixtures=frozenset({FIXTURE}),
)
