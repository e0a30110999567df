"""2-D colour cues: a colour-statistics score term, and a red-dot detector.

Both work on an RGB image with its intrinsics and believed camera pose. Without GL the World
renders a flat grey frame; `image_is_informative` tells the pipeline to leave the term out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from .._sensors import Intrinsics
from .._spatial import FloatArray
from ._errors import PerceptionError

CHROMA_SCALE = 0.12  # chromaticity distance at which the colour similarity falls to 1/e


def image_is_informative(rgb: NDArray[np.uint8]) -> bool:
    """False for the flat frame a GL-less World returns (no colour to compare)."""
    return bool(np.ptp(np.asarray(rgb).reshape(-1, 3)[::97], axis=0).max() > 8)


def project(
    points_world: FloatArray, K: Intrinsics, T_world_cam: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Pixel (u, v) and z-depth of world points in a MuJoCo camera (looking along −z)."""
    pc = (np.asarray(points_world) - T_world_cam[:3, 3]) @ T_world_cam[:3, :3]
    z = -pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K.cx + K.f_px * pc[:, 0] / z
        v = K.cy - K.f_px * pc[:, 1] / z
    return np.column_stack([u, v]), z


def _chromaticity(rgb: FloatArray) -> FloatArray:
    s = np.maximum(rgb.sum(axis=-1, keepdims=True), 1e-6)
    return rgb / s


def colour_score(
    rgb: NDArray[np.uint8],
    K: Intrinsics,
    T_world_cam: FloatArray,
    points_world: FloatArray,
    expected_rgb: FloatArray,
) -> float | None:
    """Similarity in (0, 1] of the cluster's median chromaticity to the model's colour.

    Chromaticity (r, g, b over their sum) ignores shading, which varies across a surface far
    more than hue does. None when the image carries no colour or no point projects into it.
    """
    if not image_is_informative(rgb):
        return None
    uv, z = project(points_world, K, T_world_cam)
    ok = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] <= K.width - 1) & (uv[:, 1] >= 0)
    ok &= uv[:, 1] <= K.height - 1
    if ok.sum() < 5:
        return None
    px = np.round(uv[ok]).astype(int)
    seen = np.asarray(rgb, dtype=float)[px[:, 1], px[:, 0]] / 255.0
    obs = np.median(_chromaticity(seen), axis=0)
    exp = _chromaticity(np.asarray(expected_rgb, dtype=float))
    return float(np.exp(-np.linalg.norm(obs - exp) / CHROMA_SCALE))


@dataclass(frozen=True)
class RedDot:
    point_world_m: FloatArray
    pixel_uv: FloatArray
    area_px: int


def red_mask(
    rgb: NDArray[np.uint8], min_ratio: float = 1.8, min_red: int = 90
) -> NDArray[np.bool_]:
    c = np.asarray(rgb, dtype=float)
    r, g, b = c[..., 0], c[..., 1], c[..., 2]
    return (r >= min_red) & (r > min_ratio * g) & (r > min_ratio * b)


def find_red_dot(
    rgb: NDArray[np.uint8],
    depth: NDArray[np.floating],
    K: Intrinsics,
    T_world_cam: FloatArray,
    min_area_px: int = 3,
    max_area_px: int = 2000,
) -> RedDot:
    """The 3-D point of the small red patch on a surface, from an aligned RGB + depth pair.

    The patch is the largest red connected region within the area bounds; its point is the
    centroid pixel back-projected at the median depth over the region (robust to the edge
    pixels where depth falls off the surface). Raises PerceptionError("not_detected").
    """
    img = np.asarray(rgb)
    d = np.asarray(depth, dtype=float)
    if img.shape[:2] != (K.height, K.width) or d.shape != (K.height, K.width):
        raise PerceptionError(
            "bad_input", f"RGB and depth must both be {K.height}×{K.width} (aligned, one camera)"
        )
    labels, n = ndimage.label(red_mask(img))
    if n == 0:
        raise PerceptionError("not_detected", "no red patch in the image")
    areas = ndimage.sum_labels(np.ones_like(labels), labels, np.arange(1, n + 1))
    order = np.argsort(-areas)
    for k in order:
        if not min_area_px <= areas[k] <= max_area_px:
            continue
        v, u = np.nonzero(labels == k + 1)
        z = d[v, u]
        z = z[np.isfinite(z)]
        if len(z) == 0:
            continue
        zm = float(np.median(z))
        uc, vc = float(u.mean()), float(v.mean())
        p_cam = np.array([(uc - K.cx) / K.f_px * zm, -(vc - K.cy) / K.f_px * zm, -zm])
        return RedDot(
            T_world_cam[:3, :3] @ p_cam + T_world_cam[:3, 3], np.array([uc, vc]), int(areas[k])
        )
    raise PerceptionError(
        "not_detected",
        f"no red patch of {min_area_px}..{max_area_px} px with depth "
        f"(largest {int(areas.max())} px)",
    )
