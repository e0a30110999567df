"""Task `unlock_door` (ARM-S Table I, "unlock door"): take the key from the table, unlock the door.

The key (robot/fixtures/_door.py, key.xml) lies flat on the table: a 60 x 40 x 25 mm bow and a
65 mm blade with a collar 25 mm from its tip. It is localised like any object (templates + ICP
of its model) and taken by a top pinch across the bow's 40 mm width (strategy "door_key":
finger 3 against fingers 1-2, tips on the table — the grasp task's compliant landing, closing
and lift), the blade along tool +y. Where the key sits in the hand follows from the grasp: along
the blade from the localised pose, across the fingers from where they pinch (their angles), its
depth in the hand from the landing on the table (the localised height is off by millimetres),
its flat sides against the fingers.

The lock is the door's: the frame stands where the building's map has it (its body pose, a
fixed body), the slot's mouth and orientation on the closed leaf are the door model's
(`LOCK_SLOT_DOOR_M`; locked, the slot is upright). So the error left is the arm's own
(encoder offsets, ~0.2 deg a joint: millimetres at the hand) and the key's in the hand
(localisation, the pinch) — more than the slot's 1 mm clearance. As in the paper (II-F.3),
with ONE grasp: the key is inserted and turned in the pinch it was taken with.

1. carry (planned) to a pose with the blade on the slot's axis, 3 cm before the plug, the
   blade's width upright, the palm toward +x (the hand on the robot's side of the lock). The
   cylinder's 70 deg turn (counter-clockwise facing the door) swings the hand up over the
   lock about the slot's axis, 12 cm out; the arm follows that arc to ~82 deg (the door's
   throw and the plug's height are chosen for it, robot/fixtures/_door.py). The arm branch is
   chosen by checking the whole insertion and turn stroke by IK before moving
   (`unreachable` if no branch makes it);
2. two guarded touches of the plug's face with the blade's tip, 12 mm either side of the
   slot (`FaceTouch`): the face's depth and its tilt about the vertical, measured with the
   same kinematics that then inserts, so the key's unknown offset along the blade cancels.
   No face where the tip should meet it means the key is held the other way round (its bow
   is nearly symmetric end to end, and ICP at times turns it by pi): the carry, the touches
   and the insertion are tried once more with the key turned in the hand;
3. compliant insertion with search (`CompliantInsert`): onto the face, a spiral under 2 N
   until the tip drops into the slot, then pushed to full depth (the collar on the plug)
   with the wrist soft sideways and in tilt about the tip (a remote centre of compliance);
4. the turn (`CompliantTurn`): 80 deg about the slot's axis through the tip, soft sideways so
   the cylinder's bore sets the axis; the cylinder's 70 deg stop ends it (the key rolls
   ~10 deg in the pinch against the cylinder's friction, so the hand turns further);
5. let go of the key (it stays in the lock, the door unlocked for `open_door`) and back off.

Tree::

    check_request
    & (Announce(Loop(find, 3), "Search for the key") * move_to_ready)
    & plan_grasp & Announce(open_hand & approach, "Caution, moving arm")
    & Announce(grasp | no_grasp, "Grasping the key")
    & (to_lock | (flip_key & to_lock))
    ...  to_lock = plan_unlock & Announce(plan_carry & carry & come_in, "Caution, moving arm")
    ...            & key_in_hand & Announce(touch & insert, "Inserting the key")
    & Announce(turn, "Turning the key")
    & Announce(let_go & back_off, "Releasing the key") & judge

Judged on ground truth: the deadbolt withdrawn (the cylinder turned past 60 deg). Failure
reasons: ``not_found`` (no door or key in the scene, or the key not localised),
``invalid_target`` (the door is not locked, or stands open), ``unreachable`` (no grasp, or no
arm branch carries the key through insertion and turn), ``planning_failed``, ``no_grasp``
(the fingers closed on nothing or the key did not come up with the hand; the grasp's own
reason is in the detail), ``key_slipped`` (the key left the hand in the carry),
``no_face_contact`` (a touch found no plug face), ``not_inserted`` (no slot found around the
contact), ``jammed`` (in the slot but stuck short of full depth), ``force_limit`` (the key
pushed harder than the limits), ``not_turned`` (the cylinder did not turn), ``bolt_held``
(the hand turned, the deadbolt is still out), ``timeout``, ``estop``.

The door starts unlocked in the manip scene (its fixture's default, so `open_door` stands
alone); `lock_door` (default true) locks it before the robot starts — the episode's set-up,
as a campaign runs every task with default params in a fresh world. `open_door` follows
this task: the key is left in the lock, the hand free, the deadbolt withdrawn; a sequence
`unlock_door` then `open_door` on one world (two jobs) is the whole Table I pair.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any, Literal

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, Loop, Node
from robot import World, make_transform, quat_wxyz_to_matrix, solve_ik
from robot.fixtures import (
    KEY_BOW_SIZE_M,
    KEY_FULL_DEPTH_M,
    KEY_TIP_KEY_M,
    LOCK_SLOT_DOOR_M,
    LOCK_SLOT_WIDTH_LOCKED_DOOR,
    Door,
)
from robot.manipulation import (
    CompliantInsert,
    CompliantTurn,
    FaceTouch,
    HandCommand,
    LinearMove,
    strategy_for,
)
from robot.perception import Localization

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .detect_objects import DetectObjectsParams
from .detect_objects import build as build_detect
from .grasp._approach import approach
from .grasp._compliant import grasp_phases
from .grasp._plan import plan_grasp
from .grasp._record import GraspRun
from .hang_up_phone import pinch_centre_x_m
from .skills import controller_leaf, execute, move_joints_skill, plan_to

DOOR = "door"
KEY = "door_key"
SCENE = "manip"
REQUIRES = frozenset({"arm", "hand", "neck", "depth_camera"})

STANDOFF_M = 0.03  # the blade's tip this far before the plug's face before the touches
# The carry is planned to CARRY_BACK_M further out, then a straight move comes in: a carry
# planned to the standoff swept the hand into the door's lever (the planner ignores the key).
CARRY_BACK_M = 0.10
TOUCH_OFFSET_M = 0.012  # the touches, either side of the slot across its narrow side
# Asked of the turn, past the cylinder's 70 deg stop (robot.fixtures.CYLINDER_UNLOCKED_RAD):
# the stop, not the arm, ends it. The arm's IK along the turn reaches ~82 deg.
TURN_RAD = np.deg2rad(80.0)
TURN_STOP_RAD = np.deg2rad(66.0)  # a turn stalled past this is the cylinder's stop
BACK_OFF_M = 0.08
KEY_RISE_M = 0.004  # the bow drawn toward the palm by the closing pinch (see _key_in_hand)
DROPPED_M = 0.03  # the hand-key distance growing this much in the carry: slipped
GRASP_FAILURES = {"empty", "slipped", "mislocalized", "no_contact"}
TOUCH_TIMEOUT_S = 25.0
INSERT_TIMEOUT_S = 60.0  # the spiral alone takes ~25 s to its 10 mm radius
TURN_TIMEOUT_S = 15.0


class UnlockDoorParams(Params):
    localize: Literal["perception", "ground_truth"] = Field(
        "perception", description="where the key's pose comes from (ground_truth: tests)"
    )
    lock_door: bool = Field(
        True, description="lock the door before the robot starts (the episode's set-up)"
    )
    search: bool = Field(True, description="spiral search for the slot (false: push and hope)")
    search_radius_m: float = Field(
        0.010, ge=0.002, le=0.015, description="how far around the first contact to search [m]"
    )
    push_N: float = Field(2.0, ge=0.5, le=8.0, description="axial force while searching [N]")


def _slot_pose(world: World) -> np.ndarray:
    """The locked slot's mouth in the world (the door frame's map pose, the door model's
    slot): y out of the door, x along the slot's width (upright when locked)."""
    T_door = world.body_pose(DOOR)
    x = np.asarray(LOCK_SLOT_WIDTH_LOCKED_DOOR, dtype=float)
    y = np.array([0.0, 1.0, 0.0])
    R = np.column_stack([x, y, np.cross(x, y)])
    return np.asarray(T_door @ make_transform(R, np.asarray(LOCK_SLOT_DOOR_M)), dtype=float)


