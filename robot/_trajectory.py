"""Smooth joint trajectories through waypoints, time-scaled to respect speed and accel limits;
and the time-optimal rest-to-rest bound those limits allow."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ._errors import LimitError
from ._spatial import FloatArray


def rest_to_rest_time_s(
    q_start: FloatArray, q_goal: FloatArray, v_max: FloatArray, a_max: FloatArray
) -> float:
    """The least time [s] any motion from rest at q_start to rest at q_goal can take when each
    joint j is bounded by |qd_j| <= v_max[j] and |qdd_j| <= a_max[j] (joints independent).

    Joint j alone needs a bang-bang profile over d_j = |q_goal[j] - q_start[j]|: triangular,
    t_j = 2 sqrt(d_j / a_j), while it never reaches v_j (d_j <= v_j^2 / a_j); trapezoidal,
    t_j = d_j / v_j + v_j / a_j, otherwise. The joints can be slowed to finish together, so the
    bound is max_j t_j. It holds for every path, not only the straight one: no joint can cover
    its own d_j faster. Units follow the inputs (rad, rad/s, rad/s^2 for the arm).

    Raises LimitError (a ValueError) on mismatched shapes, non-finite values or limits <= 0.
    """
    q0 = np.asarray(q_start, dtype=float)
    q1 = np.asarray(q_goal, dtype=float)
    v = np.asarray(v_max, dtype=float)
    a = np.asarray(a_max, dtype=float)
    if q0.ndim != 1 or q1.shape != q0.shape or v.shape != q0.shape or a.shape != q0.shape:
        raise LimitError(
            "q_start, q_goal, v_max and a_max must be 1-D arrays of one length; got shapes "
            f"{q0.shape}, {q1.shape}, {v.shape}, {a.shape}"
        )
    if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(q1))):
        raise LimitError("q_start and q_goal must be finite")
    if not (np.all(np.isfinite(v)) and np.all(v > 0) and np.all(np.isfinite(a)) and np.all(a > 0)):
        raise LimitError(f"v_max and a_max must be finite and > 0; got {v} and {a}")
    if q0.size == 0:
        return 0.0
    d = np.abs(q1 - q0)
    triangular = d <= v * v / a  # the joint is still accelerating when it must start braking
    t = np.where(triangular, 2.0 * np.sqrt(d / a), d / v + v / a)
    return float(np.max(t))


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
