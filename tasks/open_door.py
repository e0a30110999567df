"""Task `open_door` (ARM-S Table I, "open door": 88 % of 36): grasp the lever handle, turn it
until the latch lets go, pull the door open along its arc, let go.

Finding the handle: the door is a fixture of the building, not an object on the table: its
frame stands where the robot's map has it (`World.body_pose("door")`, the fixed frame body, as a
real robot is told where the doors of its room are), and the handle and lock sit where the
door's model puts them on the leaf (robot.fixtures' DOOR_* constants). Perception checks the
map rather than replacing it: the head looks at the handle and the depth view must show the
closed leaf's face where the map says (`not_found` otherwise). It does not correct the
handle's pose: the head camera's calibration error (~1 cm, ~0.5 deg, more than the map's error
of a fixed frame in the robot's base frame) would come in with it, and the grasp and the
compliant turn and pull absorb the centimetre a handle may be off.

The hand comes at the lever from the robot's side, palm toward the leaf, its finger axis
vertical (finger 3 above the bar, fingers 1-2 below), the palm first 18.5 then 8.5 cm out from
the bar (the open fingers are 13.6 cm long: their tips stop short of the leaf behind the bar's
75 mm standoff); it moves in straight, and the fingers close round the bar with the wrist soft
(`WrapClose`), so they draw the hand onto the bar and centre it instead of squeezing against a
stiff arm. The turn (`LeverTurn`) rotates the hand about the lever's pivot axis, which the
wrist roll does, while the hand's translation in the lever's plane is soft (eq. 5 with a
compliant wrist: the servo's stiffness scaled down there, robot.grasping's
`CartesianImpedance`), so a pivot a few mm off does not fight the lever; the rotation slows to
a stop as the wrist's load against it nears `LEVER_FORCE_MAX_N` (force-limited turning). The
lever angle is the hand's own rotation since the grasp (the task's sensing: no ground truth);
the latch counts as released at `LATCH_RELEASE_DEG` plus a margin. The pull (`ArcPull`) moves
the hand on the arc about the hinge axis (the tangent from where the hand actually is, the
door angle estimated from the hand's bearing about the hinge) with the wrist stiff only along
the arc and in the rotation that keeps the lever down: radially, vertically and in yaw and
roll it gives (`compliance_matrix` over those Jacobian rows), so a hinge estimate a centimetre
off is followed, not fought. (A stiff yaw did fight it: 25 N radially by 28 deg, and 2 of 10
realistic trials stalled.) It stops at `open_deg` (or, stalled, anywhere past 32 deg); the
hand opens and backs away along the palm's axis, and the door closer shuts the door.

Tree::

    check_request
    & (Announce(look_at(handle) & check_door, "Looking at the door") * move_to_ready)
    & plan_grasp & Announce(open_hand & plan_to(pre-grasp) & execute, "Caution, moving arm")
    & Announce(reach_in & close_on_lever, "Grasping the handle")
    & Announce(turn | diagnose, "Turning the handle")
    & Announce(pull | diagnose, "Opening the door")
    & Announce(let_go & back_off, "Letting go") & judge

`diagnose` names a failed turn or pull from the door's state (a judge's reading: the task's
own sensing saw only that the door would not move).

Judged on ground truth (the door fixture's state): success is the latch released during the
episode and the door opened at least `SUCCESS_DEG` (30 deg; the closer shuts it again after
the hand lets go, so the episode's largest angle counts). Failure reasons: ``not_found`` (no
door in the scene, or the depth view does not show it where the map has it), ``unreachable``
(no arm pose at the handle, or along the arc), ``planning_failed`` / ``collision`` ... (the
planner's), ``no_grasp`` (the fingers closed on nothing), ``latch_held`` (the lever would not
turn past the latch's release), ``locked`` (the deadbolt holds the door), ``door_stuck`` (the
latch released but the door did not follow the pull), ``slipped`` (the hand lost the lever),
``not_released`` (the hand still holds the lever at the end), ``not_opened`` (the door opened
less than 30 deg), ``timeout``, ``estop``, ``invalid_target``.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np
from pydantic import Field

from behaviors import Announce, Behavior, Node
from robot import RobotState, make_transform, pose_error
from robot.fixtures import (
    DOOR_HANDLE_GRIP_DOOR_M,
    DOOR_HINGE_DOOR_M,
    DOOR_LEVER_PIVOT_DOOR_M,
    LATCH_RELEASE_DEG,
    Door,
)
from robot.grasping import CartesianImpedance, KinematicState, compliance_matrix
from robot.manipulation import Command, HandCommand, LinearMove, natural_ik, tool_force_world
from robot.perception import PerceptionError, observe
from robot.planning import ResolvedRate, arm_chain

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .skills import controller_leaf, execute, look_at_skill, move_joints_skill, plan_to

FIXTURE = "door"
SCENE = "manip"
REQUIRES = frozenset({"arm", "hand", "neck", "depth_camera"})

SUCCESS_DEG = 30.0  # the judge: the door opened at least this far
ENOUGH_MARGIN_DEG = 2.0  # a pull stalled this far past SUCCESS_DEG (hand-sensed) has done its job
PALM_TO_BAR_M = 0.085  # the palm's face this far in front of the bar's axis when grasped
PRE_GRASP_M = 0.10  # the pre-grasp: the palm this much farther out along the leaf's normal
TURN_MARGIN_DEG = 10.0  # turned this far past the latch's release (the lever's stop is at 60)
TURN_RATE_RAD_S = 0.6
LEVER_FORCE_MAX_N = 35.0  # the turn holds while the wrist feels more than this
TURN_LAG_MAX_RAD = np.deg2rad(20.0)  # the hand this far behind its command: the lever is stuck
PULL_SPEED_M_S = 0.10
DOOR_FORCE_MAX_N = 45.0  # the pull pushes no harder; past it for STUCK_S, the door is stuck
STUCK_S = 1.5
SOFT_SCALE = 0.15  # the compliant wrist's share of the servo's stiffness (the turn)
PULL_SOFT_SCALE = 0.03  # ... radially and vertically in the pull: the hinge guides the hand
GRIP_PROX_RAD = 2.2  # the close's target: past where the fingers meet the bar
EMPTY_PROX_RAD = 1.9  # a finger closed past this has nothing in it
CLOSE_MIN_S = 0.5
CLOSE_MAX_S = 3.0
FINGER_STILL_RAD = 0.003  # per tick: a finger moving less has stopped
RELEASE_S = 0.5
BACK_OFF_M = 0.10
SEE_MIN_POINTS = 80  # the depth view must hold this many points on the leaf's face
SEE_PLANE_TOL_M = 0.04
TURN_TIMEOUT_S = 8.0
PULL_TIMEOUT_S = 15.0
MOVE_TIMEOUT_S = 6.0
BASELINE_TICKS = 6  # the force controllers' baseline: the wrist's load over their first ticks
OPEN = HandCommand(np.zeros(3), 0.0)


class OpenDoorParams(Params):
    open_deg: float = Field(
        35.0, ge=SUCCESS_DEG, le=60.0, description="how far the hand pulls the door open [deg]"
    )
    grip_torque_scale: float = Field(
        0.5, ge=0.2, le=1.0, description="the fingers' share of their torque on the lever"
    )
    locked: bool = Field(
        False,
        description="episode set-up: lock the door before starting (the deadbolt then holds "
        "it: the task fails 'locked'; unlock_door opens the lock)",
    )


def _axis_rotation(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rotation matrix about a unit axis (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle_rad) * K + (1.0 - np.cos(angle_rad)) * (K @ K)


def _angle_about(R_rel: np.ndarray, axis: np.ndarray) -> float:
    """The angle [rad] of a relative rotation about a unit axis (exact for a rotation about
    that axis; the small tilts a compliant grasp adds barely change it)."""
    w = np.array([R_rel[2, 1] - R_rel[1, 2], R_rel[0, 2] - R_rel[2, 0], R_rel[1, 0] - R_rel[0, 1]])
    return float(np.arctan2(0.5 * float(np.dot(w, axis)), 0.5 * (float(np.trace(R_rel)) - 1.0)))


class _ArmController:
    """Shared: the servo, the tool pose from the measured joints, outcome flags."""

    def __init__(self, world: Any) -> None:
        self.world = world
        self.rr = ResolvedRate(arm_chain(world))
        self.done = False
        self.failed: str | None = None
        self.detail = ""
        self.ticks = 0
        self._f_sum = np.zeros(3)
        self._f_n = 0

    def _pose(self, state: RobotState) -> np.ndarray:
        return self._pose_at(np.asarray(state.q_arm_rad, dtype=float))

    def _soft(
        self,
        state: RobotState,
        directions: list[np.ndarray],
        scale: float = SOFT_SCALE,
        turning: list[np.ndarray] | None = None,
    ) -> np.ndarray:
        """The servo's stiffness scale: soft (`scale`) for the tool's translation along
        `directions` and, when given, its rotation about the `turning` axes (world)."""
        if not turning:
            dirs = tuple((float(d[0]), float(d[1]), float(d[2])) for d in directions)
            imp = CartesianImpedance(scale, dirs)
            return imp.stiffness_scale(KinematicState(self.world.robot, state.q_rad))
        kin = KinematicState(self.world.robot, state.q_rad)
        J = kin.jacobian(kin.frame_id("ee_site"))
        rows = [np.asarray(d) @ J[:3] for d in directions] + [
            np.asarray(a) @ J[3:] for a in turning
        ]
        return compliance_matrix(np.array(rows), scale)

    def _fail(self, reason: str, detail: str) -> Command:
        self.failed, self.detail = reason, detail
        return Command(None)

    def _pose_at(self, q_arm: np.ndarray) -> np.ndarray:
        return np.asarray(self.rr.chain.ee_pose(q_arm)[0])

    def _force_change(self, state: RobotState) -> np.ndarray:
        """The change of the wrist's force (hand on wrist, world axes) since the controller
        started [N]: the baseline is the mean of ticks 2..BASELINE_TICKS (past the mode
        switch's transient); zero until then."""
        self.ticks += 1
        f = tool_force_world(state)
        if self.ticks <= BASELINE_TICKS:
            if self.ticks >= 2:
                self._f_sum = self._f_sum + f
                self._f_n += 1
            return np.zeros(3)
        return np.asarray(f - self._f_sum / max(self._f_n, 1))

    def _force_change_N(self, state: RobotState) -> float:
        return float(np.linalg.norm(self._force_change(state)))


class LeverTurn(_ArmController):
    """Turn the grasped lever about its pivot axis until the hand has turned `goal_rad`.

    The commanded angle advances at `rate_rad_s` while the wrist feels less than
    `force_max_N` and the hand keeps within `TURN_LAG_MAX_RAD` of it; the hand's pose is
    servoed to the pivot-rotated grasp pose, its translation soft in the lever's plane.
    Failures: ``latch_held`` (the hand lags its command: the lever will not turn),
    ``slipped`` (the fingers closed: the lever left the hand)."""

    def __init__(
        self,
        world: Any,
        pivot_world_m: np.ndarray,
        axis_world: np.ndarray,
        goal_rad: float,
        hand: HandCommand,
        rate_rad_s: float = TURN_RATE_RAD_S,
        force_max_N: float = LEVER_FORCE_MAX_N,
    ) -> None:
        super().__init__(world)
        self.pivot = np.asarray(pivot_world_m, dtype=float)
        self.axis = np.asarray(axis_world, dtype=float)
        self.goal_rad, self.rate, self.force_max_N = goal_rad, rate_rad_s, force_max_N
        self.hand = hand
        self.T0: np.ndarray | None = None
        self.cmd_rad = 0.0
        self.angle_rad = 0.0  # the hand's turn since the grasp: the lever's angle as sensed
        self.peak_force_N = 0.0
        self._t_last: float | None = None
        plane = [d for d in np.eye(3) if abs(float(np.dot(d, self.axis))) < 0.5]
        self._plane = plane

    def status(self) -> str:
        return (
            f"lever at {np.rad2deg(self.angle_rad):.0f} deg of {np.rad2deg(self.goal_rad):.0f}"
            f" (commanded {np.rad2deg(self.cmd_rad):.0f}), {self.peak_force_N:.0f} N at most"
        )

    def step(self, state: RobotState) -> Command:
        T = self._pose(state)
        if self.T0 is None:
            self.T0 = T.copy()
        df = self._force_change(state)
        r = T[:3, 3] - self.pivot
        along = np.cross(self.axis, r)  # the hand's way round the pivot
        # The wrist's load against the turn: what the lever's spring (and a stuck latch)
        # pushes back with, measured along the hand's path.
        force = -float(np.dot(df, along / max(float(np.linalg.norm(along)), 1e-6)))
        self.peak_force_N = max(self.peak_force_N, force)
        self.angle_rad = _angle_about(T[:3, :3] @ self.T0[:3, :3].T, self.axis)
        if _fingers_closed(state):
            return self._fail("slipped", "the fingers closed: the lever left the hand")
        if self.angle_rad >= self.goal_rad:
            self.done = True
            return Command(np.zeros(7), self.hand)
        if self.cmd_rad - self.angle_rad > TURN_LAG_MAX_RAD:
            return self._fail(
                "latch_held",
                f"the lever stops at {np.rad2deg(self.angle_rad):.0f} deg "
                f"({force:.0f} N on the wrist)",
            )
        now = self.world.now()
        dt = 0.0 if self._t_last is None else now - self._t_last
        self._t_last = now
        # Force-limited: the turn slows as the wrist's load nears the limit, and waits for
        # the force baseline (the first BASELINE_TICKS) before it starts.
        ease = float(np.clip((self.force_max_N - force) / 10.0, 0.0, 1.0))
        rate = self.rate * ease if self.ticks > BASELINE_TICKS else 0.0
        self.cmd_rad = min(self.cmd_rad + rate * dt, self.goal_rad + np.deg2rad(3.0))
        R = _axis_rotation(self.axis, self.cmd_rad)
        T_des = make_transform(R @ self.T0[:3, :3], self.pivot + R @ (self.T0[:3, 3] - self.pivot))
        omega = rate * self.axis
        v_ff = np.array(
            [
                omega[1] * r[2] - omega[2] * r[1],
                omega[2] * r[0] - omega[0] * r[2],
                omega[0] * r[1] - omega[1] * r[0],
            ]
        )
        e = pose_error(T, T_des)
        twist = np.concatenate([v_ff + 3.0 * e[:3], omega + 4.0 * e[3:]])
        qd = self.rr.joint_velocity(np.asarray(state.q_arm_rad), twist)
        return Command(qd, self.hand, self._soft(state, self._plane))


class ArcPull(_ArmController):
    """Pull the held handle open on the arc about the hinge axis until `goal_rad`.

    The door's angle is estimated from the hand: the tool's bearing about the hinge axis since
    the start. Each tick the hand moves along the tangent at where it is (and back toward the
    start radius, gently), its orientation turned with the estimated angle; the wrist is soft
    radially and vertically. The pull eases off as the wrist's load nears `force_max_N`; a
    pull that stalls past `enough_rad` (short of the goal) is done. Failures: ``door_stuck``
    (no progress for `STUCK_S` short of that), ``slipped`` (the fingers closed)."""

    def __init__(
        self,
        world: Any,
        hinge_world_m: np.ndarray,
        open_axis_world: np.ndarray,
        goal_rad: float,
        hand: HandCommand,
        speed_m_s: float = PULL_SPEED_M_S,
        force_max_N: float = DOOR_FORCE_MAX_N,
        enough_rad: float | None = None,
    ) -> None:
        super().__init__(world)
        self.enough_rad = goal_rad if enough_rad is None else enough_rad
        self.hinge = np.asarray(hinge_world_m, dtype=float)
        self.axis = np.asarray(open_axis_world, dtype=float)
        self.goal_rad, self.speed, self.force_max_N = goal_rad, speed_m_s, force_max_N
        self.hand = hand
        self.T0: np.ndarray | None = None
        self.r0_m = 0.0
        self.angle_rad = 0.0
        self.peak_force_N = 0.0
        self._best_rad = 0.0
        self._t_best = 0.0

    def status(self) -> str:
        return (
            f"door at {np.rad2deg(self.angle_rad):.0f} deg of {np.rad2deg(self.goal_rad):.0f}, "
            f"{self.peak_force_N:.0f} N at most"
        )

    def _radial(self, p: np.ndarray) -> np.ndarray:
        d = p - self.hinge
        return d - np.dot(d, self.axis) * self.axis

    def step(self, state: RobotState) -> Command:
        T = self._pose(state)
        now = self.world.now()
        if self.T0 is None:
            self.T0 = T.copy()
            self.r0_m = float(np.linalg.norm(self._radial(T[:3, 3])))
            self._t_best = now
        force = self._force_change_N(state)
        self.peak_force_N = max(self.peak_force_N, force)
        r_vec = self._radial(T[:3, 3])
        r = float(np.linalg.norm(r_vec))
        r_hat = r_vec / max(r, 1e-6)
        r0_vec = self._radial(self.T0[:3, 3])
        cross = np.cross(r0_vec, r_vec)
        self.angle_rad = float(np.arctan2(np.dot(cross, self.axis), np.dot(r0_vec, r_vec)))
        if _fingers_closed(state):
            return self._fail("slipped", "the fingers closed: the handle left the hand")
        if self.angle_rad >= self.goal_rad:
            self.done = True
            return Command(np.zeros(7), self.hand)
        if self.ticks <= BASELINE_TICKS:
            self._t_best = now
        if self.angle_rad > self._best_rad + np.deg2rad(0.5):
            self._best_rad, self._t_best = self.angle_rad, now
        elif now - self._t_best > STUCK_S:
            if self.angle_rad >= self.enough_rad:  # short of the goal, past what is needed
                self.done = True
                return Command(np.zeros(7), self.hand)
            return self._fail(
                "door_stuck",
                f"the door stays at {np.rad2deg(self.angle_rad):.0f} deg "
                f"({force:.0f} N on the wrist)",
            )
        tangent = np.cross(self.axis, r_hat)
        ease = float(np.clip((self.force_max_N - force) / 10.0, 0.0, 1.0))
        up = np.array([0.0, 0.0, 1.0])
        v = ease * self.speed * tangent + 0.5 * (self.r0_m - r) * r_hat
        R_des = _axis_rotation(self.axis, self.angle_rad) @ self.T0[:3, :3]
        w = (ease * self.speed / max(r, 0.1)) * self.axis
        w = w + 4.0 * pose_error(T, make_transform(R_des, T[:3, 3]))[3:]
        qd = self.rr.joint_velocity(np.asarray(state.q_arm_rad), np.concatenate([v, w]))
        # Stiff only along the arc and in the rotation that holds the lever down (about the
        # tangent, the leaf's normal); across the arc and in yaw and roll the wrist gives, so
        # the hand follows the hinge wherever its model is a little off.
        soft = self._soft(state, [r_hat, up], PULL_SOFT_SCALE, turning=[up, r_hat])
        return Command(qd, self.hand, soft)


class WrapClose(_ArmController):
    """Close the fingers round the bar with the wrist soft along the palm's axis (the tool
    z) and across it, so the fingers draw the hand onto the bar and centre it instead of
    squeezing against a stiff arm; done once the fingers have stopped. Failure: ``no_grasp``
    (the fingers closed on nothing)."""

    def __init__(self, world: Any, hand: HandCommand, max_s: float = CLOSE_MAX_S) -> None:
        super().__init__(world)
        self.hand, self.max_s = hand, max_s
        self.t0: float | None = None
        self._last: np.ndarray | None = None
        self._still = 0

    def step(self, state: RobotState) -> Command:
        now = self.world.now()
        if self.t0 is None:
            self.t0 = now
        prox = _prox(state)
        moving = self._last is None or float(np.max(np.abs(prox - self._last))) > FINGER_STILL_RAD
        self._last = prox
        self._still = 0 if moving else self._still + 1
        # Done once every finger has stopped (finger 3, alone against two, closes last).
        if (now - self.t0 >= CLOSE_MIN_S and self._still >= 5) or now - self.t0 >= self.max_s:
            if _fingers_closed(state):
                return self._fail("no_grasp", "the fingers closed on nothing")
            self.done = True
            return Command(np.zeros(7), self.hand)
        return Command(np.zeros(7), self.hand, self._soft(state, list(np.eye(3)), scale=0.05))


def _prox(state: RobotState) -> np.ndarray:
    names = state.joint_names.get("gripper", ())
    q = np.asarray(state.q_hand_rad, dtype=float)
    return np.array([q[names.index(f"hand_f{i}_prox")] for i in (1, 2, 3)])


def _fingers_closed(state: RobotState) -> bool:
    """All three proximal joints past EMPTY_PROX_RAD: nothing between the fingers."""
    return bool(np.min(_prox(state)) > EMPTY_PROX_RAD)


def lever_grasp_pose(T_world_door: np.ndarray, palm_to_bar_m: float = PALM_TO_BAR_M) -> np.ndarray:
    """The tool pose that takes the closed door's lever: the palm toward the leaf (tool z
    along -door y), `palm_to_bar_m` out from the bar's axis, the finger axis (tool x) along
    door +z so finger 3 is above the bar and fingers 1-2 below."""
    R_d = np.asarray(T_world_door, dtype=float)[:3, :3]
    z = R_d @ np.array([0.0, -1.0, 0.0])
    x = R_d @ np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    grip = R_d @ np.asarray(DOOR_HANDLE_GRIP_DOOR_M) + np.asarray(T_world_door)[:3, 3]
    return make_transform(np.column_stack([x, y, z]), grip - palm_to_bar_m * z)


def build(p: OpenDoorParams, ctx: TaskContext) -> Node:
    world, bb = ctx.world, ctx.blackboard
    run: dict[str, Any] = {}
    grip_hand = HandCommand(np.full(3, GRIP_PROX_RAD), 0.0, p.grip_torque_scale)

    def door_frame() -> np.ndarray:
        return np.asarray(world.body_pose(FIXTURE), dtype=float)

    def to_world(T_d: np.ndarray, p_door: tuple[float, float, float]) -> np.ndarray:
        return T_d[:3, :3] @ np.asarray(p_door, dtype=float) + T_d[:3, 3]

    def check_request() -> bool:
        door = getattr(world, "fixtures", {}).get(FIXTURE)
        if not isinstance(door, Door):
            return ctx.fail("not_found", f"no door in scene {world.scene!r} (needs {SCENE!r})")
        if p.locked:
            door.set_locked(True)
        run["t0_s"] = world.now()
        ctx.result["door_angle_at_start_deg"] = world.fixture_state(FIXTURE)["door_angle_deg"]
        return True

    def check_door() -> bool:
        """The depth view shows the closed leaf's face where the map puts it."""
        with ctx.phase("perception"):
            try:
                obs = observe(world)
            except PerceptionError as exc:
                return ctx.fail("not_found", f"the depth camera: {exc}")
            T_d = door_frame()
            P = (np.asarray(obs.points_world_m) - T_d[:3, 3]) @ T_d[:3, :3]  # door frame
            # The leaf's face around the handle and the lock, clear of the lever and posts.
            box = ((P[:, 0] > -0.25) & (P[:, 0] < 0.20) & (P[:, 2] > 0.03) & (P[:, 2] < 0.57)) & (
                np.abs(P[:, 1]) < 0.15
            )
            near = P[box]
            on_face = near[np.abs(near[:, 1]) < SEE_PLANE_TOL_M] if len(near) else near
            ctx.result["door_points"] = len(on_face)
            if len(on_face) < SEE_MIN_POINTS or len(on_face) < 0.5 * len(near):
                return ctx.fail(
                    "not_found",
                    f"the depth view shows {len(on_face)} points on the door's face where the "
                    f"map has it ({len(near)} near it)",
                )
            ctx.result["door_face_offset_mm"] = float(np.median(on_face[:, 1]) * 1e3)
        return True

    def plan_grasp() -> bool:
        with ctx.phase("planning"):
            T_d = door_frame()
            T_grasp = lever_grasp_pose(T_d)
            T_pre = T_grasp.copy()
            T_pre[:3, 3] -= PRE_GRASP_M * T_grasp[:3, 2]
            for name, T in (("grasp", T_grasp), ("pre-grasp", T_pre)):
                if natural_ik(world, T) is None:
                    return ctx.fail("unreachable", f"no arm pose at the handle's {name}")
            bb["door_pre_grasp"], bb["door_grasp"] = T_pre, T_grasp
            bb["grasp_pose"] = T_grasp.tolist()  # the console draws it as the target pose
            ctx.result["handle_world_m"] = to_world(T_d, DOOR_HANDLE_GRIP_DOOR_M).tolist()
        return True

    def open_hand() -> bool:
        world.set_hand(list(OPEN.prox_rad), OPEN.spread_rad, OPEN.torque_scale)
        return True

    def make_reach_in() -> LinearMove:
        T = np.asarray(bb["door_grasp"])
        return LinearMove(
            ResolvedRate(arm_chain(world)), T[:3, 3], speed_m_s=0.08, hand=OPEN, R_goal=T[:3, :3]
        )

    def make_close() -> WrapClose:
        return WrapClose(world, grip_hand)

    def make_turn() -> LeverTurn:
        T_d = door_frame()
        goal = np.deg2rad(LATCH_RELEASE_DEG + TURN_MARGIN_DEG)
        return LeverTurn(world, to_world(T_d, DOOR_LEVER_PIVOT_DOOR_M), T_d[:3, 1], goal, grip_hand)

    def turned(ctl: LeverTurn) -> bool:
        ctx.result.update(
            lever_deg_sensed=float(np.rad2deg(ctl.angle_rad)), turn_peak_force_N=ctl.peak_force_N
        )
        return True

    def make_pull() -> ArcPull:
        T_d = door_frame()
        hinge = to_world(T_d, DOOR_HINGE_DOOR_M)
        enough = np.deg2rad(min(p.open_deg, SUCCESS_DEG + ENOUGH_MARGIN_DEG))
        return ArcPull(
            world, hinge, -T_d[:3, 2], np.deg2rad(p.open_deg), grip_hand, enough_rad=enough
        )

    def pulled(ctl: ArcPull) -> bool:
        ctx.result.update(
            door_deg_sensed=float(np.rad2deg(ctl.angle_rad)), pull_peak_force_N=ctl.peak_force_N
        )
        waited = sum(ctx.timings[k]["wall_s"] for k in ("perception", "planning"))
        ctx.result["t_opened_s"] = world.now() - run["t0_s"] + waited
        return True

    def diagnose() -> bool:
        """Name a turn or pull that failed from the door's state (the judge's view)."""
        s = world.fixture_state(FIXTURE)
        if ctx.failure_reason in ("latch_held", "door_stuck"):
            if s["locked"] and s["latch_releases"] > 0:
                return ctx.fail("locked", f"the deadbolt holds the door ({ctx.failure_detail})")
            if s["latch_releases"] == 0:
                return ctx.fail(
                    "latch_held",
                    f"the lever turned {s['lever_deg']:.0f} deg, the latch releases at "
                    f"{LATCH_RELEASE_DEG:.0f} ({ctx.failure_detail})",
                )
        return False

    def let_go() -> Generator[None, None, bool]:
        world.set_hand(list(OPEN.prox_rad), OPEN.spread_rad, OPEN.torque_scale)
        t_end = world.now() + RELEASE_S
        while world.now() < t_end:
            yield
        return True

    def make_back_off() -> LinearMove:
        T = world.state().T_world_ee
        goal = np.asarray(T[:3, 3]) - BACK_OFF_M * np.asarray(T[:3, 2])  # out along the palm
        return LinearMove(ResolvedRate(arm_chain(world)), goal, speed_m_s=0.10, hand=OPEN)

    def judge() -> bool:
        s = world.fixture_state(FIXTURE)
        grip = world.site_pose("door_handle_grip")[:3, 3]
        hand_m = float(np.linalg.norm(world.true_ee_pose()[:3, 3] - grip))
        ctx.result.update(
            max_door_angle_deg=s["max_door_angle_deg"],
            door_angle_deg=s["door_angle_deg"],
            latch_releases=s["latch_releases"],
            locked=s["locked"],
            hand_to_handle_mm=hand_m * 1e3,
        )
        if s["latch_releases"] < 1:
            return ctx.fail("latch_held", "the latch was never released")
        if s["max_door_angle_deg"] < SUCCESS_DEG:
            return ctx.fail(
                "not_opened",
                f"the door opened {s['max_door_angle_deg']:.0f} deg, {SUCCESS_DEG:.0f} needed",
            )
        if hand_m < PALM_TO_BAR_M + 0.02:
            return ctx.fail("not_released", "the hand still holds the handle")
        return True

    T_look = to_world(door_frame(), DOOR_HANDLE_GRIP_DOOR_M)
    look = look_at_skill(ctx, T_look, name="look_at_door")
    ready = move_joints_skill(ctx, world.home_configuration(), name="move_to_ready")
    approach = plan_to(ctx, lambda: np.asarray(bb["door_pre_grasp"]), "door_plan") & execute(
        ctx, "door_plan", name="approach"
    )
    reach_in = controller_leaf(ctx, "reach_in", make_reach_in, MOVE_TIMEOUT_S, phase="grasp")
    close = controller_leaf(ctx, "close_on_lever", make_close, MOVE_TIMEOUT_S, phase="grasp")
    turn = controller_leaf(
        ctx, "turn_lever", make_turn, TURN_TIMEOUT_S, phase="grasp", on_done=turned
    )
    pull = controller_leaf(
        ctx, "pull_open", make_pull, PULL_TIMEOUT_S, phase="grasp", on_done=pulled
    )
    back_off = controller_leaf(ctx, "back_off", make_back_off, MOVE_TIMEOUT_S)
    return (
        Behavior(check_request, name="check_request")
        & (Announce(look & Behavior(check_door, name="check_door"), "Looking at the door") * ready)
        & Behavior(plan_grasp, name="plan_grasp")
        & Announce(Behavior(open_hand, name="open_hand") & approach, "Caution, moving arm")
        & Announce(reach_in & close, "Grasping the handle")
        & Announce(turn | Behavior(diagnose, name="diagnose_turn"), "Turning the handle")
        & Announce(pull | Behavior(diagnose, name="diagnose_pull"), "Opening the door")
        & Announce(Behavior(let_go, name="let_go") & back_off, "Letting go")
        & Behavior(judge, name="judge")
    )


TASK = Task(
    "open_door",
    "Open door",
    "ARM-S Table I: grasp the door's lever handle, turn it under force limits until the latch "
    "releases, pull the door open 35 deg along its arc with a compliant wrist, let go; judged "
    "on ground truth (latch released, door opened at least 30 deg).",
    OpenDoorParams,
    build,
    requires=REQUIRES,
    fixtures=frozenset({FIXTURE}),
)
