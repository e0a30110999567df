"""Coarse 3-D templates: top-down height maps of each object over yaw, matched by depth comparison.

A template is the object's resting surface seen from above the table: per 1 cm cell, the
height of its top surface. Observed clusters (in the table-corrected frame) give the same map,
so the similarity needs no camera model and the library is built once per model, a priori
(paper II-B: "coarse 3-D geometric templates ... at a 5 to 10 degree resolution"), and cached
on disk keyed by the model's geometry hash.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from .._spatial import FloatArray
from ._models import ObjectModel

CELL_M = 0.01
GRID = 48  # cells per side: 48 cm covers the longest object (shovel, 37 cm) at any yaw
YAW_STEP_DEG = 5.0
MIN_HEIGHT_M = 0.01  # what rises less than this above the table is table to the segmenter
_VERSION = 1


def default_cache_dir() -> Path:
    return Path(os.environ.get("BARTOP_TEMPLATE_CACHE", Path.home() / ".cache/bartop/templates"))


@dataclass(frozen=True)
class TemplateLibrary:
    """Height maps [n_yaw, GRID, GRID] (NaN where the object is absent) and per-yaw offsets."""

    name: str
    yaws_rad: FloatArray
    heights_m: NDArray[np.float32] = field(repr=False)
    centre_offset_xy_m: FloatArray = field(repr=False)  # footprint centroid − body origin


def _height_map(points_xyh: FloatArray) -> tuple[NDArray[np.float32], FloatArray]:
    """Top-surface height per cell, the grid centred on the footprint's cell centroid."""
    xy = points_xyh[:, :2]
    h = points_xyh[:, 2]
    cells = np.floor(xy / CELL_M).astype(np.int64)
    uniq = np.unique(cells, axis=0)
    centre = (uniq.mean(axis=0) + 0.5) * CELL_M
    ij = np.floor((xy - centre) / CELL_M).astype(np.int64) + GRID // 2
    ok = np.all((ij >= 0) & (ij < GRID), axis=1)
    hm = np.full(GRID * GRID, -np.inf, dtype=np.float32)
    np.maximum.at(hm, ij[ok, 0] * GRID + ij[ok, 1], h[ok].astype(np.float32))
    hm[~np.isfinite(hm)] = np.nan
    return hm.reshape(GRID, GRID), centre


def observed_height_map(
    points_world_m: FloatArray, table_height_m: float
) -> tuple[NDArray[np.float32], FloatArray]:
    """Height map of an observed cluster; small holes from sparse depth sampling closed."""
    p = np.asarray(points_world_m, dtype=float)
    hm, centre = _height_map(np.column_stack([p[:, :2], p[:, 2] - table_height_m]))
    filled = np.where(np.isnan(hm), -1.0, hm)
    closed = ndimage.grey_closing(filled, size=(3, 3))
    hm = np.where(closed > MIN_HEIGHT_M * 0.5, closed, np.nan).astype(np.float32)
    return hm, centre


def build_library(model: ObjectModel, yaw_step_deg: float = YAW_STEP_DEG) -> TemplateLibrary:
    rest = model.rest_points()
    rest = rest[rest[:, 2] >= MIN_HEIGHT_M]
    yaws = np.deg2rad(np.arange(0.0, 360.0, yaw_step_deg))
    maps, offs = [], []
    for a in yaws:
        c, s = np.cos(a), np.sin(a)
        xy = rest[:, :2] @ np.array([[c, s], [-s, c]])
        hm, centre = _height_map(np.column_stack([xy, rest[:, 2]]))
        maps.append(hm)
        offs.append(centre)
    return TemplateLibrary(model.name, yaws, np.array(maps), np.array(offs))


_MEMORY: dict[tuple[str, str, str, float], TemplateLibrary] = {}


def load_library(
    model: ObjectModel, cache_dir: Path | str | None = None, yaw_step_deg: float = YAW_STEP_DEG
) -> TemplateLibrary:
    """The model's library: from memory, else the disk cache, else built and stored."""
    d = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    key = (model.name, model.geometry_hash, str(d), float(yaw_step_deg))
    if key not in _MEMORY:
        _MEMORY[key] = _load_library(model, d, yaw_step_deg)
    return _MEMORY[key]


