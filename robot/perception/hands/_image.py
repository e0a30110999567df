"""Image side of RAPiD: gradients, projection of control points, and the search along normals."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray

# MuJoCo cameras look along −z with +y up; the tracker works in the optical convention
# (x right, y down, z forward) where u = cx + f x / z. F maps one to the other (F = F⁻¹).
F_MJ_OPT = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Pinhole:
    f_px: float
    cx: float
    cy: float
    width: int
    height: int


@dataclass(frozen=True)
class Gradients:
    """Image gradient [grey levels per pixel] of one camera image, Gaussian-smoothed:
    `gxy` is H×W×2 (d/du, d/dv), so one bilinear lookup samples both components."""

    gxy: NDArray[np.float32]


def image_gradients(rgb: NDArray[np.uint8], sigma_px: float = 0.7) -> Gradients:
    """Sobel gradients of the smoothed grey image (scaled so a unit ramp reads 1 per pixel)."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"expected an H×W×3 uint8 image, got {rgb.shape} {rgb.dtype}")
    grey = np.asarray(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY), dtype=np.float32)
    if sigma_px > 0:
        grey = np.asarray(cv2.GaussianBlur(grey, (0, 0), sigma_px), dtype=np.float32)
    gx = cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3, scale=1.0 / 8.0)
    gy = cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3, scale=1.0 / 8.0)
    return Gradients(np.ascontiguousarray(np.dstack([gx, gy])))


def project(K: Pinhole, X_cam: FloatArray) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Pixels (N×2) of optical-frame points, the 2×3 projection Jacobians (N×2×3), and which
    points lie at least 5 cm in front of the camera."""
    z = X_cam[:, 2]
    front = z > 0.05
    zs = np.where(front, z, 1.0)
    inv = K.f_px / zs
    uv = np.stack([K.cx + inv * X_cam[:, 0], K.cy + inv * X_cam[:, 1]], axis=1)
    J = np.zeros((len(z), 2, 3))
    J[:, 0, 0] = inv
    J[:, 1, 1] = inv
    J[:, 0, 2] = -inv * X_cam[:, 0] / zs
    J[:, 1, 2] = -inv * X_cam[:, 1] / zs
    return uv, J, front


def edge_normals(J: FloatArray, tangents_cam: FloatArray) -> FloatArray:
    """Unit image normals (N×2) of edges with 3-D directions tangents_cam through Jacobians J."""
    t2 = (J @ tangents_cam[:, :, None])[:, :, 0]
    n = np.stack([-t2[:, 1], t2[:, 0]], axis=1)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.maximum(norm, 1e-12)


def in_image(K: Pinhole, uv: FloatArray, margin_px: float) -> NDArray[np.bool_]:
    return (
        (uv[:, 0] >= margin_px)
        & (uv[:, 0] <= K.width - 1 - margin_px)
        & (uv[:, 1] >= margin_px)
        & (uv[:, 1] <= K.height - 1 - margin_px)
    )


def search_normals(
    grad: Gradients,
    uv: FloatArray,
    normals: FloatArray,
    radius_px: int,
    n_candidates: int = 2,
    min_strength: float = 2.0,
) -> tuple[FloatArray, FloatArray]:
    """The strongest gradient peaks along each normal within ±radius_px, sub-pixel.

    Returns offsets [px, along the normal] and signed strengths [grey/px] (the gradient's
    component along the normal), both N×n_candidates, strongest first, NaN where fewer peaks
    clear `min_strength`. The sign is the edge's polarity (dark→bright along the normal).
    """
    s = np.arange(-radius_px - 1, radius_px + 2, dtype=np.float32)
    uv32, n32 = uv.astype(np.float32), normals.astype(np.float32)
    x = uv32[:, 0:1] + s[None, :] * n32[:, 0:1]
    y = uv32[:, 1:2] + s[None, :] * n32[:, 1:2]
    # cv2.remap's bilinear weights are quantised to 1/32 px: far below the edges' own noise.
    gs = cv2.remap(
        grad.gxy, x, y, cv2.INTER_LINEAR,
        borderMode=cv2.BORDER_REPLICATE,
    )  # fmt: skip
    g = gs[..., 0] * n32[:, 0:1] + gs[..., 1] * n32[:, 1:2]
    m = np.abs(g)
    mid, left, right = m[:, 1:-1], m[:, :-2], m[:, 2:]
    peak = (mid > left) & (mid >= right) & (mid >= min_strength)
    score = np.where(peak, mid, -1.0)
    rows = np.arange(len(uv))
    n = len(uv)
    offsets = np.full((n, n_candidates), np.nan)
    strength = np.full((n, n_candidates), np.nan)
    for k in range(n_candidates):  # k is 1 or 2: repeated argmax beats a sort
        i = np.argmax(score, axis=1)
        ok = score[rows, i] > 0
        a, b, c = left[rows, i], mid[rows, i], right[rows, i]
        denom = a - 2 * b + c
        safe = np.where(np.abs(denom) > 1e-9, denom, -1.0)
        frac = np.clip(0.5 * (a - c) / safe, -0.5, 0.5)
        offsets[ok, k] = (s[1:-1][i] + frac)[ok]
        strength[ok, k] = g[rows, i + 1][ok]
        score[rows, i] = -1.0
    return offsets, strength
