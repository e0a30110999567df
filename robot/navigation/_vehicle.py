"""The forklift's kinematic model: a rear-steered bicycle with speed and steering limits.

The reference point is the middle of the fixed (drive) axle under the mast; the steered wheel
sits `wheelbase_m` ahead of it along the body's +x (the arm end), the forks point to -x. With
the reference point on the fixed axle the model is the same for front and rear steering:
x' = v cos(yaw), y' = v sin(yaw), yaw' = v tan(steer) / L. The fixed axle makes the no-slip
(nonholonomic) constraint hold exactly: the reference point never moves sideways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._spatial import FloatArray
from ._errors import NavigationError


@dataclass(frozen=True)
class ForkliftParams:
    """Geometry and limits of the forklift (SI units)."""

    wheelbase_m: float = 0.9
    steer_max_rad: float = math.atan(0.9 / 1.0)  # min turning radius 1.0 m
    steer_rate_max_rad_s: float = 1.2
    speed_max_m_s: float = 1.0
    speed_reverse_max_m_s: float = 0.6
    accel_max_m_s2: float = 0.8
    # Footprint in the body frame (x forward to the arm end, y left): chassis and forks.
    body_x_m: tuple[float, float] = (-0.22, 0.27)
    body_half_width_m: float = 0.42
    fork_x_m: tuple[float, float] = (-1.4, -0.22)
    fork_half_width_m: float = 0.34

    @property
    def min_turn_radius_m(self) -> float:
        return self.wheelbase_m / math.tan(self.steer_max_rad)

    @property
    def curvature_max_1_m(self) -> float:
        return 1.0 / self.min_turn_radius_m


FORKLIFT = ForkliftParams()


@dataclass
class DriveState:
    """The drive's actual speed and steering angle (what the rate limits act on)."""

    speed_m_s: float = 0.0
    steer_rad: float = 0.0


def check_pose(
    pose: FloatArray | list[float] | tuple[float, ...], what: str = "pose"
) -> FloatArray:
    """A finite (x [m], y [m], yaw [rad]) triple, or a NavigationError naming what was wrong."""
    p = np.asarray(pose, dtype=float).reshape(-1)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise NavigationError(
            f"{what} must be three finite numbers (x_m, y_m, yaw_rad), got {pose!r}"
        )
    return p


def wrap_angle(a: float | FloatArray) -> float | FloatArray:
    return (
        (np.asarray(a) + math.pi) % (2 * math.pi) - math.pi
        if isinstance(a, np.ndarray)
        else ((a + math.pi) % (2 * math.pi) - math.pi)
    )


def limit_command(
    params: ForkliftParams, state: DriveState, speed_cmd: float, steer_cmd: float, dt_s: float
) -> DriveState:
    """The drive state after one period chasing (speed, steer) within the rate limits."""
    v_lo, v_hi = -params.speed_reverse_max_m_s, params.speed_max_m_s
    v_goal = min(max(speed_cmd, v_lo), v_hi)
    s_goal = min(max(steer_cmd, -params.steer_max_rad), params.steer_max_rad)
    dv = params.accel_max_m_s2 * dt_s
    ds = params.steer_rate_max_rad_s * dt_s
    v = state.speed_m_s + min(max(v_goal - state.speed_m_s, -dv), dv)
    s = state.steer_rad + min(max(s_goal - state.steer_rad, -ds), ds)
    return DriveState(v, s)


def integrate_pose(
    params: ForkliftParams, pose: FloatArray, speed_m_s: float, steer_rad: float, dt_s: float
) -> FloatArray:
    """The pose after driving `dt_s` at constant speed and steering (exact arc)."""
    x, y, yaw = pose
    ds = speed_m_s * dt_s
    k = math.tan(steer_rad) / params.wheelbase_m
    dyaw = k * ds
    if abs(dyaw) < 1e-9:
        return np.array([x + ds * math.cos(yaw), y + ds * math.sin(yaw), yaw])
    r = 1.0 / k
    return np.array(
        [
            x + r * (math.sin(yaw + dyaw) - math.sin(yaw)),
            y - r * (math.cos(yaw + dyaw) - math.cos(yaw)),
            yaw + dyaw,
        ]
    )
