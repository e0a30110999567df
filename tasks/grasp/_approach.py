"""The approach to the pre-grasp pose: `planned` (three-layer planner, then tracking) or
`reactive` (envelope + stack of tasks, no planner); both end in a straight descent."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from behaviors import Behavior, Node
from robot import RobotError, rotation_angle_rad, yaw_matrix
from robot.grasping import Envelope, ReactiveConfig, top_envelope
from robot.manipulation import FINGER_REACH_M, LinearMove, natural_ik, top_hand_rotation
from robot.planning import Planner, PlanResult, arm_chain

from ..skills import controller_leaf, execute, reach_envelope, servo_hand_skill
from ._record import Candidate, GraspRun, Pose

DESCEND_M_S = 0.20  # the straight descent onto the pre-grasp pose (it ends in free space)
DESCEND_TIMEOUT_S = 4.0
APPROACH_CLEAR_M = 0.03  # open fingertips this far above the object's top
PLAN_RAISES_M = (None, 0.10, 0.05)  # goals tried: above the object's top, then these raises
REACTIVE_COLUMN_M = (0.02, 0.08)  # reactive envelope: from this far below the pre-grasp to above
REACTIVE_RADIUS_M = 0.03
REACTIVE_POSTURE_GAIN_1_S = 2.0  # fast enough to matter within a ~1 s reach
# Reactive envelope: approach and closing cones. Narrower than top_envelope's 20/25 deg so the
# descent has little left to turn (with 20/25 deg, 6 % of the reactive trials timed out
# turning the wrist); at 8/10 deg DAQP reported the hierarchy infeasible from some starts far
# outside (exitflag 3 on the first step), 12/15 deg did not.
REACTIVE_CONE_DEG = (12.0, 15.0)
SHOULDER_MIN_RAD = 0.15  # reactive approach: q2 kept this far off its singular zero


def approach(g: GraspRun, how: str, servo_hand: bool = False) -> Node:
    """`servo_hand` (opt-in, off in campaigns): after the descent, track the hand in the
    stereo pair and move it so the hand the cameras see reaches the pre-grasp position
    (tasks.skills.servo_hand_skill): the encoder errors are then gone from the last
    centimetres, as on ARM-S (II-C). Where the servo cannot run (the hand not visible or not
    tracked) the grasp continues from the FK pre-grasp, and result["servo_skipped"] says why."""
    if how == "planned":
        node: Node = (
            plan_approach(g)
            & Behavior(lambda: _planned_path_world(g), name="planned_path")
            & execute(g.ctx, "plan", name="approach")
            & _descend_leaf(g, lambda: None)
        )
    else:
        node = reactive_approach(g)
    if not servo_hand:
        return node
    servo = servo_hand_skill(g.ctx, lambda: g.rec.pre()[:3, 3], hand=lambda: g.hand_open)
    measured = Behavior(lambda: _record_pregrasp_error(g, "servoed_"), name="pregrasp")

    def skipped() -> bool:
        # A hand the stereo pair cannot see over the object (the arm hides it from one camera)
        # leaves the FK pre-grasp as it was: the grasp goes on without the correction.
        ctx = g.ctx
        ctx.result["servo_skipped"] = f"{ctx.failure_reason}: {ctx.failure_detail}"
        ctx.failure_reason, ctx.failure_detail = None, None
        return True

    return node & ((servo & measured) | Behavior(skipped, name="servo_skipped"))


def _record_pregrasp_error(g: GraspRun, prefix: str = "") -> bool:
    """result[prefix + "pregrasp_err_mm"]: how far the true hand is from where the plan put it
    relative to the object — (true hand − true object) − (pre-grasp − localised object) — the
    error the fingers meet the object with. Measured on ground truth, for benchmarks."""
    T_obj = g.ctx.blackboard.get("object_pose")  # the pose plan_grasp planned from
    if T_obj is None or g.rec.T_pre is None:
        return True
    planned = np.asarray(g.rec.pre()[:3, 3]) - np.asarray(T_obj, dtype=float)[:3, 3]
    true = g.world.true_ee_pose()[:3, 3] - np.asarray(g.world.object_pose(g.obj)[0], dtype=float)
    e = true - planned
    g.ctx.result[prefix + "pregrasp_err_mm"] = round(float(np.linalg.norm(e)) * 1e3, 3)
    g.ctx.result[prefix + "pregrasp_err_xy_mm"] = round(float(np.linalg.norm(e[:2])) * 1e3, 3)
    return True


def _clear_top_z_m(g: GraspRun) -> float:
    return g.world.table_height_m() + g.object_height_m() + APPROACH_CLEAR_M


def _above(T_pre: Pose, clear_z_m: float) -> Pose:
    """The pre-grasp pose raised (orientation kept) so the open fingertips clear `clear_z_m`."""
    T = np.array(T_pre, dtype=float)
    T[2, 3] = max(T[2, 3], clear_z_m + FINGER_REACH_M)
    return T


def plan_approach(g: GraspRun) -> Behavior:
    """Plan to above the pre-grasp pose with the object as an obstacle (the fingertips clear its
    top by APPROACH_CLEAR_M); the descent onto the pre-grasp is a straight line. A path planned
    straight to the pre-grasp with the object ignored let the open fingers sweep through it
    (2 % of realistic trials knocked the object and never settled). Tries each grasp candidate;
    only if none plans around the object does it fall back to ignoring it."""

    def run() -> bool:
        ctx, world, obj, rec = g.ctx, g.world, g.obj, g.rec
        with ctx.phase("planning"):
            top = _clear_top_z_m(g)
            attempts: list[str] = []
            res: PlanResult | None = None
            # Above the object's top first; near the workspace edge that is out of reach, so
            # then lower stops above the pre-grasp, each still collision-free of the object.
            tries: list[tuple[Candidate, tuple[str, ...], float | None]] = [
                (c, (), r) for r in PLAN_RAISES_M for c in rec.candidates
            ]
            if g.strategy.plan_ignores_object:
                tries += [(c, (obj,), 0.0) for c in rec.candidates]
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
                except RobotError as exc:
                    return ctx.fail("invalid_target", f"plan_approach: {exc}")
                attempts.append(f"{res.reason or res.layer}")
                if res.success:
                    rec.T_pre, rec.T_grasp = T_pre, T_g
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
        return ctx.fail(reason, f"plan_approach: no grasp candidate plans ({attempts})")

    return Behavior(run, name="plan_approach", worker=True)


def _planned_path_world(g: GraspRun) -> bool:
    """The approach's tool positions for the console (blackboard "planned_path_world")."""
    bb = g.ctx.blackboard
    plan = bb.get("plan")
    if isinstance(plan, PlanResult) and plan.path is not None:
        P = np.atleast_2d(np.asarray(plan.path, dtype=float))
        bb["planned_path_world"] = arm_chain(g.world).ee_pose(P)[:, :3, 3].tolist()
    return True


