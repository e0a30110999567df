"""Person detections in one active-NIR frame: bright blobs, ranged by depth, gated to the
system's coverage (1-20 m, the 100 deg field).

Pixels above `threshold` are the retro-reflective bands; 8-connected components of them
(OpenCV) are blobs; a blob's pixels through their depth give 3-D points (believed camera
pose), their median is the vest's near surface, and the person's centre lies a torso radius
further along the viewing ray. Blobs closer than `merge_m` in the floor plane are one person
(a vest split by an occluder); the measurement covariance comes from the range and bearing
noise, so the tracker weighs far detections less.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from ..._spatial import FloatArray
from .._errors import PerceptionError
from ._camera import ReflectiveFrame

MIN_RANGE_M, MAX_RANGE_M = 1.0, 20.0  # APPLE II-B: 1-20 m
FIELD_OF_VIEW_RAD = math.radians(100.0)
TORSO_RADIUS_M = 0.19  # the vest's surface to the person's vertical axis


@dataclass(frozen=True)
class DetectorConfig:
    threshold: float = 0.6  # intensity (full scale 1) only retro-reflection exceeds beyond 0.9 m
    min_area_px: int = 3
    merge_m: float = 0.6
    range_gap_m: float = 0.4  # a jump in range inside one blob: two people
    min_range_m: float = MIN_RANGE_M
    max_range_m: float = MAX_RANGE_M
    field_of_view_rad: float = FIELD_OF_VIEW_RAD
    range_sigma_m: tuple[float, float] = (0.05, 0.01)  # sigma = a + b * range
    bearing_sigma_px: float = 1.0


@dataclass(frozen=True)
class PersonDetection:
    """A person seen in one frame: floor position (world xy [m]), its 2×2 covariance, range
    and bearing from the camera (bearing: about world z, 0 on the optical axis)."""

    t_s: float
    pos_xy_m: FloatArray
    cov_xy: FloatArray
    range_m: float
    bearing_rad: float
    area_px: int


def detect_people(
    frame: ReflectiveFrame, config: DetectorConfig | None = None
) -> list[PersonDetection]:
    cfg = config or DetectorConfig()
    inten, Z = frame.intensity, frame.depth_m
    if inten.ndim != 2 or inten.shape != Z.shape:
        raise PerceptionError("bad_input", f"intensity {inten.shape} and depth {Z.shape} differ")
    mask = ((cfg.threshold < inten) & np.isfinite(Z)).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    K, T = frame.camera, frame.T_world_cam
    cam_xy = T[:2, 3]
    # The optical axis's heading in the floor plane (the camera looks along its -z).
    axis = -T[:3, 2]
    heading = math.atan2(axis[1], axis[0])
    found: list[tuple[FloatArray, int]] = []
    for k in range(1, n):
        if int(stats[k, cv2.CC_STAT_AREA]) < cfg.min_area_px:
            continue
        v, u = np.nonzero(labels == k)
        z = Z[v, u].astype(float)
        pts_cam = np.stack([(u - K.cx) / K.f_px * z, -(v - K.cy) / K.f_px * z, -z], axis=1)
        xy = (pts_cam @ T[:3, :3].T + T[:3, 3])[:, :2]
        rng = np.hypot(xy[:, 0] - cam_xy[0], xy[:, 1] - cam_xy[1])
        # Two people one behind the other can touch in the image: split a blob at range gaps.
        order = np.argsort(rng)
        cuts = np.nonzero(np.diff(rng[order]) > cfg.range_gap_m)[0] + 1
        for part in np.split(order, cuts):
            if part.size < cfg.min_area_px:
                continue
            p = np.median(xy[part], axis=0)
            ray = p - cam_xy
            dist = float(np.hypot(*ray))
            if dist > 1e-6:
                found.append((p + ray / dist * TORSO_RADIUS_M, int(part.size)))
    out: list[PersonDetection] = []
    for xy, area in _merge(found, cfg.merge_m):
        ray = xy - cam_xy
        r = float(np.hypot(*ray))
        bearing = (math.atan2(ray[1], ray[0]) - heading + math.pi) % (2 * math.pi) - math.pi
        if not (cfg.min_range_m <= r <= cfg.max_range_m):
            continue
        if abs(bearing) > cfg.field_of_view_rad / 2:
            continue
        out.append(PersonDetection(frame.t_s, xy, _cov(ray, r, K.f_px, cfg), r, bearing, area))
    return out


def _merge(found: list[tuple[FloatArray, int]], merge_m: float) -> list[tuple[FloatArray, int]]:
    """Greedy: the largest blob first takes every other within `merge_m` (area-weighted)."""
    rest = sorted(found, key=lambda f: -f[1])
    out = []
    while rest:
        xy, area = rest.pop(0)
        group = [(xy, area)] + [f for f in rest if np.hypot(*(f[0] - xy)) < merge_m]
        rest = [f for f in rest if np.hypot(*(f[0] - xy)) >= merge_m]
        w = np.array([a for _, a in group], dtype=float)
        out.append((np.average([g[0] for g in group], axis=0, weights=w), int(w.sum())))
    return out


def _cov(ray: FloatArray, r: float, f_px: float, cfg: DetectorConfig) -> FloatArray:
    """Range and bearing noise turned into the floor plane."""
    s_r = cfg.range_sigma_m[0] + cfg.range_sigma_m[1] * r
    s_t = r * cfg.bearing_sigma_px / f_px + 0.05  # plus the body's own width/sway
    c, s = ray / max(r, 1e-9)
    R = np.array([[c, -s], [s, c]])
    return R @ np.diag([s_r**2, s_t**2]) @ R.T
