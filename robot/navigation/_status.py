"""What the navigator is doing, as one immutable value: the console's and the server's view of it.

The `Navigator` replaces its `NavStatus` whenever something an operator would want to see
changes (a new reference, an MPC step, a pallet detection, arrival) and hands it to its
`publish` callback; readers (the server's `base` event, GET /api/base) only ever read the
latest value, so no lock is shared with the control loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .._spatial import FloatArray

# A 20 m route sampled every ~5 cm is ~400 poses; the console needs a line, not the samples.
PATH_POINTS_MAX = 200
MODES = ("idle", "localising", "tracking", "arrived", "lost", "stopped")


@dataclass(frozen=True)
class TrackingSample:
    """One MPC step's tracking error in the reference frame at that time."""

    t_s: float  # simulated time of the step
    along_m: float
    cross_m: float
    heading_rad: float

    def to_dict(self) -> dict[str, float]:
        return {
            "t_s": self.t_s,
            "along_m": self.along_m,
            "cross_m": self.cross_m,
            "heading_rad": self.heading_rad,
        }


@dataclass(frozen=True)
class NavStatus:
    mode: str = "idle"
    estimate: tuple[float, float, float] | None = None  # the localised pose (x, y, yaw)
    goal: tuple[float, float, float] | None = None  # the current reference's end pose
    path_xy: tuple[tuple[float, float], ...] = ()  # the reference path, thinned
    path_rev: int = 0  # bumped on every new reference, so a client can tell a re-plan
    tracking: TrackingSample | None = None
    detection: tuple[tuple[float, float, float], bool] | None = None  # (pallet pose, usable)

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"unknown navigation mode {self.mode!r}; known: {', '.join(MODES)}")

    def with_(self, **changes: Any) -> NavStatus:
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able (the `base` event's navigation fields)."""
        det = None
        if self.detection is not None:
            det = {"pose": list(self.detection[0]), "usable": self.detection[1]}
        return {
            "mode": self.mode,
            "estimate": None if self.estimate is None else list(self.estimate),
            "goal": None if self.goal is None else list(self.goal),
            "path": [list(p) for p in self.path_xy],
            "path_rev": self.path_rev,
            "tracking": None if self.tracking is None else self.tracking.to_dict(),
            "detection": det,
        }


def pose_tuple(pose: FloatArray) -> tuple[float, float, float]:
    return (float(pose[0]), float(pose[1]), float(pose[2]))


def thin_path(
    poses: FloatArray, max_points: int = PATH_POINTS_MAX
) -> tuple[tuple[float, float], ...]:
    """At most `max_points` (x, y) of a path, its ends kept, rounded to the millimetre."""
    xy = np.asarray(poses, dtype=float)[:, :2]
    if len(xy) > max_points:
        idx = np.unique(np.round(np.linspace(0, len(xy) - 1, max_points)).astype(int))
        xy = xy[idx]
    return tuple((round(float(x), 3), round(float(y), 3)) for x, y in xy if math.isfinite(x + y))
