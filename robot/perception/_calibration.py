"""Head-camera self-calibration from the table's edges (the extrinsic error the plane leaves).

The head camera's extrinsic error is one rigid motion E in the camera's own frame, drawn once
per episode: believed pose T_b = T_true · E. In the world it shows as T_b E⁻¹ T_b⁻¹, which
changes with the neck pose, so a correction found in one view only carries to another view
as E⁻¹. The table plane pins tilt and height; the mapped table-top rectangle pins the rest:
where the top ends and the view drops to the floor.

Per survey view: fit the plane and level the view with it; find table pixels whose image
neighbour (across at most a few no-return pixels) lies well below the table; the edge lies
between the two pixels' rays where they cross the table plane, so the midpoint of those two
crossings is an unbiased edge sample whatever the pixel footprint (ray crossings, not depths:
range noise does not enter). Only edges the camera looks out across count: one it sees from
outside shows the top's side face just past it, whose pixels pass as table near the top and
stop the walk lower down unless dropped, so the brackets that survive there run outward
(about 6 mm under the realistic preset's noise and edge dropout). A weighted least-squares
2-D rigid fit (x, y, yaw) of those samples to the rectangle's sides, with reassignment and
trimming, completes the view's correction; each view's correction becomes an estimate of E⁻¹
and the views' estimates are averaged.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from .._spatial import FloatArray
from ._cloud import Observation, TableModel, crop_table_region
from ._plane import fit_table_plane, plane_correction, ransac_threshold_m, transform_points

BELOW_M = 0.02  # a pixel this far below the table plane is past the table's edge
MAX_GAP_PX = 3  # no-return pixels an edge pair may straddle (edge dropout)
MAX_BRACKET_M = 0.04  # edge samples from wider ray brackets are dropped
SIDE_BAND_M = 0.03  # a sample this close to a side (and not near a corner) belongs to it
CORNER_M = 0.03
MIN_SIDE_SAMPLES = 15


@dataclass(frozen=True)
class CameraCorrection:
    """E⁻¹ for the head camera: true pose ≈ believed pose @ T_cam_fix."""

    T_cam_fix: FloatArray
    n_edge_samples: int
    rms_m: float  # edge-sample residual after the fit
    solved: tuple[bool, bool, bool]  # which of world x, y, yaw the edges pinned (last view)


def apply_camera_correction(obs: Observation, fix: CameraCorrection | None) -> Observation:
    """The observation re-expressed through the corrected camera pose."""
    if fix is None:
        return obs
    Tb = obs.T_world_camera
    W = Tb @ fix.T_cam_fix @ np.linalg.inv(Tb)
    T_rgb = None if obs.T_world_rgb is None else obs.T_world_rgb @ fix.T_cam_fix
    return replace(
        obs,
        points_world_m=transform_points(W, obs.points_world_m),
        camera_centre_world_m=transform_points(W, obs.camera_centre_world_m[None])[0],
        T_world_camera=Tb @ fix.T_cam_fix,
        T_world_rgb=T_rgb,
    )


def _rays_world(obs: Observation) -> tuple[FloatArray, FloatArray]:
    """Unit ray directions per pixel (H·W×3) and the camera centre, believed frame."""
    assert obs.K is not None
    K = obs.K
    u, v = np.meshgrid(np.arange(K.width), np.arange(K.height))
    d = np.stack([(u - K.cx) / K.f_px, -(v - K.cy) / K.f_px, -np.ones(u.shape)], -1).reshape(-1, 3)
    return d @ obs.T_world_camera[:3, :3].T, obs.T_world_camera[:3, 3].copy()


def edge_samples(
    obs: Observation, table: TableModel, sigma_m: float = 0.0, seed: int = 0
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray] | None:
    """(edge sample xy [N×2], outward direction xy [N×2], bracket width [N], T_levelled_believed)
    in the view levelled by its table plane; None without the depth image."""
    if obs.depth_m is None or obs.K is None or obs.pixel_index is None:
        return None
    crop = crop_table_region(obs.points_world_m, table)
    plane = fit_table_plane(obs.points_world_m[crop], table.height_m, sigma_m, seed=seed)
    Tp = plane_correction(plane, obs.camera_centre_world_m, table.height_m)
    H, Wd = obs.K.height, obs.K.width
    n = H * Wd
    pts = np.full((n, 3), np.nan)
    pts[obs.pixel_index] = transform_points(Tp, obs.points_world_m)
    rays, cam = _rays_world(obs)
    rays = rays @ Tp[:3, :3].T
    cam = transform_points(Tp, cam[None])[0]
    h = pts[:, 2] - table.height_m
    thr = ransac_threshold_m(sigma_m)
    with np.errstate(invalid="ignore"):
        is_table = (np.abs(h) < thr).reshape(H, Wd)
        is_below = (h < -BELOW_M).reshape(H, Wd)
    no_return = ~np.isfinite(obs.depth_m)  # robot pixels are finite but absent: they stop walks
    idx = np.arange(n).reshape(H, Wd)
    pairs_t, pairs_f = [], []
    for dv, du in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        walking = is_table.copy()
        for step in range(1, MAX_GAP_PX + 2):
            sh_b = _shift(is_below, dv * step, du * step)
            sh_n = _shift(no_return, dv * step, du * step)
            hit = walking & sh_b
            if hit.any():
                t = idx[hit]
                pairs_t.append(t)
                pairs_f.append(t + (dv * Wd + du) * step)
            walking &= sh_n
            if not walking.any():
                break
    if not pairs_t:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), Tp
    t = np.concatenate(pairs_t)
    f = np.concatenate(pairs_f)

    def crossing(i: np.ndarray) -> FloatArray:
        r = rays[i]
        s = (table.height_m - cam[2]) / r[:, 2]
        return cam[:2] + s[:, None] * r[:, :2]

    a, b = crossing(t), crossing(f)
    width = np.linalg.norm(b - a, axis=1)
    mid = 0.5 * (a + b)
    direction = (b - a) / np.maximum(width, 1e-12)[:, None]
    # An edge the camera sees from outside shows the top's side face just past it: those
    # pixels sit within the plane threshold or between table and "below", so they either
    # pass as table or stop the walk unless dropped, which biases such brackets outward.
    # Keep edges the camera looks out across (its foot lies on the table side of them).
    away = np.einsum("ij,ij->i", mid - cam[:2], direction) > 0
    ok = (width > 1e-6) & (width < MAX_BRACKET_M) & away
    return mid[ok], direction[ok], width[ok], Tp


def _shift(img: np.ndarray, dv: int, du: int) -> np.ndarray:
    """out[v, u] = img[v + dv, u + du], False outside the image."""
    out = np.zeros_like(img)
    H, W = img.shape
    vs = slice(max(0, -dv), min(H, H - dv))
    us = slice(max(0, -du), min(W, W - du))
    vd = slice(max(0, dv), min(H, H + dv))
    ud = slice(max(0, du), min(W, W + du))
    out[vs, us] = img[vd, ud]
    return out


def fit_edges(
    mid: FloatArray, direction: FloatArray, width: FloatArray, table: TableModel
) -> tuple[FloatArray, int, float, tuple[bool, bool, bool]]:
    """2-D rigid correction T (3×3, homogeneous xy) that puts the samples on the table sides."""
    c = np.asarray(table.centre_xy_m, dtype=float)
    hx, hy = (float(v) for v in table.half_xy_m)
    normals = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    offsets = np.array([c[0] + hx, -(c[0] - hx), c[1] + hy, -(c[1] - hy)])
    weight = 1.0 / np.maximum(width, 0.01) ** 2  # a uniform bracket's variance is width²/12
    theta, t = 0.0, np.zeros(2)
    band = SIDE_BAND_M
    n_used, rms = 0, float("nan")
    solved = (False, False, False)
    for _ in range(4):
        cs, sn = np.cos(theta), np.sin(theta)
        R = np.array([[cs, -sn], [sn, cs]])
        p = (mid - c) @ R.T + c + t
        dirs = direction @ R.T
        dist = p @ normals.T - offsets  # signed distance outside each side
        along_ok = np.column_stack(
            [np.abs(p[:, 1] - c[1]) < hy - CORNER_M] * 2
            + [np.abs(p[:, 0] - c[0]) < hx - CORNER_M] * 2
        )
        facing = dirs @ normals.T > 0.5
        cand = (np.abs(dist) < band) & along_ok & facing
        side = np.where(cand, np.abs(dist), np.inf).argmin(axis=1)
        use = cand[np.arange(len(p)), side]
        if use.sum() < MIN_SIDE_SAMPLES:
            break
        nk = normals[side[use]]
        pm = (mid - c)[use] @ R.T
        r0 = dist[np.arange(len(p)), side][use]
        # d(dist)/d(dθ) = n · J (p − c) with J the 90° turn; d/dt = n.
        lever = np.einsum("ij,ij->i", nk, np.column_stack([-pm[:, 1], pm[:, 0]]))
        A = np.column_stack([lever, nk])
        w = weight[use]
        has_x = int((np.abs(nk[:, 0]) > 0.5).sum()) >= MIN_SIDE_SAMPLES
        has_y = int((np.abs(nk[:, 1]) > 0.5).sum()) >= MIN_SIDE_SAMPLES
        # Yaw needs a side with enough length; x and y each need a side facing that way.
        cols = [k for k, ok in ((0, has_x or has_y), (1, has_x), (2, has_y)) if ok]
        Aw = A[:, cols] * np.sqrt(w)[:, None]
        x = np.linalg.lstsq(Aw, -r0 * np.sqrt(w), rcond=None)[0]
        step = np.zeros(3)
        step[cols] = x
        theta += step[0]
        t = t + step[1:]
        res = r0 + A @ step
        rms = float(np.sqrt(np.average(res**2, weights=w)))
        n_used = int(use.sum())
        solved = (has_x, has_y, has_x or has_y)
        band = max(0.012, min(band, 4.0 * rms))
    cs, sn = np.cos(theta), np.sin(theta)
    T = np.eye(3)
    T[:2, :2] = [[cs, -sn], [sn, cs]]
    T[:2, 2] = c + t - T[:2, :2] @ c
    return T, n_used, rms, solved


def estimate_camera_correction(
    views: Sequence[Observation], table: TableModel, sigma_m: float = 0.0, seed: int = 0
) -> CameraCorrection | None:
    """E⁻¹ from the survey views' table plane and edges; None if no view shows enough edge."""
    fixes, weights = [], []
    n_total, rms_all = 0, []
    solved = (False, False, False)
    for i, obs in enumerate(views):
        got = edge_samples(obs, table, sigma_m, seed + i)
        if got is None or len(got[0]) < MIN_SIDE_SAMPLES:
            continue
        mid, direction, width, Tp = got
        T2, n_used, rms, sv = fit_edges(mid, direction, width, table)
        if n_used < MIN_SIDE_SAMPLES or not all(sv):
            continue
        C2 = np.eye(4)
        C2[:2, :2] = T2[:2, :2]
        C2[:2, 3] = T2[:2, 2]
        C = C2 @ Tp
        Tb = obs.T_world_camera
        fixes.append(np.linalg.inv(Tb) @ C @ Tb)
        weights.append(float(n_used))
        n_total += n_used
        rms_all.append(rms)
        solved = sv
    if not fixes:
        return None
    w = np.array(weights) / sum(weights)
    t = sum(wi * F[:3, 3] for wi, F in zip(w, fixes, strict=True))
    M = sum(wi * F[:3, :3] for wi, F in zip(w, fixes, strict=True))
    U, _, Vt = np.linalg.svd(M)
    R = U @ np.diag([1.0, 1.0, float(np.linalg.det(U @ Vt))]) @ Vt
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return CameraCorrection(T, n_total, float(np.mean(rms_all)), solved)
