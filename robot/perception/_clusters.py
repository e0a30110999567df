"""Grouping object points: connected components on a voxel grid, and the object size filter."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .._spatial import FloatArray
from ._cloud import check_points

# FACTS.md: 1.5 cm cells matched DBSCAN (eps 2.5 cm) at a tenth of its cost. Two points link
# only if their cells touch, so groups farther apart than two cells (3 cm, the scene's
# placement gap) never merge.
CELL_M = 0.015

_OFFSETS = np.array(
    [
        (dx, dy, dz)
        for dx in (-1, 0, 1)
        for dy in (-1, 0, 1)
        for dz in (-1, 0, 1)
        if (dx, dy, dz) > (0, 0, 0)
    ],
    dtype=np.int64,
)


def grid_components(
    points: FloatArray, cell_m: float = CELL_M, min_points: int = 1
) -> list[NDArray[np.int_]]:
    """Index arrays of the 26-connected components of occupied cells, largest first."""
    p = check_points(points)
    if len(p) == 0:
        return []
    keys = np.floor(p / cell_m).astype(np.int64)
    keys -= keys.min(axis=0) - 1
    span = keys.max(axis=0) + 2
    code = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    cells, point_cell = np.unique(code, return_inverse=True)
    point_cell = point_cell.ravel()
    n = len(cells)
    rows, cols = [], []
    for off in _OFFSETS:
        nb = cells + (off[0] * span[1] + off[1]) * span[2] + off[2]
        j = np.searchsorted(cells, nb)
        j = np.minimum(j, n - 1)
        hit = cells[j] == nb
        rows.append(np.nonzero(hit)[0])
        cols.append(j[hit])
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    graph = coo_matrix((np.ones(len(r), dtype=np.int8), (r, c)), shape=(n, n))
    _, cell_label = connected_components(graph, directed=False)
    label = cell_label[point_cell]
    groups = [np.nonzero(label == k)[0] for k in np.unique(label)]
    groups = [g for g in groups if len(g) >= min_points]
    groups.sort(key=len, reverse=True)
    return groups


def footprint_extent(points: FloatArray) -> tuple[FloatArray, float]:
    """(xy extents along the principal axes, long side first [m]; yaw of the long axis)."""
    p = check_points(points)
    xy = p[:, :2] - p[:, :2].mean(axis=0)
    if len(p) < 3:
        return np.zeros(2), 0.0
    _w, v = np.linalg.eigh(np.cov(xy.T))
    axis = v[:, 1]
    proj = xy @ v[:, ::-1]
    ext = proj.max(axis=0) - proj.min(axis=0)
    return ext, float(np.arctan2(axis[1], axis[0]))


def extent_compatible(
    extent_m: FloatArray, model_extent_m: FloatArray, slack_m: float = 0.045, min_frac: float = 0.25
) -> bool:
    """Is an observed (long, short, height) extent what this model could show?

    Never much bigger than the model (slack covers noise and the footprint's PCA axes), and
    not far smaller (`min_frac`: occlusion and dropout hide parts, the size filter must not).
    """
    e = np.asarray(extent_m, dtype=float)
    m = np.asarray(model_extent_m, dtype=float)
    if np.any(e > m + slack_m):
        return False
    return bool(e[0] >= min_frac * m[0] and e[2] >= min_frac * m[2] - slack_m)