def _load_library(
    model: ObjectModel, cache_dir: Path | str | None = None, yaw_step_deg: float = YAW_STEP_DEG
) -> TemplateLibrary:
    d = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    key = f"{model.name}-{model.geometry_hash}-v{_VERSION}-c{CELL_M}-g{GRID}-y{yaw_step_deg:g}"
    path = d / f"{key}.npz"
    if path.exists():
        try:
            z = np.load(path)
            return TemplateLibrary(model.name, z["yaws"], z["heights"], z["offsets"])
        except (OSError, ValueError, KeyError):
            pass  # a torn or stale file: rebuild it
    lib = build_library(model, yaw_step_deg)
    d.mkdir(parents=True, exist_ok=True)
    tmp = d / f"{key}.{os.getpid()}.tmp.npz"
    np.savez(tmp, yaws=lib.yaws_rad, heights=lib.heights_m, offsets=lib.centre_offset_xy_m)
    os.replace(tmp, path)  # atomic: concurrent builders never see half a file
    return lib


def match_templates(
    lib: TemplateLibrary, observed_hm: NDArray[np.float32], height_tol_m: float = 0.012
) -> FloatArray:
    """Similarity per yaw in [0, 1]: cells where both maps agree in height within tolerance,
    over the union of occupied cells (an IoU weighted by depth agreement)."""
    occ_t = ~np.isnan(lib.heights_m)
    occ_o = ~np.isnan(observed_hm)
    both = occ_t & occ_o[None]
    with np.errstate(invalid="ignore"):
        agree = both & (np.abs(lib.heights_m - observed_hm[None]) < height_tol_m)
    union = (occ_t | occ_o[None]).sum(axis=(1, 2))
    return agree.sum(axis=(1, 2)) / np.maximum(union, 1)


def shift_search(
    template_hm: NDArray[np.float32],
    observed_hm: NDArray[np.float32],
    radius: int = 6,
    height_tol_m: float = 0.012,
) -> tuple[float, int, int]:
    """(score, di, dj): the whole-cell shift of one template over the observed map that
    `match_templates` scores best (template cell (a, b) on observed cell (a + di, b + dj)).

    The maps are centred on their footprints' centroids, which a partly seen object (a
    shovel's flat blade, a hammer head behind the arm) drags along its handle: the shift
    puts the parts that were seen on each other.
    """
    r = radius
    occ_t = ~np.isnan(template_hm)
    if not occ_t.any():
        return 0.0, 0, 0
    rows, cols = np.nonzero(occ_t.any(axis=1))[0], np.nonzero(occ_t.any(axis=0))[0]
    a0, a1, b0, b1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    t = template_hm[a0:a1, b0:b1]
    occ_t = occ_t[a0:a1, b0:b1]
    pad = np.pad(observed_hm, r, constant_values=np.nan)[a0 : a1 + 2 * r, b0 : b1 + 2 * r]
    win = np.lib.stride_tricks.sliding_window_view(pad, t.shape)  # [2r+1, 2r+1, h, w]
    both = occ_t & ~np.isnan(win)
    with np.errstate(invalid="ignore"):
        agree = both & (np.abs(win - t) < height_tol_m)
    # The union over the whole grid: every observed cell (the object sits well inside it)
    # plus the template's, less the shared ones.
    union = int((~np.isnan(observed_hm)).sum()) + int(occ_t.sum()) - both.sum(axis=(2, 3))
    score = agree.sum(axis=(2, 3)) / np.maximum(union, 1)
    k = int(np.argmax(score))
    di, dj = divmod(k, 2 * r + 1)
    return float(score.flat[k]), di - r, dj - r


def best_yaws(
    scores: FloatArray, yaws_rad: FloatArray, k: int = 3, separation_deg: float = 20.0
) -> list[int]:
    """Indices of the k best yaws that are at least `separation_deg` apart (local optima)."""
    order = np.argsort(-scores)
    out: list[int] = []
    for i in order:
        if all(
            abs((yaws_rad[i] - yaws_rad[j] + np.pi) % (2 * np.pi) - np.pi)
            > np.deg2rad(separation_deg)
            for j in out
        ):
            out.append(int(i))
        if len(out) == k:
            break
    return out
