"""Task `track_hand`: see the robot's own hand in the stereo pair (ARM-S II-C, Fig. 5).

Returns the hand's pose as the cameras see it and `T_fk_to_seen`, the correction from where
forward kinematics puts it (the encoder and calibration error a precise task servos away).
Failure reasons: `not_visible` (a stereo camera does not see the hand: the arm hides it or it
is out of view), `not_converged` (no seed converged), `no_gl` (no offscreen renderer).
"""

from __future__ import annotations

from behaviors import Announce, Node

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .skills import capture_stereo_skill, track_hand_skill


class TrackHandParams(Params):
    pass


def build(p: TrackHandParams, ctx: TaskContext) -> Node:
    return Announce(capture_stereo_skill(ctx) & track_hand_skill(ctx), "tracking the hand")


TASK = Task(
    "track_hand",
    "Track the hand",
    "Find the robot's own hand in the stereo pair by model-based edge tracking and report "
    "its seen pose and the correction from forward kinematics.",
    TrackHandParams,
    build,
    requires=frozenset({"arm", "stereo"}),
)