def build(p: UnlockDoorParams, ctx: TaskContext) -> Node:
    world = ctx.world
    g = GraspRun(ctx, KEY, strategy_for(KEY))
    plan: dict[str, Any] = {}

    def check_request() -> bool:
        if KEY not in world.objects or DOOR not in getattr(world, "fixtures", {}):
            return ctx.fail("not_found", f"no door and key in scene {world.scene!r} ({SCENE!r})")
        door = world.fixtures[DOOR]
        if not isinstance(door, Door):
            return ctx.fail("invalid_target", f"fixture {DOOR!r} is not a door")
        if p.lock_door:
            door.set_locked(True)  # applied at the next physics step; state() reports it
        s = world.fixture_state(DOOR)
        if not s["locked"] or s["door_angle_deg"] > 1.0:
            return ctx.fail("invalid_target", "the door is not shut and locked: nothing to unlock")
        pos, _ = world.object_pose(KEY)
        g.rec.z0_m, g.rec.t0_s = float(pos[2]), world.now()
        return True

    def find() -> Node:
        if p.localize == "perception":
            dp = DetectObjectsParams.model_construct(survey=True, objects=[KEY], tolerance_m=0.2)
            return build_detect(dp, ctx)

        def truth() -> bool:
            with ctx.phase("perception"):
                pos, quat = world.object_pose(KEY)
                T = make_transform(quat_wxyz_to_matrix(quat), pos)
                ctx.blackboard["localizations"] = {KEY: Localization(KEY, T, 1.0, 1.0, 0.0)}
                ctx.blackboard["object_pose"] = T
            return True

        return Behavior(truth, name="localize(key)")

    def open_hand() -> bool:
        h = g.hand_open
        world.set_hand(list(h.prox_rad), h.spread_rad, h.torque_scale)
        return True

    def no_grasp() -> bool:
        why, detail = ctx.failure_reason, ctx.failure_detail
        if why in GRASP_FAILURES:
            return ctx.fail("no_grasp", f"{why}: {detail}")
        return False

    def plan_unlock() -> bool:
        with ctx.phase("planning"):
            T_slot = _slot_pose(world)
            axis = -T_slot[:3, 1]  # into the door
            flip = bool(plan.get("flip", False))
            if "T_tool_key_lift" not in plan:  # where the fingers have it, from the lift
                plan["T_tool_key_lift"] = _key_in_hand(world, g, ctx.blackboard["object_pose"])
            T_tool_key = np.array(plan["T_tool_key_lift"])
            if flip:
                T_tool_key[:3, :3] = T_tool_key[:3, :3] @ np.diag([-1.0, -1.0, 1.0])
            tip_tool = T_tool_key[:3, :3] @ np.asarray(KEY_TIP_KEY_M) + T_tool_key[:3, 3]
            mouth = T_slot[:3, 3]
            found = _insertion_branch(world, T_slot, T_tool_key, tip_tool)
            if found is None:
                return ctx.fail(
                    "unreachable", "no arm branch carries the key into the lock and turns it"
                )
            plan.update(found)
            plan.update(
                T_slot=T_slot, axis=axis, tip_tool=tip_tool, mouth=mouth, T_tool_key=T_tool_key
            )
            if not flip:  # measured in the grasp, not after a first try at the lock
                plan["hold_m"] = float(
                    np.linalg.norm(world.object_pose(KEY)[0] - world.true_ee_pose()[:3, 3])
                )
            ctx.result["key_in_hand_mm"] = np.round(T_tool_key[:3, 3] * 1e3, 1).tolist()
            ctx.blackboard["place_pose"] = found["T_pre"].tolist()
        return True

    def come_in() -> Behavior:
        def make() -> LinearMove:
            return LinearMove(g.rr(), plan["T_pre"][:3, 3], speed_m_s=0.06, hand=hand_hold)

        return controller_leaf(ctx, "come_in", make, 6.0)

    def key_in_hand() -> bool:
        d = float(np.linalg.norm(world.object_pose(KEY)[0] - world.true_ee_pose()[:3, 3]))
        if d > plan["hold_m"] + DROPPED_M:
            return ctx.fail("key_slipped", f"the key left the hand in the carry ({d:.2f} m)")
        return True

    hand_hold = HandCommand(np.array(g.strategy.prox_max_rad), 0.0, g.strategy.torque_scale)

    def refresh_tip() -> np.ndarray:
        """The blade's tip in the tool now: the key sits where the fingers pinch (the carry's
        turn moved it ~1 cm across the fingers; their angles tell by how much)."""
        st = world.state()
        T_tk = np.array(plan["T_tool_key"])
        T_tk[0, 3] = pinch_centre_x_m(st.q_hand_rad, st.joint_names["gripper"])
        plan["tip_tool"] = T_tk[:3, :3] @ np.asarray(KEY_TIP_KEY_M) + T_tk[:3, 3]
        return np.asarray(plan["tip_tool"])

    def touch() -> Node:
        def make() -> FaceTouch:
            refresh_tip()
            return FaceTouch(
                g.rr(),
                hand_hold,
                axis_world=plan["axis"],
                tip_tool_m=plan["tip_tool"],
                offsets_uv_m=[(TOUCH_OFFSET_M, 0.0), (-TOUCH_OFFSET_M, 0.0)],
                u_hint=plan["T_slot"][:3, 2],  # across the slot's narrow side
                max_travel_m=STANDOFF_M + 0.03,
            )

        def touched(t: FaceTouch) -> bool:
            plan["face_s_m"] = t.face_s_m
            n = t.normal_world
            ctx.result["face_tilt_deg"] = float(np.degrees(np.arccos(min(1.0, float(-n @ t.axis)))))
            ctx.result["face_depth_error_mm"] = float(
                (t.face_s_m - plan["mouth"] @ plan["axis"]) * 1e3
            )
            return True

        leaf = controller_leaf(
            ctx, "touch_face", make, TOUCH_TIMEOUT_S, phase="grasp", on_done=touched
        )
        return leaf | Behavior(
            lambda: _rename(ctx, {"no_contact": "no_face_contact"}), name="no_face"
        )

    def insert() -> Behavior:
        def make() -> CompliantInsert:
            refresh_tip()
            return CompliantInsert(
                g.rr(),
                hand_hold,
                axis_world=plan["axis"],
                entry_world=plan["mouth"],
                tip_tool_m=plan["tip_tool"],
                # Past full depth: the shoulder on the plug ends the stroke (`bottom_m`), and
                # the key creeping back in the fingers left it 1.5 mm short of what the
                # cylinder needs when the push stopped at the nominal depth.
                depth_m=KEY_FULL_DEPTH_M + 0.003,
                face_s_m=plan["face_s_m"],
                u_hint=plan["T_slot"][:3, 2],
                search=p.search,
                search_radius_m=p.search_radius_m,
                # The keyway's funnel catches a tip within ~4 mm: a 2.5 mm pitch covers the
                # face twice as fast as the 1.2 mm a bare 1 mm-clearance slot needed.
                search_pitch_m=0.0025,
                push_N=p.push_N,
                depth_tol_m=0.0005,
                bottom_m=KEY_FULL_DEPTH_M - 0.002,
                # The slot's mouth is a 3 mm, 45 deg funnel: a tip sunk into it is caught (the
                # spiral pauses, soft sideways) and slides in; past it, it has dropped in.
                drop_m=0.004,
                pause_s=1.0,
                # A remote centre of compliance at the tip (soft in tilt too): the blade 95 mm
                # out of the pinch, held stiff in tilt, jammed in the slot 5-10 mm short.
                insert_tilt=True,
            )

        def inserted(c: CompliantInsert) -> bool:
            ctx.result.update(
                insert_depth_mm=float(c.depth_reached_m * 1e3),
                search_offset_mm=float(c.search_offset_m * 1e3),
                insert_peak_N=float(c.peak_axial_N),
            )
            return True

        return controller_leaf(
            ctx, "insert_key", make, INSERT_TIMEOUT_S, phase="grasp", on_done=inserted
        )

    def turn() -> Behavior:
        def make() -> CompliantTurn:
            # About +y of the door (counter-clockwise facing it) = about -axis, through the
            # key's tip where the insertion left it.
            T = world.state().T_world_ee
            tip_world = plan["mouth"] + KEY_FULL_DEPTH_M * plan["axis"]
            tip_tool = T[:3, :3].T @ (tip_world - T[:3, 3])
            return CompliantTurn(
                g.rr(),
                hand_hold,
                axis_world=plan["axis"],
                tip_tool_m=tip_tool,
                angle_rad=-TURN_RAD,
                stop_rad=TURN_STOP_RAD,
            )

        def turned(c: CompliantTurn) -> bool:
            ctx.result["turned_deg"] = float(np.degrees(abs(c.turned_rad)))
            return True

        return controller_leaf(ctx, "turn_key", make, TURN_TIMEOUT_S, phase="grasp", on_done=turned)

    def let_go() -> Generator[None, None, bool]:
        h = g.hand_open
        world.set_hand(list(h.prox_rad), h.spread_rad, h.torque_scale)
        t_end = world.now() + 1.0  # fully open before the hand moves off the key
        while world.now() < t_end:
            yield
        return True

    def back_off(distance_m: float, name: str) -> Behavior:
        def make() -> LinearMove:
            p0 = world.state().T_world_ee[:3, 3]
            return LinearMove(
                g.rr(), p0 - distance_m * plan["axis"], speed_m_s=0.04, hand=g.hand_open
            )

        return controller_leaf(ctx, name, make, 6.0)

    def judge() -> bool:
        s = world.fixture_state(DOOR)
        ctx.result.update(
            deadbolt_withdrawn=bool(s["deadbolt_withdrawn"]),
            cylinder_deg=float(s["cylinder_deg"]),
            key_depth_mm=float(s["key_depth_mm"]),
            locked=bool(s["locked"]),
        )
        if not s["deadbolt_withdrawn"]:
            return ctx.fail(
                "bolt_held", f"the cylinder stands at {s['cylinder_deg']:.0f} deg: bolt still out"
            )
        return True

    ready = move_joints_skill(ctx, world.home_configuration(), name="move_to_ready")

    def flip_key() -> bool:
        """A touch that found no face where the blade's tip should meet it: the key is held
        the other way round (its bow is nearly symmetric: localisation may turn it by pi)."""
        if ctx.failure_reason != "no_face_contact" or plan.get("flip"):
            return False
        plan["flip"] = True
        ctx.result["key_flipped"] = True
        ctx.failure_reason = ctx.failure_detail = None
        return True

    def to_lock() -> Node:
        carry = plan_to(ctx, lambda: plan["q_pre"], "carry_plan", ignore=(KEY,), name="plan_carry")
        return (
            Behavior(plan_unlock, name="plan_unlock")
            & Announce(
                carry & execute(ctx, "carry_plan", name="carry") & come_in(),
                "Caution, moving arm",
            )
            & Behavior(key_in_hand, name="key_in_hand")
            & Announce(touch() & insert(), "Inserting the key")
        )

    return (
        Behavior(check_request, name="check_request")
        & (Announce(Loop(find(), max_attempts=3), "Search for the key") * ready)
        & plan_grasp(g, p.localize)
        & Announce(
            Behavior(open_hand, name="open_hand") & approach(g, "planned"), "Caution, moving arm"
        )
        & Announce(grasp_phases(g) | Behavior(no_grasp, name="no_grasp"), "Grasping the key")
        & (to_lock() | (Behavior(flip_key, name="flip_key") & to_lock()))
        & Announce(turn(), "Turning the key")
        & Announce(
            Behavior(let_go, name="let_go") & back_off(BACK_OFF_M, "retreat"), "Releasing the key"
        )
        & Behavior(judge, name="judge")
    )