def _descend_leaf(g: GraspRun, turn_to: Callable[[], np.ndarray | None]) -> Behavior:
    """The straight descent onto the pre-grasp position, turning the hand to `turn_to()` (None:
    keep the orientation it has)."""

    def make() -> LinearMove:
        R_goal = turn_to()
        p = g.rec.pre()[:3, 3]
        return LinearMove(g.rr(), p, speed_m_s=DESCEND_M_S, hand=g.hand_open, R_goal=R_goal)

    # The pre-grasp error is recorded as the descent ends (no extra node in the tree).
    return controller_leaf(
        g.ctx, "descend", make, DESCEND_TIMEOUT_S, on_done=lambda _: _record_pregrasp_error(g)
    )


def reactive_approach(g: GraspRun) -> Node:
    """Envelope + stack of tasks to a column above the object (its top cleared by
    APPROACH_CLEAR_M, the object an obstacle), then a straight Cartesian descent onto the
    localised pre-grasp pose. The envelope is built from the localised pose (the record's
    T_pre), never from the simulator's object pose. Where the raised column is out of reach
    (the workspace edge), the column sits 5 cm above the pre-grasp pose, and failing that on it
    with the object allowed to be touched."""
    rec, st = g.rec, g.strategy

    def column_pose() -> Pose:
        if rec.T_column is None:
            world = g.world
            T_pre = np.asarray(rec.pre(), dtype=float)
            raised = np.array(T_pre)
            raised[2, 3] += 0.05
            # The first reachable of: above the object, 5 cm above the pre-grasp (lazily).
            found = (
                (T, clear, natural_ik(world, T))
                for T, clear in ((_above(T_pre, _clear_top_z_m(g)), True), (raised, False))
            )
            T, clear, q = next((f for f in found if f[2] is not None), (T_pre, False, None))
            if q is None:
                q = natural_ik(world, T_pre)
            # The IK solution is kept: it is the posture the lowest level pulls toward.
            rec.T_column, rec.column_clear, rec.q_column = T, clear, q
        return np.asarray(rec.T_column)

    def envelope() -> Envelope:
        T = column_pose()
        below = T[:3, 3] - np.array([0.0, 0.0, REACTIVE_COLUMN_M[0]])
        return top_envelope(
            below,
            REACTIVE_RADIUS_M,
            height_m=(REACTIVE_COLUMN_M[0] - 0.01, REACTIVE_COLUMN_M[1]),
            closing_axis=None if st.yaw_free else T[:3, 0],
            closing_symmetric=st.flip_ok,
            approach_cone_deg=REACTIVE_CONE_DEG[0],
            closing_cone_deg=REACTIVE_CONE_DEG[1],
        )

    def natural_posture() -> np.ndarray:
        # The lowest level pulls toward the column pose's IK solution on the arm's natural
        # branch (seeded at the ready pose): a posture, not a plan (the envelope has priority).
        column_pose()
        q = rec.q_column
        return g.world.home_configuration() if q is None else q

    def shoulder_forward() -> tuple[np.ndarray, np.ndarray]:
        # The min-norm reach from the side-turned ready pose swung the shoulder through its
        # singular q2 = 0 onto the bent-back branch (where the carry then stalls at the base
        # limit: 40 % of the reactive trials). A task bound keeps q2 on the forward side it
        # starts on; the HQP holds joint bounds at its top level.
        lim = g.world.limits
        lo, hi = lim.q_lower[:7].copy(), lim.q_upper[:7].copy()
        if g.world.state().q_arm_rad[1] > SHOULDER_MIN_RAD:
            lo[1] = SHOULDER_MIN_RAD
        return lo, hi

    def obstacle_exempt() -> str | None:
        column_pose()
        return None if rec.column_clear or not st.plan_ignores_object else g.obj

    def grasp_rotation() -> np.ndarray:
        # Straight down onto the exact pre-grasp pose; the orientation turns from what the
        # envelope's cones left to the grasp's. The closing cone is symmetric, so the hand may
        # arrive turned by pi from the candidate; where the grasp allows it the nearer of the
        # two is taken (turning the wrist half a turn ran it into its limit), and a round
        # object keeps the yaw it has.
        T_pre = np.asarray(rec.pre(), dtype=float)
        R_now = g.world.state().T_world_ee[:3, :3]
        if st.yaw_free:
            options = [top_hand_rotation(float(np.arctan2(R_now[1, 0], R_now[0, 0])))]
        elif st.yaw_flips:
            options = [T_pre[:3, :3], T_pre[:3, :3] @ yaw_matrix(np.pi)]
        else:
            options = [T_pre[:3, :3]]
        R_goal = min(options, key=lambda R: rotation_angle_rad(R_now.T @ R))
        rec.T_pre, rec.T_grasp = (_turned(T, R_goal) for T in (rec.pre(), rec.grasp()))
        return R_goal

    return reach_envelope(
        g.ctx,
        envelope,
        target=obstacle_exempt,
        config=ReactiveConfig(posture_gain_1_s=REACTIVE_POSTURE_GAIN_1_S),
        posture=natural_posture,
        joint_bounds=shoulder_forward,
        name="reach_envelope",
    ) & _descend_leaf(g, grasp_rotation)


def _turned(T: Pose, R: np.ndarray) -> Pose:
    out = np.array(T, dtype=float)
    out[:3, :3] = R
    return out
