"""Smooth joint trajectories through waypoints, time-scaled to respect speed and accel limits."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ._errors import LimitError
from ._spatial import FloatArray


@dataclass(frozen=True)
class TrajectorySample:
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray


class JointTrajectory:
    """A C2 cubic spline through joint waypoints with zero velocity at both ends.

    Knot times start proportional to each segment's largest joint move; the whole time axis is
    then stretched until sampled velocity and acceleration respect the limits. Uniform stretching
    keeps the path and scales speed by 1/s and acceleration by 1/s².
    """

    def __init__(
        self,
        waypoints: FloatArray,
        v_max: FloatArray,
        a_max: FloatArray,
        min_duration_s: float = 0.05,
    ) -> None:
        Q = np.atleast_2d(np.asarray(waypoints, dtype=float))
        v_max = np.asarray(v_max, dtype=float)
        a_max = np.asarray(a_max, dtype=float)
        if Q.ndim != 2 or Q.shape[1] != v_max.shape[0] or a_max.shape != v_max.shape:
            raise LimitError(
                f"waypoints must be (N, {v_max.shape[0]}) with matching limits; got {Q.shape}"
            )
        if not np.all(np.isfinite(Q)):
            raise LimitError("waypoints contain NaN or infinite values")
        if np.any(v_max <= 0) or np.any(a_max <= 0):
            raise LimitError("velocity and acceleration limits must be positive")
        # Drop repeated waypoints: a zero-length segment would give duplicate knot times.
        keep = [0] + [i for i in range(1, len(Q)) if np.max(np.abs(Q[i] - Q[i - 1])) > 1e-9]
        Q = Q[keep]
        self.n_joints = Q.shape[1]
        self.waypoints = Q
        if len(Q) == 1:
            self._spline: CubicSpline | None = None
            self.duration_s = 0.0
            return
        seg = np.max(np.abs(np.diff(Q, axis=0)) / v_max, axis=1)
        knots = np.concatenate([[0.0], np.cumsum(np.maximum(seg, 1e-3))])
        spline = CubicSpline(knots, Q, bc_type="clamped")
        t = np.linspace(0.0, knots[-1], 50 * len(Q))
        v_ratio = np.max(np.abs(spline(t, 1)) / v_max)
        a_ratio = np.max(np.abs(spline(t, 2)) / a_max)
        scale = max(v_ratio, np.sqrt(a_ratio), min_duration_s / knots[-1], 1e-9) * 1.02
        self._spline = CubicSpline(knots * scale, Q, bc_type="clamped")
        self.duration_s = float(knots[-1] * scale)

    def sample(self, t_s: float) -> TrajectorySample:
        """Position, velocity and acceleration at time t_s after the start (held after the end)."""
        if self._spline is None or t_s >= self.duration_s:
            q_end = self.waypoints[-1].copy()
            zero = np.zeros(self.n_joints)
            return TrajectorySample(q_end, zero, zero.copy())
        t = max(t_s, 0.0)
        return TrajectorySample(
            np.asarray(self._spline(t)),
            np.asarray(self._spline(t, 1)),
            np.asarray(self._spline(t, 2)),
        )

    @property
    def end(self) -> FloatArray:
        return self.waypoints[-1].copy()
