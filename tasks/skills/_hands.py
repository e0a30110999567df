"""Hand-tracking skills (ARM-S II-C): grab the stereo pair, track the hand in a worker, and
servo the hand's last centimetres onto a target by what the cameras see."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from behaviors import Behavior, Node
from robot import RobotError
from robot.manipulation import HandCommand, LinearMove
from robot.perception.hands import (
    STEREO_LEFT,
    TRACKED,
    HandTrackingError,
    capture_frame,
    tracker_for,
)
from robot.planning import ResolvedRate, arm_chain

from .._context import TaskContext
from ._controller import controller_leaf
from ._neck import _moved_little, _neck_leaf

SERVO_MAX_CORRECTION_M = 0.03  # a larger seen-vs-FK offset is not calibration error: refuse
SERVO_SPEED_M_S = 0.05
SERVO_TOL_M = 1e-3
SERVO_TIMEOUT_S = 3.0


def capture_stereo_skill(ctx: TaskContext, key: str = "stereo_frame") -> Behavior:
    """Instant leaf: render the stereo pair and the believed joint angles now (blackboard)."""

    def run() -> bool:
        with ctx.phase("perception"):
            try:
                ctx.blackboard[key] = capture_frame(ctx.world)
            except HandTrackingError as exc:
                return ctx.fail(exc.reason, str(exc))
        return True

    return Behavior(run, name="capture_stereo")


def track_hand_skill(ctx: TaskContext, key: str = "stereo_frame") -> Behavior:
    """Worker leaf: track the hand in the captured pair. On success the blackboard and the
    result hold `T_world_hand` (seen) and `T_fk_to_seen`, the correction a task servos with;
    a hand the cameras do not see fails `not_visible`, one not found `not_converged`."""
    tracker = tracker_for(ctx.world)

    def run() -> bool:
        with ctx.phase("perception"):
            track = tracker.track(ctx.blackboard[key])
        ctx.result.update(
            hand_track=track.status,
            hand_probability=float(track.probability),
            hand_points=int(track.n_consistent),
        )
        if track.status != TRACKED:
            return ctx.fail(track.status, track.detail or f"hand {track.status}")
        assert track.T_world_hand is not None and track.T_fk_to_seen is not None
        ctx.blackboard["T_world_hand"] = track.T_world_hand
        ctx.blackboard["T_fk_to_seen"] = track.T_fk_to_seen
        fk = track.T_world_hand_fk
        ctx.result.update(
            T_world_hand=np.round(track.T_world_hand, 6).tolist(),
            T_fk_to_seen=np.round(track.T_fk_to_seen, 6).tolist(),
            fk_offset_mm=round(
                float(np.linalg.norm(track.T_world_hand[:3, 3] - fk[:3, 3])) * 1e3, 3
            ),
        )
        return True

    return Behavior(run, name="track_hand", worker=True)


def servo_hand_skill(
    ctx: TaskContext,
    target_m: Callable[[], np.ndarray],
    *,
    hand: Callable[[], HandCommand | None] | None = None,
    name: str = "servo_hand",
) -> Node:
    """Visual servoing of the last centimetres (paper II-C): aim the left stereo camera at
    the hand, track it, and move the tool so that the hand *the cameras see* reaches the world
    position `target_m()` (given when the move starts), orientation held.

    Forward kinematics puts the hand where the encoders say; the cameras see it where it is.
    The seen pose is carried into the world through the head's extrinsics as the object
    perception corrected them (blackboard "camera_fix", the table-edge self-calibration: the
    target was localised through the same correction), else as believed. The tool is sent to
    target − (seen − FK): the encoder offsets cancel to the tracker's precision, and what is
    left of the head's calibration error is common to hand and target. Fails `not_visible` /
    `not_converged` as `track_hand` does, and `off_target` when the seen hand is more than
    SERVO_MAX_CORRECTION_M from FK. The result gets `servo_correction_mm`.
    """

    def aim() -> np.ndarray:
        return np.asarray(ctx.world.state().T_world_ee[:3, 3], dtype=float)

    def make() -> LinearMove:
        bb = ctx.blackboard
        T_seen = np.asarray(bb["T_world_hand"], dtype=float)
        T_fk = T_seen @ np.linalg.inv(np.asarray(bb["T_fk_to_seen"], dtype=float))
        fix = bb.get("camera_fix")
        if fix is not None:
            # E⁻¹ is one motion in each head camera's own frame (robot/perception/_calibration).
            T_wc = np.asarray(bb["stereo_frame"].T_world_cam[STEREO_LEFT], dtype=float)
            T_seen = T_wc @ fix.T_cam_fix @ np.linalg.inv(T_wc) @ T_seen
        seen_minus_fk = T_seen[:3, 3] - T_fk[:3, 3]
        off = float(np.linalg.norm(seen_minus_fk))
        ctx.result["servo_correction_mm"] = round(off * 1e3, 3)
        if off > SERVO_MAX_CORRECTION_M:
            raise RobotError(
                f"the seen hand is {off * 1e3:.1f} mm from forward kinematics (at most "
                f"{SERVO_MAX_CORRECTION_M * 1e3:.0f} mm is calibration error)"
            )
        goal = np.asarray(target_m(), dtype=float) - seen_minus_fk
        return LinearMove(
            ResolvedRate(arm_chain(ctx.world)),
            goal,
            speed_m_s=SERVO_SPEED_M_S,
            tol_m=SERVO_TOL_M,
            accept_m=0.004,
            hand=None if hand is None else hand(),
        )

    look = _neck_leaf(ctx, f"{name}_look", aim, STEREO_LEFT, _moved_little, record=False)
    move = controller_leaf(ctx, f"{name}_move", make, SERVO_TIMEOUT_S, make_failure="off_target")
    return look & capture_stereo_skill(ctx) & track_hand_skill(ctx) & move
