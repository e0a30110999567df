"""Tracking people with velocities: one constant-velocity Kalman filter per track.

State (x, y, vx, vy) in the world floor plane; process noise is white acceleration of
spectral density `accel_psd` (people start, stop and turn); measurements are detections'
positions with their own covariances. Per frame: predict every track to the frame time,
associate by Mahalanobis distance inside a chi-square gate (optimal assignment), update,
start a tentative track from each unclaimed detection, confirm a track after `confirm_hits`
updates, and drop one not seen for `max_coast_s` (a tentative one after one miss).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..._spatial import FloatArray
from .._errors import PerceptionError
from ._detect import PersonDetection

_H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class TrackerConfig:
    accel_psd: float = 0.5  # [m^2/s^3]
    gate_chi2: float = 13.8  # 2 dof, 99.9 %
    confirm_hits: int = 3
    max_coast_s: float = 1.0
    initial_speed_sigma_m_s: float = 1.5  # a new track's velocity: anything a person walks


@dataclass(frozen=True)
class Track:
    """A tracked person: id, world floor position [m], velocity [m/s], the 4×4 covariance of
    (x, y, vx, vy), and how often / how recently it was seen."""

    id: int
    pos_xy_m: FloatArray
    vel_xy_m_s: FloatArray
    cov: FloatArray
    hits: int
    last_seen_s: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "pos_xy_m": self.pos_xy_m.tolist(),
            "vel_xy_m_s": self.vel_xy_m_s.tolist(),
            "cov": self.cov.tolist(),
            "hits": self.hits,
            "last_seen_s": self.last_seen_s,
        }


@dataclass
class _Filter:
    id: int
    x: FloatArray
    P: FloatArray
    t_s: float
    hits: int = 1
    misses: int = 0
    last_seen_s: float = 0.0
    confirmed: bool = False

    def predict(self, t_s: float, q: float) -> None:
        dt = t_s - self.t_s
        if dt <= 0:
            return
        F = np.eye(4)
        F[0, 2] = F[1, 3] = dt
        a, b, c = dt**3 / 3, dt**2 / 2, dt
        Q = q * np.array([[a, 0, b, 0], [0, a, 0, b], [b, 0, c, 0], [0, b, 0, c]])
        self.x = F @ self.x
        self.P = F @ self.P @ F.T + Q
        self.t_s = t_s

    def innovation(self, z: FloatArray, R: FloatArray) -> tuple[FloatArray, FloatArray]:
        return z - self.x[:2], self.P[:2, :2] + R

    def update(self, z: FloatArray, R: FloatArray) -> None:
        y, S = self.innovation(z, R)
        K = self.P @ _H.T @ np.linalg.inv(S)
        self.x = self.x + K @ y
        I_KH = np.eye(4) - K @ _H
        self.P = I_KH @ self.P @ I_KH.T + K @ R @ K.T  # Joseph form: stays symmetric PSD
        self.hits += 1
        self.misses = 0
        self.last_seen_s = self.t_s


class PeopleTracker:
    """Multi-target tracker over `PersonDetection`s (deterministic: no threads, no clock)."""

    def __init__(self, config: TrackerConfig | None = None) -> None:
        self.config = config or TrackerConfig()
        self._filters: list[_Filter] = []
        self._next_id = 1
        self._t_s = -np.inf

    def update(self, detections: list[PersonDetection], t_s: float) -> list[Track]:
        """Advance to `t_s` with this frame's detections; the confirmed tracks after it."""
        if not np.isfinite(t_s) or t_s < self._t_s:
            raise PerceptionError(
                "bad_input", f"frame time {t_s} s is before the last one ({self._t_s} s)"
            )
        cfg = self.config
        self._t_s = t_s
        for f in self._filters:
            f.predict(t_s, cfg.accel_psd)
        claimed: set[int] = set()
        updated: set[int] = set()
        if self._filters and detections:
            cost = np.full((len(self._filters), len(detections)), 1e6)
            for i, f in enumerate(self._filters):
                for j, det in enumerate(detections):
                    y, S = f.innovation(det.pos_xy_m, det.cov_xy)
                    d2 = float(y @ np.linalg.solve(S, y))
                    if d2 <= cfg.gate_chi2:
                        cost[i, j] = d2
            rows, cols = linear_sum_assignment(cost)
            for i, j in zip(rows, cols, strict=True):
                if cost[i, j] < 1e6:
                    self._filters[i].update(detections[j].pos_xy_m, detections[j].cov_xy)
                    claimed.add(int(j))
                    updated.add(int(i))
        for i, f in enumerate(self._filters):
            f.misses = 0 if i in updated else f.misses + 1
            if f.hits >= cfg.confirm_hits:
                f.confirmed = True
        self._filters = [
            f
            for f in self._filters
            if (f.confirmed and t_s - f.last_seen_s <= cfg.max_coast_s)
            or (not f.confirmed and f.misses == 0)
        ]
        s_v = cfg.initial_speed_sigma_m_s
        for j, det in enumerate(detections):
            if j in claimed:
                continue
            P = np.zeros((4, 4))
            P[:2, :2] = det.cov_xy
            P[2, 2] = P[3, 3] = s_v**2
            x = np.array([det.pos_xy_m[0], det.pos_xy_m[1], 0.0, 0.0])
            self._filters.append(_Filter(self._next_id, x, P, t_s, last_seen_s=t_s))
            self._next_id += 1
        return self.tracks()

    def tracks(self) -> list[Track]:
        return [
            Track(f.id, f.x[:2].copy(), f.x[2:].copy(), f.P.copy(), f.hits, f.last_seen_s)
            for f in self._filters
            if f.confirmed
        ]

    def reset(self) -> None:
        self._filters.clear()
        self._t_s = -np.inf
