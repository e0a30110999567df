"""The `track_hand` skill: capture a stereo frame of the world and track the hand in it."""

from __future__ import annotations

import weakref
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray
from ..._world import World
from ._classifier import ConvergenceClassifier
from ._frame import STEREO_LEFT, STEREO_RIGHT, capture_frame
from ._overlay import overlay_payload
from ._tracker import HandTrack, HandTracker, TrackerConfig

_TRACKERS: weakref.WeakKeyDictionary[World, HandTracker] = weakref.WeakKeyDictionary()


def tracker_for(
    world: World,
    config: TrackerConfig | None = None,
    classifier: ConvergenceClassifier | None = None,
) -> HandTracker:
    """A HandTracker for this world, reused across calls while the world's model is the same
    (a reset to another scene compiles a new model and gets a new tracker)."""
    tr = _TRACKERS.get(world)
    if (
        tr is None
        or not tr.serves(world)
        or (config is not None and tr.config != config)
        or (classifier is not None and tr.classifier is not classifier)
    ):
        tr = HandTracker(world, config, classifier)
        _TRACKERS[world] = tr
    return tr


def track_hand(
    world: World,
    *,
    q_rad: FloatArray | None = None,
    images: dict[str, NDArray[np.uint8]] | None = None,
    cameras: tuple[str, str] = (STEREO_LEFT, STEREO_RIGHT),
    config: TrackerConfig | None = None,
    classifier: ConvergenceClassifier | None = None,
) -> HandTrack:
    """Track the robot's hand in the stereo pair now.

    `q_rad` overrides the believed configuration (world.robot.joint_names order) that
    predicts the hand; `images` overrides the rendered stereo images. Bad input raises
    HandTrackingError; a hand the cameras do not see is the ``not_visible`` status, never an
    exception.
    """
    frame = capture_frame(world, q_rad=q_rad, images=images, cameras=cameras)
    return tracker_for(world, config, classifier).track(frame)


def last_hand_overlay(world: World) -> dict[str, Any] | None:
    """The console overlay (`overlay_payload`) of the latest frame this world's tracker
    tracked, or None when it has tracked none (no tracker is made for asking)."""
    tr = _TRACKERS.get(world)
    last = None if tr is None or not tr.serves(world) else tr.last
    return None if last is None else overlay_payload(*last)
