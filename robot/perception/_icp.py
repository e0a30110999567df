"""Viewpoint-constrained ICP: only model points the camera could see take part.

The object rests on the table, so the refinement moves it in x, y, z and yaw only: a 4-DoF
point-to-plane Gauss-Newton with the model's own (exact) normals. Each stage first culls the
model to what is visible from the camera centre at the current pose (back faces and points
hidden behind nearer model surface), so a correspondence never lands on a face the camera
cannot see (paper II-B, Fig. 4).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from .._sensors import Intrinsics
from .._spatial import FloatArray
from ._models import ObjectModel
from ._templates import MIN_HEIGHT_M

STAGES_M = (0.02, 0.006)  # FACTS.md: point-to-plane at 2.0 then 0.6 cm correspondence distance
ITERATIONS = 12
ZBUF_CELL_M = 0.005  # visibility z-buffer cell at the object's distance (model spacing × 1.7)
ZBUF_DEPTH_TOL_M = 0.006
# The depth image check of the final pose: a model point whose pixel reads this much nearer is
# hidden (by the arm, another object) and leaves the coverage; this much farther, the camera
# saw through where the model puts surface (free space).
DEPTH_TOL_M = 0.008
ICP_MAX_POINTS = 8000  # bigger models (pelican case, floodlight) are thinned to about this
_THIN: dict[tuple[str, str], NDArray[np.int_]] = {}


def icp_subset(model: ObjectModel) -> NDArray[np.int_]:
    """Indices of the model points the iterations use: one per voxel for big models.

    The final fitness and coverage still use every model point.
    """
    key = (model.name, model.geometry_hash)
    if key not in _THIN:
        P = model.points_body_m
        if len(P) <= ICP_MAX_POINTS:
            _THIN[key] = np.arange(len(P))
        else:
            voxel = 0.003 * np.sqrt(len(P) / ICP_MAX_POINTS)  # surface points scale as 1/s²
            keys = np.floor(P / voxel).astype(np.int64)
            _, first = np.unique(keys, axis=0, return_index=True)
            _THIN[key] = np.sort(first)
    return _THIN[key]


@dataclass(frozen=True)
class DepthImage:
    """A view's z-depth image (NaN: no return) and its camera, in the cloud's (world) frame."""

    depth_m: NDArray[np.floating] = field(repr=False)
    K: Intrinsics
    T_camera_world: FloatArray

    def check(
        self, points_world: FloatArray, tol_m: float = DEPTH_TOL_M
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_], NDArray[np.bool_]]:
        """(hidden, seen_through, agrees) masks over each point's 3×3 pixel window: every
        pixel with a return reads nearer / every one farther than the point / neither (all
        False where the window has no return).

        The window absorbs the pose's and the pixel grid's sub-pixel slack: a thin part (a
        screwdriver's 6 mm shaft) is often missed by the one pixel its model point rounds to.
        """
        T = self.T_camera_world
        pc = points_world @ T[:3, :3].T + T[:3, 3]
        z = -pc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.rint(self.K.cx + self.K.f_px * pc[:, 0] / z)
            v = np.rint(self.K.cy - self.K.f_px * pc[:, 1] / z)
        ok = (z > 0) & (u >= 1) & (u < self.K.width - 1) & (v >= 1) & (v < self.K.height - 1)
        n = len(z)
        lo = np.full(n, np.inf)
        hi = np.full(n, -np.inf)
        if ok.any():
            ui, vi = u[ok].astype(np.int64), v[ok].astype(np.int64)
            win = np.stack(
                [self.depth_m[vi + dv, ui + du] for dv in (-1, 0, 1) for du in (-1, 0, 1)]
            ).astype(float)
            with np.errstate(invalid="ignore"):
                lo[ok] = np.nanmin(np.where(np.isnan(win), np.inf, win), axis=0)
                hi[ok] = np.nanmax(np.where(np.isnan(win), -np.inf, win), axis=0)
        seen = np.isfinite(lo)
        hidden = seen & (hi < z - tol_m)
        through = seen & (lo > z + tol_m)
        return hidden, through, seen & ~hidden & ~through


@dataclass(frozen=True)
class IcpResult:
    T_world_object: FloatArray
    fitness: float  # fraction of observed points within the final distance of the model
    rmse_m: float  # over those inliers
    # Fraction of visible model points with an observed point within 1.5 cm; with a depth
    # image, points hidden behind something nearer (the arm, another object) do not count.
    coverage: float
    n_visible: int
    free_space: float = 0.0  # fraction of those model points the depth image sees through


def visible_mask(
    points_world: FloatArray, normals_world: FloatArray, camera_centre_world_m: FloatArray
) -> NDArray[np.bool_]:
    """Model points facing the camera and nearest to it along their line of sight."""
    ray = points_world - camera_centre_world_m
    dist = np.linalg.norm(ray, axis=1)
    front = np.einsum("ij,ij->i", normals_world, ray) < 0
    idx = np.nonzero(front)[0]
    out = np.zeros(len(points_world), dtype=bool)
    if len(idx) == 0:
        return out
    # A pinhole about the cloud's centre direction, cells of ZBUF_CELL_M at the object.
    axis = points_world[idx].mean(axis=0) - camera_centre_world_m
    rng = float(np.linalg.norm(axis))
    axis /= rng
    u1 = np.cross(axis, [0.0, 0.0, 1.0])
    if np.linalg.norm(u1) < 1e-6:
        u1 = np.cross(axis, [1.0, 0.0, 0.0])
    u1 /= np.linalg.norm(u1)
    u2 = np.cross(axis, u1)
    r = ray[idx]
    depth = r @ axis
    cell = ZBUF_CELL_M / rng
    iu = np.floor((r @ u1) / depth / cell).astype(np.int64)
    iv = np.floor((r @ u2) / depth / cell).astype(np.int64)
    key = (iu - iu.min()) * (iv.max() - iv.min() + 1) + (iv - iv.min())
    zmin = np.full(int(key.max()) + 1, np.inf)
    np.minimum.at(zmin, key, dist[idx])
    out[idx[dist[idx] <= zmin[key] + ZBUF_DEPTH_TOL_M]] = True
    return out


def _yaw_matrix(a: float) -> FloatArray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _segmentable_all(model: ObjectModel, T: FloatArray, table_height_m: float) -> NDArray[np.bool_]:
    z = model.points_body_m @ T[2, :3] + T[2, 3]
    return z >= table_height_m + MIN_HEIGHT_M


def _segmentable(model: ObjectModel, T: FloatArray, table_height_m: float) -> NDArray[np.bool_]:
    return _segmentable_all(model, T, table_height_m)[icp_subset(model)]


def refine_pose(
    model: ObjectModel,
    T_init: FloatArray,
    observed_world_m: FloatArray,
    camera_centre_world_m: FloatArray,
    table_height_m: float,
    stages_m: tuple[float, ...] = STAGES_M,
    iterations: int = ITERATIONS,
    depth: DepthImage | None = None,
) -> IcpResult:
    """Refine an object pose against observed cluster points (world frame, table-corrected).

    With the view's `depth` image the final coverage leaves out model points hidden behind
    something nearer and `free_space` counts those the camera saw through.
    """
    T = np.array(T_init, dtype=float)
    q = np.asarray(observed_world_m, dtype=float)
    cam = np.asarray(camera_centre_world_m, dtype=float)
    sub = icp_subset(model)
    P, N = model.points_body_m[sub], model.normals_body[sub]
    vis = np.zeros(len(P), dtype=bool)
    for max_d in stages_m:
        R, t = T[:3, :3], T[:3, 3]
        vis = visible_mask(P @ R.T + t, N @ R.T, cam) & _segmentable(model, T, table_height_m)
        if vis.sum() < 10:
            break
        Pv, Nv = P[vis], N[vis]
        tree = cKDTree(Pv)
        for _ in range(iterations):
            R, t = T[:3, :3], T[:3, 3]
            q_body = (q - t) @ R  # observed points in the body frame
            d, j = tree.query(q_body, distance_upper_bound=max_d)
            ok = np.isfinite(d)
            if ok.sum() < 6:
                break
            p_w = Pv[j[ok]] @ R.T + t
            n_w = Nv[j[ok]] @ R.T
            qo = q[ok]
            pivot = p_w.mean(axis=0)
            arm = p_w - pivot
            # n · (ẑ × arm): the yaw column, written out (np.cross costs more than the solve).
            A = np.column_stack([n_w[:, 1] * arm[:, 0] - n_w[:, 0] * arm[:, 1], n_w])
            b = -np.einsum("ij,ij->i", n_w, p_w - qo)
            # Damping keeps yaw of a ball or a cylinder's axis-slide from wandering.
            x = np.linalg.solve(A.T @ A + 1e-6 * len(b) * np.eye(4), A.T @ b)
            Rz = _yaw_matrix(float(x[0]))
            T_new = np.eye(4)
            T_new[:3, :3] = Rz @ R
            T_new[:3, 3] = Rz @ (t - pivot) + pivot + x[1:]
            T = T_new
            if abs(x[0]) < 1e-5 and np.linalg.norm(x[1:]) < 1e-5:
                break
    R, t = T[:3, :3], T[:3, 3]
    P, N = model.points_body_m, model.normals_body
    vis = visible_mask(P @ R.T + t, N @ R.T, cam) & _segmentable_all(model, T, table_height_m)
    final_d = stages_m[-1]
    if vis.sum() == 0:
        return IcpResult(T, 0.0, float("inf"), 0.0, 0)
    Pw = P[vis] @ R.T + t
    d_obs, _ = cKDTree(Pw).query(q, distance_upper_bound=final_d)
    inl = np.isfinite(d_obs)
    d_mod, _ = cKDTree(q).query(Pw, distance_upper_bound=0.015)
    fitness = float(inl.mean()) if len(q) else 0.0
    rmse = float(np.sqrt(np.mean(d_obs[inl] ** 2))) if inl.any() else float("inf")
    matched = np.isfinite(d_mod)
    free = 0.0
    if depth is not None:
        # The depth image also explains model points the segmenter missed (a shaft too thin
        # to rise clear of the noise band): a pixel that reads the point's depth matches it.
        # A pixel with no return says nothing: it leaves the coverage like a hidden point.
        hidden, through, agrees = depth.check(Pw)
        shown = ~hidden & (through | agrees)
        if shown.any():
            matched = (matched | agrees)[shown]
            free = float(through[shown].mean())
    coverage = float(matched.mean()) if len(matched) else 0.0
    return IcpResult(T, fitness, rmse, coverage, int(vis.sum()), free)
