"""`PeopleMonitor`: the vest camera's detection and tracking, run by the World itself at its
own simulated-time rate, feeding the safety layer's arm limit (APPLE II-B).

It lives beside the scanners in the lowest layer, not in a task: the arm must slow for a
person the camera tracks even when navigation or the behavior tree misbehave or run nothing.
Each frame (`SafetyConfig.camera_rate_hz`) renders the safety camera (`robot.perception.
people.PeopleDetector`: ray-cast active-NIR frame, blobs, depth ranging, 1-20 m / 100 deg
gating, a Kalman filter per track) and hands the confirmed tracks, with their velocities, to
`SafetyLayer.set_person_tracks`, valid until a little after the next frame is due. Frames
are taken in the control step on the World's own data (no thread), so the same seed gives
the same tracks; `wall_s` counts what they cost.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..perception.people import PeopleDetector, PeopleObservation
from ._config import SafetyConfigError
from ._layer import TRACK_TTL_S, SafetyLayer

# A frame's tracks stay valid this many frame periods: one late or missed frame does not
# drop a person the camera still has.
TTL_PERIODS = 1.5


class PeopleMonitor:
    """The World's camera loop: `step(t_s)` each control period; a frame when one is due."""

    def __init__(self, world: object, layer: SafetyLayer, rate_hz: float) -> None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise SafetyConfigError(f"people monitor rate must be > 0 Hz, got {rate_hz!r}")
        self.rate_hz = float(rate_hz)
        self.period_s = 1.0 / self.rate_hz
        self.detector = PeopleDetector(world)
        self._layer = layer
        self._next_t_s = -math.inf
        self.frames = 0
        self.wall_s = 0.0  # wall time spent in frames (render + detection + tracking)
        self.last: PeopleObservation | None = None

    def step(self, t_s: float) -> PeopleObservation | None:
        """Take a frame if one is due at `t_s` (simulated) and hand its tracks to the safety
        layer; the observation, or None when no frame was due."""
        if t_s + 1e-9 < self._next_t_s:
            return None
        # On the frame clock (not t_s + period): frames stay evenly spaced in simulated time.
        if self._next_t_s == -math.inf:
            self._next_t_s = t_s
        while self._next_t_s <= t_s + 1e-9:
            self._next_t_s += self.period_s
        w0 = time.perf_counter()
        obs = self.detector.observe()
        tracks = obs.tracks
        xy = np.array([t.pos_xy_m for t in tracks], dtype=float).reshape(-1, 2)
        vel = np.array([t.vel_xy_m_s for t in tracks], dtype=float).reshape(-1, 2)
        self._layer.set_person_tracks(
            xy,
            obs.t_s,
            vel,
            ttl_s=max(TRACK_TTL_S, TTL_PERIODS * self.period_s),
            ids=[t.id for t in tracks],
        )
        self.wall_s += time.perf_counter() - w0
        self.frames += 1
        self.last = obs
        return obs