def rotation_about_axis(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rodrigues' formula: the rotation of `angle_rad` about the unit `axis`."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle_rad) * K + (1.0 - np.cos(angle_rad)) * (K @ K)


def _rename(ctx: TaskContext, names: dict[str, str]) -> bool:
    """Fail on with a task-level name for a primitive's reason (the detail kept)."""
    why = ctx.failure_reason
    if why in names:
        return ctx.fail(names[why], ctx.failure_detail or why)
    return False


def _key_in_hand(world: World, g: GraspRun, T_world_key_loc: np.ndarray) -> np.ndarray:
    """T_tool_key: the localised key against the tool where the fingers closed (the lift was
    straight up, orientation held), corrected by the fingers: its centre where they pinch
    (tool x), its flat sides against them (the blade along tool +y, the key upright)."""
    T_now = world.state().T_world_ee.copy()
    T_close = T_now.copy()
    T_close[2, 3] = g.rec.z_grasp_m
    T = np.linalg.inv(T_close) @ np.asarray(T_world_key_loc, dtype=float)
    st = world.state()
    T[0, 3] = pinch_centre_x_m(st.q_hand_rad, st.joint_names["gripper"])
    # Its depth in the hand from the landing, not from the localised height (which is off by
    # up to 6 mm: the blade's tip then missed the 8 mm search): the tips closed on the table,
    # where the bow's centre lay half its height up, and the pinch drew it KEY_RISE_M toward the
    # palm (4.2 mm on seed 0, ideal and realistic alike).
    T[2, 3] = g.rec.z_grasp_m - (world.table_height_m() + 0.5 * KEY_BOW_SIZE_M[2]) - KEY_RISE_M
    # key x along tool +y, key z against tool z (key up, palm down)
    T[:3, :3] = np.column_stack([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    return T


def _ik_stroke(world: World, poses: list[np.ndarray], tries: int = 6) -> np.ndarray | None:
    """An arm configuration for poses[0] from which every later pose stays solvable step by
    step (IK continued from the step before: the same branch, as the servo will move), or
    None."""
    s = world.state()
    rest = np.concatenate([s.q_hand_rad, s.q_neck])
    for trial in range(tries):
        seed = np.concatenate([world.home_configuration(), rest])
        res = solve_ik(world.robot, poses[0], seed, restarts=8, rng=np.random.default_rng(trial))
        if not res.success:
            continue
        q = np.concatenate([res.q_arm_rad, rest])
        for T in poses[1:]:
            r = solve_ik(world.robot, T, q, restarts=0)
            if not r.success:
                break
            q[:7] = r.q_arm_rad
        else:
            return np.asarray(res.q_arm_rad, dtype=float)
    return None


def _insertion_branch(
    world: World, T_slot: np.ndarray, T_tool_key: np.ndarray, tip_tool: np.ndarray
) -> dict[str, Any] | None:
    """The key-carrying pose before the slot (`T_pre`), the carry's end further out
    (`T_far`) and an arm configuration there from which the stroke in to full depth and the
    turn after it (`TURN_RAD` about the slot's axis through the tip, counter-clockwise facing
    the door) stay solvable, or None. The blade's width goes along the slot's width either way
    round (the key's flat face then faces along the door: the palm sideways); only the palm
    toward +x, the hand on the robot's side of the lock, swings up through the turn."""
    axis = -T_slot[:3, 1]
    width = T_slot[:3, 0]
    mouth = T_slot[:3, 3]
    tip_in = mouth + KEY_FULL_DEPTH_M * axis
    for sign in (1.0, -1.0):
        y = sign * width
        R = np.column_stack([axis, y, np.cross(axis, y)]) @ T_tool_key[:3, :3].T
        far = -STANDOFF_M - CARRY_BACK_M
        poses = [
            make_transform(R, mouth + s_m * axis - R @ tip_tool)
            for s_m in [far, *np.linspace(-STANDOFF_M - 0.05, KEY_FULL_DEPTH_M, 10)]
        ]
        T_in = poses[-1]
        for a in np.linspace(0.0, TURN_RAD, 12)[1:]:
            Rr = rotation_about_axis(-axis, a)
            poses.append(make_transform(Rr @ T_in[:3, :3], Rr @ (T_in[:3, 3] - tip_in) + tip_in))
        q = _ik_stroke(world, poses)
        if q is not None:
            T_pre = make_transform(R, mouth - STANDOFF_M * axis - R @ tip_tool)
            return {"q_pre": q, "T_far": poses[0], "T_pre": T_pre}
    return None


TASK = Task(
    "unlock_door",
    "Unlock door",
    "ARM-S Table I: find the key on the table and grasp it, carry it to the door's lock, find "
    "the plug's face by guarded touches, insert the key by a compliant search, turn it 70 deg "
    "and let go; judged on ground truth (deadbolt withdrawn).",
    UnlockDoorParams,
    build,
    requires=REQUIRES,
    fixtures=frozenset({DOOR}),
)
