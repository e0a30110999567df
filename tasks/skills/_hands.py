"""Hand-tracking skills (ARM-S II-C): grab the stereo pair, then track the hand in a worker."""

from __future__ import annotations

import numpy as np

from behaviors import Behavior
from robot.perception.hands import TRACKED, HandTrackingError, capture_frame, tracker_for

from .._context import TaskContext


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
