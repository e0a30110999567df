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


# The interior kinks of the signed distance along a segment: |x_i| - h_i = |x_j| - h_j for each
# axis pair and sign pattern (s_i, s_j), as index and sign arrays for one batched evaluation.
_KI = np.repeat([0, 0, 1], 4)
_KJ = np.repeat([1, 2, 2], 4)
_KSI = np.tile([1.0, 1.0, -1.0, -1.0], 3)
_KSJ = np.tile([1.0, -1.0, 1.0, -1.0], 3)


def _box_sd(x: FloatArray, h: FloatArray) -> FloatArray:
    """Signed distance of box-frame points x (..×3) to boxes of half extents h (broadcast)."""
    qv = np.abs(x) - h
    m = np.maximum(qv, 0.0)
    return np.sqrt(np.einsum("...i,...i->...", m, m)) + np.minimum(qv.max(axis=-1), 0.0)


def segment_box_params(P: FloatArray, D: FloatArray, h: FloatArray) -> FloatArray:
    """The parameter s in [0, 1] of the point P + s D (box frame, k×3) with the least signed
    distance to the box |x_i| <= h_i (half extents k×3): the segment's closest point to the
    box, or its deepest point inside it.

    The signed distance along a segment is convex in s. Outside the box its square is one
    quadratic between consecutive slab crossings (P_i + s D_i = ±h_i), so the least of each
    piece's clamped minimiser is the minimum. Where the segment reaches inside, the distance
    there is piecewise linear, with kinks where a coordinate changes sign or two face distances
    are equal: those candidates are evaluated too (only for such segments). Written for few
    numpy calls (their overhead, not the arithmetic, is the cost at these sizes).
    """
    k = P.shape[0]
    # ~1/D, and 0 for a segment parallel to a slab: it crosses it nowhere (parked at s = 0).
    inv = D / (D * D + 1e-30)
    br = np.empty((k, 8))
    br[:, 0], br[:, 1] = 0.0, 1.0
    np.multiply(h - P, inv, out=br[:, 2:5])
    np.multiply(-h - P, inv, out=br[:, 5:])
    br.clip(0.0, 1.0, out=br)
    br.sort(axis=1)
    s0, s1 = br[:, :-1], br[:, 1:]  # 7 pieces
    Pb, Db, hb = P[:, None, :], D[:, None, :], h[:, None, :]
    xm = Pb + (0.5 * (s0 + s1))[:, :, None] * Db  # k×7×3
    # On a piece the active faces are fixed: minimise the sum over them of (P_i + s D_i - t_i)^2.
    t = np.minimum(np.maximum(xm, -hb), hb)  # the face coordinate where |x_i| > h_i
    Dk = Db * (xm != t)
    num = np.einsum("kpi,kpi->kp", Dk, t - Pb)
    den = np.einsum("kpi,kpi->kp", Dk, Dk)
    s = np.minimum(np.maximum(num / (den + 1e-30), s0), s1)  # k×7 (den = 0: num = 0, s = s0)
    x = Pb + s[:, :, None] * Db
    e = x - np.minimum(np.maximum(x, -hb), hb)
    f = np.einsum("kpi,kpi->kp", e, e)
    best = f.argmin(axis=1)
    rows = np.arange(k)
    s_best = s[rows, best]
    inside = f[rows, best] < 1e-18  # touching or inside (up to rounding at a crossing)
    if inside.any():
        Pi, Di, hi = P[inside], D[inside], h[inside]
        zero = -Pi * inv[inside]
        den_k = _KSI * Di[:, _KI] - _KSJ * Di[:, _KJ]
        num_k = hi[:, _KI] - hi[:, _KJ] - _KSI * Pi[:, _KI] + _KSJ * Pi[:, _KJ]
        kink = num_k * den_k / (den_k * den_k + 1e-30)
        cand = np.concatenate([s[inside], br[inside], zero, kink], axis=1).clip(0.0, 1.0)
        sd = _box_sd(Pi[:, None, :] + cand[:, :, None] * Di[:, None, :], hi[:, None, :])
        s_best[inside] = cand[np.arange(len(cand)), sd.argmin(axis=1)]
    return s_best


def capsule_box(
    p: FloatArray,
    q: FloatArray,
    r: FloatArray,
    R_box: FloatArray,
    c_box: FloatArray,
    h_box: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Signed surface distance [m] between capsules (p, q, r) and oriented boxes (rotation
    R_box k×3×3 box-to-world, centre c_box, half extents h_box), the capsule axis point c1 it
    is measured from, and the unit normal u pointing out of the box towards c1 (so
    d/dt distance = u · v_c1 for a fixed box). A sphere is a capsule with p == q.

    Outside the box u is the direction from the box's closest point to c1; when the axis
    reaches inside, c1 is its deepest point and u the normal of the nearest face.
    """
    P = np.einsum("kji,kj->ki", R_box, p - c_box)
    D = np.einsum("kji,kj->ki", R_box, q - p)
    s = segment_box_params(P, D, h_box)
    x = P + s[:, None] * D
    diff = x - np.minimum(np.maximum(x, -h_box), h_box)
    sd = np.sqrt(np.einsum("ij,ij->i", diff, diff))
    n_local = diff / np.maximum(sd, 1e-9)[:, None]
    inside = sd <= 1e-9
    if inside.any():
        # The nearest face's outward normal; the (non-positive) distance to that face.
        qv = np.abs(x[inside]) - h_box[inside]
        face = qv.argmax(axis=1)
        rows = np.arange(len(face))
        n_in = np.zeros_like(qv)
        n_in[rows, face] = np.where(x[inside][rows, face] >= 0.0, 1.0, -1.0)
        n_local[inside] = n_in
        sd[inside] = qv[rows, face]
    u = np.einsum("kij,kj->ki", R_box, n_local)
    return sd - r, p + s[:, None] * (q - p), u
