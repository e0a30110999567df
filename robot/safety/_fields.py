"""Protective and warning fields: polygons in the base frame along the vehicle's swept path.

The vehicle's reference point is the fixed axle (robot.navigation's bicycle model); the
contour is a rectangle around the chassis and the forks. A field starts at the contour's
leading edge (the chassis front when driving forward, the fork tips in reverse), widened by a
lateral margin, and follows the path the two leading corners sweep for the field's length
along the current curvature: a turning vehicle's field bends into the turn. Tail swing (the
forks swinging out behind the fixed axle in a forward turn) is not in the field: the fields
guard the direction of travel, as a truck's speed-switched scanner fields do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._spatial import FloatArray

_SAMPLES = 12  # points per corner path: smooth enough for a 1 m turning radius


@dataclass(frozen=True)
class Contour:
    """The vehicle's outline in the base frame [m]: x from rear (fork tips) to front."""

    x_rear_m: float
    x_front_m: float
    half_width_m: float

    def contains(self, pts: FloatArray) -> np.ndarray:
        return (
            (pts[:, 0] >= self.x_rear_m)
            & (pts[:, 0] <= self.x_front_m)
            & (np.abs(pts[:, 1]) <= self.half_width_m)
        )

    def polygon(self) -> FloatArray:
        xr, xf, w = self.x_rear_m, self.x_front_m, self.half_width_m
        return np.array([[xf, w], [xr, w], [xr, -w], [xf, -w]])


def _arc_poses(s_m: FloatArray, curvature_1_m: float) -> FloatArray:
    """Poses (x, y, yaw) of the reference point after driving arc lengths s (signed)."""
    k = curvature_1_m
    th = k * s_m
    if abs(k) < 1e-9:
        return np.column_stack([s_m, np.zeros_like(s_m), np.zeros_like(s_m)])
    return np.column_stack([np.sin(th) / k, (1.0 - np.cos(th)) / k, th])


def swept_field(
    contour: Contour,
    length_m: float,
    lateral_m: float,
    direction: int,
    curvature_1_m: float,
) -> FloatArray:
    """The field polygon (N×2, base frame): the region the leading edge, widened by
    `lateral_m` per side, sweeps over `length_m` of travel in `direction` (+1 forward, -1
    reverse) at constant curvature; empty (0×2) for direction 0."""
    if direction == 0 or length_m <= 0.0:
        return np.zeros((0, 2))
    x_lead = contour.x_front_m if direction > 0 else contour.x_rear_m
    w = contour.half_width_m + lateral_m
    s = direction * np.linspace(0.0, length_m, _SAMPLES)
    poses = _arc_poses(s, curvature_1_m)
    c, sn = np.cos(poses[:, 2]), np.sin(poses[:, 2])

    def corner(y: float) -> FloatArray:
        return np.column_stack(
            [poses[:, 0] + c * x_lead - sn * y, poses[:, 1] + sn * x_lead + c * y]
        )

    return np.vstack([corner(w), corner(-w)[::-1]])


def points_in_polygon(pts: FloatArray, poly: FloatArray) -> np.ndarray:
    """Boolean mask of the points (N×2) inside the polygon (M×2; even-odd rule)."""
    if len(poly) < 3 or len(pts) == 0:
        return np.zeros(len(pts), dtype=bool)
    x, y = pts[:, 0:1], pts[:, 1:2]
    x1, y1 = poly[:, 0], poly[:, 1]
    x2 = np.concatenate([x1[1:], x1[:1]])
    y2 = np.concatenate([y1[1:], y1[:1]])
    straddle = (y1 > y) != (y2 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_cross = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
    return np.sum(straddle & (x < x_cross), axis=1) % 2 == 1


def to_world(poly_base: FloatArray, base_pose: FloatArray) -> FloatArray:
    """A base-frame polygon in the world frame at base pose (x, y, yaw)."""
    c, s = math.cos(base_pose[2]), math.sin(base_pose[2])
    x, y = poly_base[:, 0], poly_base[:, 1]
    return np.column_stack([base_pose[0] + c * x - s * y, base_pose[1] + s * x + c * y])
