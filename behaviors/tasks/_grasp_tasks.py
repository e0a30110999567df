"""Tasks `grasp(object)` and `grasp_and_place(object, target)` (ARM-S III, Table I).

Composed in the paper's style::

    Announce(find, "Search for <object>") * move_to_ready
    & plan_grasp & Announce(approach, "Caution, moving arm")
    & land & close & lift                               (compliant primitives, phase "grasp")
    & (carry * watch) & place & retreat & judge         (grasp_and_place only)

`find` is the `detect_objects` tree restricted to the object (phase "perception"). The
approach to the pre-grasp pose is `planned` (the three-layer planner, then tracking) or
`reactive` (robot.grasping's reach_envelope leaf, then a pose servo); the compliant primitives
of robot.manipulation run as generator leaves that step a controller every tick. Success is
judged on simulated ground truth: lifted >= 5 cm (else ``slipped``), no object-table contact
between lift and place (else ``dragged``), still in the hand until touch-down (else
``dropped``), at rest on the target sheet after release (else ``off_target``). A grasp that
fails while the localised pose was > 2 cm off is classified ``mislocalized``.

Blackboard keys for the console: "planned_path_world" (N×3 tool positions of the approach)
and "grasp_pose" (4×4 list), besides the perception keys.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, Loop, Node
from robot import (
    BENCH_OBJECTS,
    BenchObject,
    RobotError,
    make_transform,
    quat_wxyz_to_matrix,
    rotation_angle_rad,
    solve_ik,
    yaw_matrix,
)
from robot.manipulation import (
    FINGER_REACH_M,
    Command,
    CompliantGrasp,
    CompliantPlacement,
    CompliantRelease,
    CompliantRetreat,
    GraspStrategy,
    HandCommand,
    LinearMove,
    grasp_frame,
    object_mass_kg,
    strategy_for,
    top_hand_rotation,
)
from robot.perception import Localization
from robot.planning import Planner, PlanResult, ResolvedRate, arm_chain

from ._catalog import CATALOG, Task
from ._context import TaskContext
from ._motion_tasks import Params
from ._perception_tasks import DetectObjectsParams
from ._perception_tasks import _build as build_detect
from ._planning_skills import execute
from ._skills import move_joints_skill

ObjectName = BenchObject
Finite = Annotated[float, Field(allow_inf_nan=False)]
LIFT_MIN_M = 0.05
MISLOCALIZED_M = 0.02
CARRY_HEIGHT_M = 0.12  # object bottom above the table while carried
TICK_S = 0.02
TABLE_MARGIN_M = 0.03
REACTIVE_COLUMN_M = (0.02, 0.08)  # reactive envelope: from this far below the pre-grasp to above
REACTIVE_RADIUS_M = 0.03
HOOK_FLOOR_N = 3.0  # the least wrist load the retreat takes for a hooked object
DESCEND_M_S = 0.20  # the straight descent onto the pre-grasp pose (it ends in free space)
APPROACH_CLEAR_M = 0.03  # planned approach: open fingertips this far above the object's top
REACTIVE_POSTURE_GAIN_1_S = 2.0  # fast enough to matter within a ~1 s reach
# Reactive envelope: approach and closing cones. Narrower than top_envelope's 20/25 deg so the
# descent has little left to turn; at 8/10 deg DAQP reported the hierarchy infeasible from some
# starts far outside (exitflag 3 on the first step), 12/15 deg did not.
REACTIVE_CONE_DEG = (12.0, 15.0)
SHOULDER_MIN_RAD = 0.15  # reactive approach: q2 kept this far off its singular zero


class GraspParams(Params):
    object: ObjectName = Field(..., description="which Table I object to grasp")
    approach: Literal["planned", "reactive"] = Field(
        "planned", description="planned: three-layer planner; reactive: envelope + SoT QP"
    )
    localize: Literal["perception", "ground_truth"] = Field(
        "perception", description="where the object pose comes from (ground_truth: tests)"
    )


class GraspAndPlaceParams(GraspParams):
    target: str = Field("target_paper", description="a body to place on (default the sheet)")
    target_xy: list[Finite] | None = Field(
        None, min_length=2, max_length=2, description="place at this table point instead [m]"
    )


def _fail(ctx: TaskContext, reason: str, detail: str) -> bool:
    ctx.result["failure_detail"] = detail
    return ctx.fail(reason, detail)


def _leaf_loop(
    ctx: TaskContext,
    name: str,
    make: Callable[[], Any],
    timeout_s: float,
    phase: str = "grasp",
    on_done: Callable[[Any], bool] | None = None,
    watch: Callable[[], str | None] | None = None,
) -> Behavior:
    """A generator leaf stepping a robot.manipulation primitive every tick."""

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        try:
            prim = make()
        except (RobotError, KeyError, ValueError) as exc:
            return _fail(ctx, "invalid_target", f"{name}: {exc}")
        deadline = world.now() + timeout_s
        with ctx.phase(phase):
            try:
                while True:
                    if world.estopped:
                        return _fail(ctx, "estop", f"{name}: the e-stop is latched")
                    s = world.state()
                    cmd: Command = prim.step(s)
                    if cmd.hand is not None:
                        h = cmd.hand
                        world.set_hand(list(h.prox_rad), h.spread_rad, h.torque_scale)
                    if prim.failed:
                        world.hold()
                        return _fail(ctx, prim.failed, f"{name}: {prim.detail}")
                    if prim.done:
                        world.hold()
                        return on_done(prim) if on_done else True
                    if watch is not None and (why := watch()) is not None:
                        world.hold()
                        return _fail(ctx, why, f"{name}: {why}")
                    if world.now() > deadline:
                        world.hold()
                        extra = f" ({prim.status()})" if hasattr(prim, "status") else ""
                        return _fail(
                            ctx, "timeout", f"{name}: did not finish in {timeout_s} s{extra}"
                        )
                    with world.lock:
                        if cmd.qd_arm is None:
                            world.controller.hold_arm(world.controller.q_hold)
                        else:
                            world.controller.set_arm_velocity(cmd.qd_arm, s.q_arm_rad)
                    yield
            finally:
                if not world.estopped and world.controller.mode.value == "velocity":
                    world.hold()

    return Behavior(run, name=name, on_pause=lambda: ctx.world.hold())


def _build_grasp(p: GraspParams, ctx: TaskContext, place: GraspAndPlaceParams | None) -> Node:
    world = ctx.world
    obj = p.object
    st: GraspStrategy = strategy_for(obj)
    table_z = world.table_height_m()
    bb = ctx.blackboard
    rec: dict[str, Any] = {}

    def rr() -> ResolvedRate:
        return ResolvedRate(arm_chain(world))

    # -- checks before anything moves ------------------------------------------------------
    def precheck() -> bool:
        if obj not in world.objects:
            return _fail(ctx, "not_detected", f"{obj} is not in this scene")
        pos, _ = world.object_pose(obj)
        rec["z0"] = float(pos[2])
        rec["t0"] = world.now()
        if pos[2] - table_z > _object_height(world, obj) + 0.03:
            return _fail(ctx, "already_grasped", f"{obj} is off the table (already grasped?)")
        if place is not None:
            xy = _target_xy(world, place)
            if xy is None:
                return _fail(ctx, "invalid_target", f"unknown target body {place.target!r}")
            if not _on_table(world, xy):
                return _fail(
                    ctx, "invalid_target", f"target {np.round(xy, 3).tolist()} is off the table"
                )
            rec["target_xy"] = xy
            if not _reachable_above(world, xy, st):
                return _fail(
                    ctx, "unreachable", f"no arm pose reaches above {np.round(xy, 3).tolist()}"
                )
        return True

    # -- perception -------------------------------------------------------------------------
    if p.localize == "perception":
        find: Node = build_detect(DetectObjectsParams(objects=[obj], tolerance_m=0.2), ctx)
    else:

        def truth() -> bool:
            with ctx.phase("perception"):
                pos, quat = world.object_pose(obj)
                bb["object_pose"] = make_transform(quat_wxyz_to_matrix(quat), pos)
            return True

        find = Behavior(truth, name=f"localize({obj})")
    ready = move_joints_skill(ctx, world.home_configuration(), name="move_to_ready")

    def plan_grasp() -> bool:
        with ctx.phase("planning"):
            if p.localize == "perception":
                locs: dict[str, Localization] = bb.get("localizations", {})
                if obj not in locs:
                    return _fail(ctx, "not_detected", f"{obj} was not localised")
                T_obj = np.asarray(locs[obj].T_world_object, dtype=float)
                bb["object_pose"] = T_obj
            T_obj = bb["object_pose"]
            pos, _ = world.object_pose(obj)
            rec["loc_err_m"] = float(np.linalg.norm(T_obj[:3, 3] - pos))
            ctx.result["localization_error_mm"] = rec["loc_err_m"] * 1e3
            rec["candidates"] = _grasp_candidates(world, st, T_obj, _object_height(world, obj))
            rec["T_pre"], rec["T_grasp"] = rec["candidates"][0]
            bb["grasp_pose"] = rec["T_grasp"].tolist()
        return True

    # -- approach ----------------------------------------------------------------------------
    def path_world() -> bool:
        plan = bb.get("plan")
        if isinstance(plan, PlanResult) and plan.path is not None:
            P = np.atleast_2d(np.asarray(plan.path, dtype=float))
            bb["planned_path_world"] = arm_chain(world).ee_pose(P)[:, :3, 3].tolist()
        return True

    def set_open() -> bool:
        world.set_hand(list(st.pre_close_rad), st.spread_rad, st.torque_scale)
        return True

    open_hand = Behavior(set_open, name="open_hand")
    hand_open = HandCommand(np.array(st.pre_close_rad), st.spread_rad, st.torque_scale)
    if p.approach == "planned":
        approach: Node = (
            _plan_approach(ctx, obj, st, rec)
            & Behavior(path_world, name="planned_path")
            & execute(ctx, "plan", name="approach")
            & _leaf_loop(ctx, "descend", lambda: _descend(rr(), rec, hand_open), 4.0, "motion")
        )
    else:
        approach = _reactive_approach(ctx, obj, st, rec, hand_open)

    # -- compliant grasp ---------------------------------------------------------------------
    hand_closed = HandCommand(np.array(st.prox_max_rad), st.spread_rad, st.torque_scale)

    def make_land() -> Any:
        if st.side or st.landing == "none":
            return LinearMove(rr(), rec["T_grasp"][:3, 3], speed_m_s=0.08, hand=hand_open)
        return CompliantPlacement(rr(), hand_open, expected_z_m=float(rec["T_grasp"][2, 3]))

    def make_close() -> CompliantGrasp:
        return CompliantGrasp(
            rr(),
            st.spread_rad,
            torque_scale=st.torque_scale,
            close_rate_rad_s=st.close_rate_rad_s,
            prox_max_rad=np.array(st.prox_max_rad),
            keep_contact=st.keep_contact and not st.side,
        )

    def closed(prim: CompliantGrasp) -> bool:
        rec["z_grasp"] = float(world.state().T_world_ee[2, 3])
        ctx.result["fingers_in_contact"] = prim.contact.tolist()
        return True

    def make_lift() -> LinearMove:
        p0 = world.state().T_world_ee[:3, 3]
        return LinearMove(rr(), p0 + np.array([0, 0, st.lift_m]), hand=hand_closed)

    def lifted(_: Any) -> bool:
        pos, _q = world.object_pose(obj)
        rise = float(pos[2] - rec["z0"])
        ctx.result["lift_m"] = rise
        if rise < LIFT_MIN_M:
            return _grasp_failure(ctx, rec, "slipped", f"{obj} rose {rise * 100:.1f} cm, not 5")
        # On t_total_s's clock: simulated seconds plus the compute the robot waited for
        # (fast mode stops simulated time while perception and planning run).
        waited = sum(ctx.timings[k]["wall_s"] for k in ("perception", "planning"))
        ctx.result["t_lifted_sim_s"] = world.now() - rec["t0"]
        ctx.result["t_lifted_s"] = world.now() - rec["t0"] + waited
        bb["object_in_hand"] = True
        return True

    def landed(prim: Any) -> bool:
        # The free hand's F/T baseline (a placement measures it before touching down): the
        # retreat tells a hooked object from fingertips that pressed on it by this.
        rec["free_f_z"] = getattr(prim, "free_force_z_N", None)
        return True

    land = _leaf_loop(ctx, "compliant_landing", make_land, 8.0, on_done=landed)
    close = _leaf_loop(ctx, "compliant_grasp", make_close, 6.0, on_done=closed)
    lift = _leaf_loop(ctx, "lift", make_lift, 6.0, phase="grasp", on_done=lifted)

    def on_fail_reclassify(node: Node) -> Node:
        return node

    grasp = land & close & lift
    tree: Node = (
        Behavior(precheck, name="check_request")
        & (Announce(Loop(find, max_attempts=3), f"Search for {obj.replace('_', ' ')}") * ready)
        & Behavior(plan_grasp, name="plan_grasp")
        & Announce(open_hand & approach, "Caution, moving arm")
        & Announce(grasp, f"Grasping {obj.replace('_', ' ')}")
    )
    if place is None:

        def judge_grasp() -> bool:
            ctx.result["object_final_z_m"] = float(world.object_pose(obj)[0][2])
            return True

        return tree & Behavior(judge_grasp, name="judge")

    # -- carry, place, retreat --------------------------------------------------------------
    def watch() -> str | None:
        if world.contact_force_between(obj, "table") > 0.0:
            return "dragged"
        d = np.linalg.norm(world.object_pose(obj)[0] - world.true_ee_pose()[:3, 3])
        if d > rec.setdefault("hand_dist", d) + 0.05:
            return "dropped"
        return None

    def carry_goal() -> np.ndarray:
        T = world.state().T_world_ee.copy()
        pos, _ = world.object_pose(obj)  # only for the hand-object offset estimate
        del pos
        off = T[:3, 3] - bb["object_pose"][:3, 3]
        xy = rec["target_xy"]
        T[:2, 3] = xy + off[:2]
        T[2, 3] = max(T[2, 3], rec["z_grasp"] + CARRY_HEIGHT_M - 0.02)
        rec["carry_from"] = world.state().T_world_ee[:3, 3].copy()
        return T

    def make_carry() -> LinearMove:
        T = carry_goal()
        rec["T_carry"] = T
        return LinearMove(rr(), T[:3, 3], speed_m_s=0.25, hand=hand_closed)

    def carried(_: Any) -> bool:
        ctx.result["carry_m"] = float(
            np.linalg.norm(world.state().T_world_ee[:2, 3] - rec["carry_from"][:2])
        )
        return True

    carry = _leaf_loop(ctx, "carry", make_carry, 10.0, phase="motion", on_done=carried, watch=watch)

    def make_release() -> CompliantRelease:
        mass = object_mass_kg(world, obj)
        surface_z = table_z  # the sheet lies flush on the table
        return CompliantRelease(
            rr(),
            hand_open,
            contact_N=max(0.4, 0.4 * 9.81 * mass),
            expected_palm_z_m=surface_z + (rec["z_grasp"] - table_z),
            max_below_m=0.12,
            sink_m=st.release_sink_m,
            open_rate_rad_s=st.release_open_rad_s,
        )

    release = _leaf_loop(ctx, "compliant_release", make_release, 10.0, watch=None)

    def make_retreat() -> CompliantRetreat:
        rec["rest_z"] = float(world.object_pose(obj)[0][2])
        mass = object_mass_kg(world, obj)
        return CompliantRetreat(
            rr(),
            hand_open,
            # A hooked object hangs its whole weight on the wrist; the F/T wanders ~2 N as
            # the tips leave the surface, so light objects (the 60 g ball) need the floor.
            load_N=max(HOOK_FLOOR_N, 0.5 * 9.81 * mass),
            free_f_z_N=rec.get("free_f_z"),
        )

    def came_along() -> str | None:
        # Ground truth: an object carried up with the opened hand was not released, even if it
        # falls off later and lands on the sheet (the retreat's own recovery acts at 4 cm).
        return "not_released" if world.object_pose(obj)[0][2] > rec["rest_z"] + 0.06 else None

    retreat = _leaf_loop(ctx, "retreat", make_retreat, 8.0, phase="motion", watch=came_along)

    def judge() -> bool:
        world.run_for(0.0)
        pos, _ = world.object_pose(obj)
        paper = world.body_pose("target_paper") if place.target == "target_paper" else None
        xy = rec["target_xy"]
        ctx.result["placed_xy"] = pos[:2].tolist()
        ctx.result["place_error_m"] = float(np.linalg.norm(pos[:2] - xy))
        if pos[2] - table_z > _object_height(world, obj) + 0.02:
            return _fail(ctx, "dropped", f"{obj} is not resting on the table")
        if paper is not None:
            d = paper[:3, :3].T @ (pos - paper[:3, 3])
            if abs(d[0]) > 0.1397 or abs(d[1]) > 0.10795:
                return _fail(ctx, "off_target", f"{obj} landed off the sheet ({d[:2].round(3)})")
        elif ctx.result["place_error_m"] > 0.1:
            return _fail(ctx, "off_target", f"{obj} is {ctx.result['place_error_m']:.2f} m off")
        return True

    return (
        tree
        & Announce(carry, "Caution, moving arm")
        & Announce(release, "Placing")
        & retreat
        & Behavior(judge, name="judge")
    )


def _grasp_failure(ctx: TaskContext, rec: dict[str, Any], reason: str, detail: str) -> bool:
    if rec.get("loc_err_m", 0.0) > MISLOCALIZED_M:
        return _fail(
            ctx, "mislocalized", f"{detail} (localised {rec['loc_err_m'] * 1e3:.0f} mm off)"
        )
    return _fail(ctx, reason, detail)


def _grasp_candidates(
    world: Any, st: GraspStrategy, T_obj: np.ndarray, height_m: float
) -> list[tuple[np.ndarray, np.ndarray]]:
    """(T_pre, T_grasp) choices, best first: the strategy's hand yaw nearest the arm's
    neutral wrist, then turned by pi where the hand's symmetry allows it; a choice reached only
    on the bent-back branch (see `natural_ik`) goes after those, one the arm cannot reach last."""
    table_z = world.table_height_m()
    if st.yaw_free:
        # Round about its vertical axis: the hand may take any yaw; every 20 deg is tried
        # (with the tripod's 120 deg symmetry that covers all distinct grasps).
        cands = []
        for yaw in np.deg2rad(np.arange(0.0, 120.0, 20.0)):
            T = np.array(T_obj, dtype=float)
            T[:3, :3] = T[:3, :3] @ yaw_matrix(yaw)
            cands.append(grasp_frame(st, T, table_z, height_m, None))
    else:
        refs = [0.0, np.pi] if st.yaw_flips else [0.0]
        cands = [grasp_frame(st, T_obj, table_z, height_m, r) for r in refs]

    def rank(c: tuple[np.ndarray, np.ndarray]) -> int:
        q = natural_ik(world, c[0])
        return 2 if q is None else (0 if q[1] > 0.0 else 1)

    return sorted(cands, key=rank)  # stable: the preference order within a rank


def natural_ik(world: Any, T_world_tool: np.ndarray) -> np.ndarray | None:
    """An arm configuration for a tool pose on the arm's natural branch, or None.

    The WAM reaches most table poses two ways: shoulder forward (q2 > 0) or bent back over
    the top with the base turned ~pi further (q2 < 0). From the ready pose (arm turned to the
    side) IK and the planner's nearest-in-C-space ranking often picked the second, which
    leaves the base joint at its limit, so the carry toward the target stalled (4 % of the
    planned trials). Seeding at the ready pose turned to face the target finds the first.
    """
    s = world.state()
    q_home = world.home_configuration()
    q = np.concatenate([q_home, s.q_hand_rad, s.q_neck])
    p_home = world.robot.frame_pose(q, world.robot_spec.ee_site)[:3, 3]
    p = np.asarray(T_world_tool)[:3, 3]
    seed = q.copy()
    seed[0] = q_home[0] + np.arctan2(p[1], p[0]) - np.arctan2(p_home[1], p_home[0])
    lo, hi = world.limits.q_lower[0], world.limits.q_upper[0]
    seed[0] = float(np.clip(np.angle(np.exp(1j * seed[0])), lo, hi))
    best: np.ndarray | None = None
    for restarts in (0, 6):
        res = solve_ik(
            world.robot, T_world_tool, seed, restarts=restarts, rng=np.random.default_rng(0)
        )
        if res.success:
            q_arm = np.asarray(res.q_arm_rad, dtype=float)
            if q_arm[1] > 0.0:
                return q_arm
            best = q_arm if best is None else best
    return best


def _above(T_pre: np.ndarray, clear_z_m: float) -> np.ndarray:
    """The pre-grasp pose raised (orientation kept) so the open fingertips clear `clear_z_m`."""
    T = np.array(T_pre, dtype=float)
    T[2, 3] = max(T[2, 3], clear_z_m + FINGER_REACH_M)
    return T


def _plan_approach(ctx: TaskContext, obj: str, st: GraspStrategy, rec: dict[str, Any]) -> Behavior:
    """Plan to above the pre-grasp pose with the object as an obstacle (the fingertips clear its
    top by APPROACH_CLEAR_M); the descent onto the pre-grasp is a straight line. A path planned
    straight to the pre-grasp with the object ignored let the open fingers sweep through it
    (2 % of realistic trials knocked the object and never settled). Tries each grasp candidate;
    only if none plans around the object does it fall back to ignoring it."""

    def run() -> bool:
        world = ctx.world
        with ctx.phase("planning"):
            top = world.table_height_m() + _object_height(world, obj) + APPROACH_CLEAR_M
            attempts: list[str] = []
            res: PlanResult | None = None
            # Above the object's top first; near the workspace edge that is out of reach, so
            # then lower stops above the pre-grasp, each still collision-free of the object.
            raises = [None, 0.10, 0.05]
            tries: list[tuple[tuple[np.ndarray, np.ndarray], tuple[str, ...], float | None]] = [
                (c, (), r) for r in raises for c in rec["candidates"]
            ]
            if st.plan_ignores_object:
                tries += [(c, (obj,), 0.0) for c in rec["candidates"]]
            for (T_pre, T_g), ignore, raise_m in tries:
                if raise_m is None:
                    T_goal = _above(T_pre, top)
                else:
                    T_goal = np.array(T_pre)
                    T_goal[2, 3] += raise_m
                q_nat = natural_ik(world, T_goal)
                # Only a shoulder-forward solution is given as the goal; else the planner picks
                # among its own IK solutions (its ranking beat our single bent-back one).
                goal = q_nat if q_nat is not None and q_nat[1] > 0.0 else T_goal
                try:
                    planner = Planner.from_world(world, ignore=ignore, rng=world.seed)
                    q0 = np.clip(
                        world.state().q_arm_rad, planner.scene.q_lower, planner.scene.q_upper
                    )
                    res = planner.plan(q0, goal)
                except (RobotError, KeyError, TypeError, ValueError) as exc:
                    return _fail(ctx, "invalid_target", f"plan_approach: {exc}")
                attempts.append(f"{res.reason or res.layer}")
                if res.success:
                    rec["T_pre"], rec["T_grasp"] = T_pre, T_g
                    bb = ctx.blackboard
                    bb["plan"], bb["grasp_pose"] = res, T_g.tolist()
                    ctx.result["plan"] = {
                        "layer": res.layer,
                        "time_ms": {k: round(v, 3) for k, v in res.time_ms.items()},
                        "candidates_tried": attempts,
                    }
                    return True
        unreachable = res is None or res.reason == "unreachable"
        reason = "unreachable" if unreachable else "planning_failed"
        return _fail(ctx, reason, f"plan_approach: no grasp candidate plans ({attempts})")

    return Behavior(run, name="plan_approach", worker=True)


def _descend(
    rr: ResolvedRate, rec: dict[str, Any], hand: HandCommand, R_goal: np.ndarray | None = None
) -> LinearMove:
    """The straight descent onto the pre-grasp position (turning the hand to `R_goal`)."""
    p = np.asarray(rec["T_pre"])[:3, 3]
    return LinearMove(rr, p, speed_m_s=DESCEND_M_S, hand=hand, R_goal=R_goal)


def _reactive_approach(
    ctx: TaskContext, obj: str, st: GraspStrategy, rec: dict[str, Any], hand_open: HandCommand
) -> Node:
    """Envelope + stack of tasks to a column above the object (its top cleared by
    APPROACH_CLEAR_M, the object an obstacle), then a straight Cartesian descent onto the
    localised pre-grasp pose. The envelope is built from the localised pose (rec["T_pre"]),
    never from the simulator's object pose. Where the raised column is out of reach (the
    workspace edge), the column sits 5 cm above the pre-grasp pose, and failing that on it with
    the object allowed to be touched, as before."""
    try:
        from robot.grasping import ReactiveConfig, top_envelope

        from ._reactive_skills import reach_envelope
    except ImportError as exc:  # pragma: no cover - the module exists in this tree
        detail = f"reactive approach unavailable: {exc}"
        return Behavior(lambda: ctx.fail("unavailable", detail), name="reach_envelope")

    def column_pose() -> np.ndarray:
        if "T_column" not in rec:
            world = ctx.world
            T_pre = np.asarray(rec["T_pre"], dtype=float)
            top = world.table_height_m() + _object_height(world, obj) + APPROACH_CLEAR_M
            raised = np.array(T_pre)
            raised[2, 3] += 0.05
            # The first reachable of: above the object, 5 cm above the pre-grasp (lazily).
            found = (
                (T, clear, natural_ik(world, T))
                for T, clear in ((_above(T_pre, top), True), (raised, False))
            )
            T, clear, q = next((f for f in found if f[2] is not None), (T_pre, False, None))
            if q is None:
                q = natural_ik(world, T_pre)
            # The IK solution is kept: it is the posture the lowest level pulls toward.
            rec["T_column"], rec["column_clear"], rec["q_column"] = T, clear, q
        return np.asarray(rec["T_column"])

    def envelope() -> Any:
        T = column_pose()
        below = T[:3, 3] - np.array([0.0, 0.0, REACTIVE_COLUMN_M[0]])
        return top_envelope(
            below,
            REACTIVE_RADIUS_M,
            height_m=(REACTIVE_COLUMN_M[0] - 0.01, REACTIVE_COLUMN_M[1]),
            closing_axis=None if st.yaw_free else T[:3, 0],
            closing_symmetric=st.flip_ok,
            # Narrower than the defaults: with 20/25 deg, 6 % of the reactive trials timed out
            # turning the wrist during the descent.
            approach_cone_deg=REACTIVE_CONE_DEG[0],
            closing_cone_deg=REACTIVE_CONE_DEG[1],
        )

    def natural_posture() -> Any:
        # The lowest level pulls toward the column pose's IK solution on the arm's natural
        # branch (seeded at the ready pose): a posture, not a plan (the envelope has priority).
        column_pose()
        q = rec["q_column"]
        return ctx.world.home_configuration() if q is None else q

    def shoulder_forward() -> tuple[np.ndarray, np.ndarray]:
        # The min-norm reach from the side-turned ready pose swung the shoulder through its
        # singular q2 = 0 onto the bent-back branch (where the carry then stalls at the base
        # limit: 40 % of the reactive trials). A task bound keeps q2 on the forward side it
        # starts on; the HQP holds joint bounds at its top level.
        lim = ctx.world.limits
        lo, hi = lim.q_lower[:7].copy(), lim.q_upper[:7].copy()
        if ctx.world.state().q_arm_rad[1] > SHOULDER_MIN_RAD:
            lo[1] = SHOULDER_MIN_RAD
        return lo, hi

    def obstacle_exempt() -> str | None:
        column_pose()
        return None if rec["column_clear"] or not st.plan_ignores_object else obj

    def descend() -> LinearMove:
        # Straight down onto the exact pre-grasp pose; the orientation turns from what the
        # envelope's cones left to the grasp's. The closing cone is symmetric, so the hand may
        # arrive turned by pi from the candidate; where the grasp allows it the nearer of the
        # two is taken (turning the wrist half a turn ran it into its limit), and a round
        # object keeps the yaw it has.
        T_pre = np.asarray(rec["T_pre"], dtype=float)
        R_now = ctx.world.state().T_world_ee[:3, :3]
        if st.yaw_free:
            options = [top_hand_rotation(float(np.arctan2(R_now[1, 0], R_now[0, 0])))]
        elif st.yaw_flips:
            options = [T_pre[:3, :3], T_pre[:3, :3] @ yaw_matrix(np.pi)]
        else:
            options = [T_pre[:3, :3]]
        R_goal = min(options, key=lambda R: rotation_angle_rad(R_now.T @ R))
        for key in ("T_pre", "T_grasp"):
            rec[key] = np.array(rec[key], dtype=float)
            rec[key][:3, :3] = R_goal
        return _descend(ResolvedRate(arm_chain(ctx.world)), rec, hand_open, R_goal)

    return reach_envelope(
        ctx,
        envelope,
        target=obstacle_exempt,
        config=ReactiveConfig(posture_gain_1_s=REACTIVE_POSTURE_GAIN_1_S),
        posture=natural_posture,
        joint_bounds=shoulder_forward,
        name="reach_envelope",
    ) & _leaf_loop(ctx, "descend", descend, 4.0, "motion")


def _object_height(world: Any, name: str) -> float:
    for o in world.objects_info():
        if o.name == name:
            return float(o.size_m[2])
    return 0.0


def _target_xy(world: Any, p: GraspAndPlaceParams) -> np.ndarray | None:
    if p.target_xy is not None:
        return np.asarray(p.target_xy, dtype=float)
    try:
        return np.asarray(world.body_pose(p.target), dtype=float)[:2, 3]
    except (RobotError, KeyError, ValueError):
        return None


def _on_table(world: Any, xy: np.ndarray) -> bool:
    return bool(
        0.2 + TABLE_MARGIN_M <= xy[0] <= 1.0 - TABLE_MARGIN_M and abs(xy[1]) <= 0.6 - TABLE_MARGIN_M
    )


def _reachable_above(world: Any, xy: np.ndarray, st: GraspStrategy) -> bool:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [xy[0], xy[1], world.table_height_m() + 0.30]
    s = world.state()
    q = np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck])
    res = solve_ik(world.robot, T, q, rng=np.random.default_rng(0))
    return bool(res.success or res.pos_err_m < 0.01)


def _grasp(p: GraspParams, ctx: TaskContext) -> Node:
    return _build_grasp(p, ctx, None)


def _grasp_and_place(p: GraspAndPlaceParams, ctx: TaskContext) -> Node:
    return _build_grasp(p, ctx, p)


CATALOG.register(
    Task(
        "grasp",
        "Grasp object",
        "Find the object, approach it (planned or reactive), land the fingertips on the table "
        "compliantly, close while keeping the table contact, and lift it >= 5 cm.",
        GraspParams,
        _grasp,
    )
)
CATALOG.register(
    Task(
        "grasp_and_place",
        "Grasp and place",
        "ARM-S Table I: grasp the object, carry it without dragging, set it down on the target "
        "sheet with a compliant release, open and retreat; judged on ground truth.",
        GraspAndPlaceParams,
        _grasp_and_place,
    )
)

assert set(ObjectName.__args__) == set(BENCH_OBJECTS), "keep the object list in step"  # type: ignore[attr-defined]
