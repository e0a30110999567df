"""Depth fusion: the head's time-of-flight pixels on the hand as point-to-surface pose rows.

Stereo edges pin the hand down well across the view but poorly along it: at 0.9 m a 12 cm
baseline turns 1 mm of depth into 0.035 px of disparity, and the hand's image scale changes
by as little (0.1 % of ~30 px), so a few edges whose left and right images are located a
tenth of a pixel differently (shading, a neighbour's blur seen from two sides) move the pose
millimetres along the optical axis. A depth camera measures that axis directly: each pixel
that lands on the hand is a 3-D point that must lie on the hand's surface. With N such points
of noise σ the depth is known to about σ/√N (3 mm / √150 ≈ 0.25 mm), and the edges keep the
lateral position and the rotation. Like an edge's offset, a point's signed distance to the
surface moves linearly with the pose: n·(v + ω × (X − t)) for the surface normal n.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray
from ._image import Pinhole
from ._model import HandGeometry, Primitive


@dataclass(frozen=True)
class DepthView:
    """One depth image of the frame: z-depth [m] (NaN: no return), its intrinsics and its
    believed pose (MuJoCo camera frame, −z forward)."""

    camera: str
    depth_m: NDArray[np.float32]
    intrinsics: Pinhole
    T_world_cam: FloatArray


@dataclass(frozen=True)
class DepthPoints:
    """The depth pixels chosen as hand points: left optical frame [m], and the primitive the
    ray cast at the model pose hit (an edge id for the edge-level robust weights)."""

    X_left: FloatArray  # P×3
    prim: NDArray[np.int_]  # P

    def __len__(self) -> int:
        return len(self.prim)


def pixel_rays(K: Pinhole, u: NDArray[np.int_], v: NDArray[np.int_]) -> FloatArray:
    """MuJoCo camera-frame ray directions (z = −1) through pixel centres."""
    return np.stack([(u - K.cx) / K.f_px, -(v - K.cy) / K.f_px, -np.ones(len(u))], axis=1)


def hand_pixels(hit_hand: NDArray[np.bool_], erode_px: int) -> NDArray[np.bool_]:
    """Pixels whose ray hits the hand with every neighbour within `erode_px` hitting it too:
    the model pose is up to a centimetre off, so pixels near the hand's outline may show the
    table or the arm behind it."""
    if erode_px <= 0:
        return hit_hand
    k = np.ones((2 * erode_px + 1, 2 * erode_px + 1), np.uint8)
    eroded = cv2.erode(hit_hand.astype(np.uint8), k, borderType=cv2.BORDER_CONSTANT, borderValue=0)
    return np.asarray(eroded, dtype=bool)


def _box(p: FloatArray, size: FloatArray) -> tuple[FloatArray, FloatArray]:
    q = np.abs(p) - size
    out = np.maximum(q, 0.0)
    n_out = np.linalg.norm(out, axis=-1)
    inside = np.max(q, axis=-1)
    d = n_out + np.minimum(inside, 0.0)
    grad = np.sign(p) * out / np.maximum(n_out, 1e-12)[..., None]
    # Inside: the nearest face's normal.
    k = np.argmax(q, axis=-1)
    face = np.zeros_like(p)
    np.put_along_axis(face, k[..., None], np.take_along_axis(np.sign(p), k[..., None], -1), -1)
    grad = np.where((n_out > 0)[..., None], grad, face)
    return d, grad


def _capsule(p: FloatArray, r: FloatArray, h: FloatArray) -> tuple[FloatArray, FloatArray]:
    c = p.copy()
    c[..., 2] = p[..., 2] - np.clip(p[..., 2], -h, h)
    n = np.linalg.norm(c, axis=-1)
    return n - r, c / np.maximum(n, 1e-12)[..., None]


def _cylinder(p: FloatArray, r: FloatArray, h: FloatArray) -> tuple[FloatArray, FloatArray]:
    rho = np.hypot(p[..., 0], p[..., 1])
    radial = (
        np.stack([p[..., 0], p[..., 1], np.zeros_like(rho)], axis=-1)
        / np.maximum(rho, 1e-12)[..., None]
    )
    axial = np.zeros_like(p)
    axial[..., 2] = np.sign(p[..., 2])
    dr, dz = rho - r, np.abs(p[..., 2]) - h
    out_r, out_z = np.maximum(dr, 0.0), np.maximum(dz, 0.0)
    n_out = np.hypot(out_r, out_z)
    d = n_out + np.minimum(np.maximum(dr, dz), 0.0)
    g_out = (out_r[..., None] * radial + out_z[..., None] * axial) / np.maximum(n_out, 1e-12)[
        ..., None
    ]
    g_in = np.where((dr > dz)[..., None], radial, axial)
    return d, np.where((n_out > 0)[..., None], g_out, g_in)


_ROUND = {"capsule": _capsule, "cylinder": _cylinder}


def _kind_sdf(kind: str, p_g: FloatArray, size: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Signed distance and normal (geom frame) of points p_g (…×3) to primitives of one kind
    with per-point sizes (…×3, MuJoCo's geom_size)."""
    if kind == "box":
        return _box(p_g, size)
    return _ROUND[kind](p_g, size[..., 0], size[..., 1])


def _primitive_sdf(prim: Primitive, p_hand: FloatArray) -> tuple[FloatArray, FloatArray]:
    T = prim.T_hand_geom
    d, n_g = _kind_sdf(prim.kind, (p_hand - T[:3, 3]) @ T[:3, :3], np.asarray(prim.size_m[:3]))
    return d, n_g @ T[:3, :3].T


def hand_sdf(
    geometry: HandGeometry, p_hand: FloatArray, prim: NDArray[np.int_] | None = None
) -> tuple[FloatArray, FloatArray]:
    """Signed distance [m] of hand-frame points (…×P×3) to the hand's surface, and the
    outward unit surface normals (hand frame).

    Without `prim`, the surface is the union of all primitives (the nearest one decides).
    With `prim` (P primitive indices, as `DepthPoints.prim`) each point is measured against
    its own primitive only: the association made where its ray hit the model, a twelfth of
    the work, and no switching between a finger and the palm behind it from one step to the
    next.
    """
    if prim is not None:
        # Each point in its primitive's frame, then one distance evaluation per kind.
        R = np.array([pr.T_hand_geom[:3, :3] for pr in geometry.primitives])[prim]  # P×3×3
        o = np.array([pr.T_hand_geom[:3, 3] for pr in geometry.primitives])[prim]
        size = np.array([pr.size_m[:3] for pr in geometry.primitives])[prim]
        kinds = np.array([pr.kind for pr in geometry.primitives])[prim]
        p_g = np.einsum("...pi,pij->...pj", p_hand - o, R)
        d = np.zeros(p_hand.shape[:-1])
        n_g = np.zeros(p_hand.shape)
        for kind in np.unique(kinds):
            sel = kinds == kind
            d[..., sel], n_g[..., sel, :] = _kind_sdf(str(kind), p_g[..., sel, :], size[sel])
        return d, np.einsum("pij,...pj->...pi", R, n_g)
    best_d = np.full(p_hand.shape[:-1], np.inf)
    best_n = np.zeros(p_hand.shape)
    for pr in geometry.primitives:
        d, n_h = _primitive_sdf(pr, p_hand)
        closer = d < best_d
        best_d = np.where(closer, d, best_d)
        best_n = np.where(closer[..., None], n_h, best_n)
    return best_d, best_n
