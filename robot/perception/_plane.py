"""The table plane: seeded RANSAC near the mapped height, and the extrinsic fix it gives."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .._seeds import derive_seed
from .._spatial import FloatArray
from ._cloud import check_points
from ._errors import PerceptionError

MIN_TABLE_POINTS = 200
MAX_TILT_DEG = 10.0
RANSAC_SCORE_POINTS = 4096  # hypotheses are scored on a fixed random subset (refit uses all)


@dataclass(frozen=True)
class Plane:
    """n·x + d = 0 with unit normal n pointing up; `inliers` indexes the fitted cloud."""

    normal: FloatArray
    d: float
    inliers: NDArray[np.bool_]
    rmse_m: float

    def height_m(self, points: FloatArray) -> FloatArray:
        """Signed distance of each point above the plane."""
        return np.asarray(points) @ self.normal + self.d


def ransac_threshold_m(sigma_m: float) -> float:
    """FACTS.md: max(8 mm, 2.5 σ) separated table from objects at every noise level tried."""
    return max(0.008, 2.5 * sigma_m)


def fit_table_plane(
    points: FloatArray,
    expected_height_m: float,
    sigma_m: float = 0.0,
    band_m: float = 0.05,
    iterations: int = 200,
    seed: int = 0,
) -> Plane:
    """RANSAC plane among points within `band_m` of the mapped table height, then least squares.

    RANSAC here is our own, vectorised and seeded by `derive_seed`: open3d 0.20's
    `segment_plane` returned different planes for the same points and the same
    `utility.random.seed` (3-4 calls in 40 on this machine, OMP_NUM_THREADS=1 too), which made
    perception trials unrepeatable; and its seed takes only 32 bits.

    The band keeps the floor and tall objects out; the calibration error (~1 cm, 0.5°) moves
    the table by much less than the band. Raises PerceptionError("no_table") when no
    near-horizontal plane with enough support is found.
    """
    p = check_points(points)
    band = np.nonzero(np.abs(p[:, 2] - expected_height_m) < band_m)[0]
    if len(band) < MIN_TABLE_POINTS:
        raise PerceptionError(
            "no_table",
            f"no table in view: {len(band)} points near the table height "
            f"{expected_height_m:.3f} m (need {MIN_TABLE_POINTS})",
        )
    thr = ransac_threshold_m(sigma_m)
    rng = np.random.default_rng(derive_seed(seed, "table_plane", bits=64))
    pb = p[band]
    n, d = _ransac_plane(pb, thr, iterations, rng)
    # Refit on the inliers by least squares (RANSAC's plane comes from 3 points only).
    for _ in range(2):
        inl = np.abs(pb @ n + d) < thr
        if inl.sum() < MIN_TABLE_POINTS:
            break
        q = pb[inl]
        c = q.mean(axis=0)
        n = np.linalg.svd(q - c, full_matrices=False)[2][2]
        if n[2] < 0:
            n = -n
        d = float(-n @ c)
    tilt = np.rad2deg(np.arccos(np.clip(n[2], -1.0, 1.0)))
    resid = p @ n + d
    inliers = np.abs(resid) < thr
    if tilt > MAX_TILT_DEG or inliers.sum() < MIN_TABLE_POINTS:
        raise PerceptionError(
            "no_table",
            f"no table in view: best plane is tilted {tilt:.1f} deg with "
            f"{int(inliers.sum())} inliers",
        )
    return Plane(n, d, inliers, float(np.sqrt(np.mean(resid[inliers] ** 2))))


def _ransac_plane(
    points: FloatArray, thr_m: float, iterations: int, rng: np.random.Generator
) -> tuple[FloatArray, float]:
    """The plane through 3 random points with the most points within thr_m (unit n, n_z >= 0).

    All hypotheses are drawn and scored at once; ties go to the first drawn, so the result
    depends on the points and the generator only.
    """
    if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
        raise PerceptionError(
            "bad_input", f"RANSAC iterations must be an int >= 1, got {iterations!r}"
        )
    tri = points[rng.integers(0, len(points), size=(iterations, 3))]  # (I, 3 points, xyz)
    u, v = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    n = np.stack(
        [
            u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1],
            u[:, 2] * v[:, 0] - u[:, 0] * v[:, 2],
            u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0],
        ],
        axis=1,
    )
    length = np.linalg.norm(n, axis=1)
    ok = length > 1e-12  # collinear or repeated samples span no plane
    n = np.where(ok[:, None], n / np.where(ok, length, 1.0)[:, None], 0.0)
    n *= np.where(n[:, 2] < 0, -1.0, 1.0)[:, None]
    d = -np.einsum("ij,ij->i", n, tri[:, 0])
    if len(points) > RANSAC_SCORE_POINTS:
        points = points[rng.choice(len(points), RANSAC_SCORE_POINTS, replace=False)]
    support = (np.abs(points @ n.T + d) < thr_m).sum(axis=0)
    support[~ok] = -1
    best = int(np.argmax(support))
    if support[best] < 3:
        raise PerceptionError("no_table", "no table in view: RANSAC found no plane")
    return n[best], float(d[best])


def plane_correction(plane: Plane, pivot_world_m: FloatArray, table_height_m: float) -> FloatArray:
    """T_corrected_believed: rotate about the camera centre so the plane is level, then lift it
    to the mapped table height.

    The head camera's calibration error is a rigid motion of the whole cloud about the camera;
    the table plane pins three of its six degrees of freedom (tilt about two axes and height).
    Pivoting at the camera centre leaves no spurious horizontal shift from the tilt fix.
    """
    n = plane.normal
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(n, z)
    s, c = float(np.linalg.norm(axis)), float(n @ z)
    if s < 1e-12:
        R = np.eye(3)
    else:
        k = axis / s
        Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        R = np.eye(3) + s * Kx + (1 - c) * Kx @ Kx
    pivot = np.asarray(pivot_world_m, dtype=float)
    p0 = -plane.d * n  # a point on the plane
    z_after = (R @ (p0 - pivot) + pivot)[2]
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = pivot - R @ pivot + np.array([0.0, 0.0, table_height_m - z_after])
    return T


def transform_points(T: FloatArray, points: FloatArray) -> FloatArray:
    return np.asarray(points) @ T[:3, :3].T + T[:3, 3]
