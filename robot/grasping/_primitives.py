"""Batched distances between capsules (spheres and points are zero-length/zero-radius capsules)
and planes, with the closest points the distance gradients are taken at."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._spatial import FloatArray

_EPS = 1e-12


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a × b over the last axis with broadcasting (np.cross's axis handling costs ~15 us)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def cross3(a: FloatArray | Sequence[float], b: FloatArray | Sequence[float]) -> FloatArray:
    """a × b of two 3-vectors (np.cross costs ~40 us a call here; this ~1 us)."""
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def norms(v: FloatArray) -> FloatArray:
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def closest_segment_params(
    p1: FloatArray, q1: FloatArray, p2: FloatArray, q2: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Parameters s, t in [0, 1] of the closest points p1 + s (q1 - p1), p2 + t (q2 - p2).

    Rows are independent pairs (k×3 inputs). Zero-length segments (spheres, points) are handled
    by the same branches, so one call covers every capsule/sphere/point pairing.
    """
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    # Safe divisors: a degenerate segment has a zero direction, so its numerators vanish too.
    a_safe = np.where(a > _EPS, a, 1.0)
    e_safe = np.where(e > _EPS, e, 1.0)
    denom = a * e - b * b
    ok = denom > 1e-9 * a_safe * e_safe
    # Minimiser over s of the line distance; when parallel (or segment 2 is a point) project
    # p2 onto segment 1 instead. Then the best t for that s, clamped, and s again for a clamped t.
    s = np.where(ok, (b * f - c * e) / np.where(ok, denom, 1.0), -c / a_safe)
    s = np.clip(s, 0.0, 1.0)
    t = (b * s + f) / e_safe
    tc = np.clip(t, 0.0, 1.0)
    s = np.where(t != tc, np.clip((b * tc - c) / a_safe, 0.0, 1.0), s)
    t = tc
    return s, t


def capsule_capsule(
    p1: FloatArray,
    q1: FloatArray,
    r1: FloatArray,
    p2: FloatArray,
    q2: FloatArray,
    r2: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Signed surface distance [m], closest points c1, c2 on the axes and the unit normal u from
    capsule 2 towards capsule 1 (so d/dt distance = u · (v_c1 - v_c2))."""
    s, t = closest_segment_params(p1, q1, p2, q2)
    c1 = p1 + s[:, None] * (q1 - p1)
    c2 = p2 + t[:, None] * (q2 - p2)
    diff = c1 - c2
    dist = norms(diff)
    # Coincident axes have no defined normal: any unit vector is a valid subgradient.
    u = np.where(dist[:, None] > 1e-9, diff / np.maximum(dist, 1e-9)[:, None], [0.0, 0.0, 1.0])
    return dist - r1 - r2, c1, c2, u


def capsule_plane(
    p: FloatArray, q: FloatArray, r: FloatArray, n_plane: FloatArray, offset_m: float
) -> tuple[FloatArray, FloatArray]:
    """Signed distance [m] of capsules above the plane n·x = offset (free side n·x > offset)
    and the closest axis point (the lower endpoint)."""
    dp, dq = p @ n_plane - offset_m, q @ n_plane - offset_m
    lower = np.where((dp <= dq)[:, None], p, q)
    return np.minimum(dp, dq) - r, lower
