"""The safety camera's active near-infrared frame: retro-reflective material shows bright.

APPLE's human detection (II-B, Fig. 2) lights the scene with its own near-infrared source and
sees the reflective bands of safety garments as the brightest things in view, almost
independently of the hall's lighting. We render that physically, GL-free: one ray per pixel
from the camera (`mj_multiRay`, as the ray-cast depth fallback does) gives each pixel's z-depth
and the geom it hits; a geom's material decides its reflectance (the `retroreflective`
material returns `RETRO_GAIN` times what diffuse paint does). The source is at the camera, so
irradiance falls with 1/r^2 and so does the returned intensity: a vest stays above the
detection threshold (0.6 of full scale) out to ~22 m, and plain surfaces only closer than
~0.9 m — the system's 1-20 m range. Sensor noise is added per pixel (and to depth, scaled
with range).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from ..._names import model_id
from ..._spatial import FloatArray
from ...fixtures import RETROREFLECTIVE_MATERIAL

RETRO_GAIN = 600.0  # retro-reflective vs diffuse return (garment bands: hundreds of times)
DIFFUSE_REFLECTANCE = 0.5  # at 1 m a diffuse surface returns half of full scale
MAX_RANGE_M = 30.0  # rays go no farther (the source's reach)
INTENSITY_NOISE = 0.02  # per-pixel noise, in full-scale units
_VISIBLE = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)  # what cameras see (no helper geoms)


@dataclass(frozen=True)
class PinholeCamera:
    """Square-pixel pinhole with a centred axis (a MuJoCo camera's intrinsics)."""

    f_px: float
    cx: float
    cy: float
    width: int
    height: int

    @property
    def hfov_rad(self) -> float:
        return 2.0 * math.atan(0.5 * self.width / self.f_px)


@dataclass(frozen=True)
class ReflectiveFrame:
    """One active-NIR frame: intensity (H×W, 0..1, saturating), z-depth [m] (NaN: nothing
    within range), the believed camera pose it was taken from and the sample time."""

    t_s: float
    intensity: NDArray[np.float32]
    depth_m: NDArray[np.float32]
    T_world_cam: FloatArray
    camera: PinholeCamera


class ReflectiveCamera:
    """Renders `ReflectiveFrame`s of one MJCF camera of a World (robot/ only: it ray-casts on
    a copy of the World's data)."""

    def __init__(
        self, world: object, camera: str, width: int, height: int, seed_rng: np.random.Generator
    ) -> None:
        m: mujoco.MjModel = world.mj_model  # type: ignore[attr-defined]
        self._world = world
        self.name = camera
        self._cam = model_id(m, "camera", camera)
        self._body = int(m.cam_bodyid[self._cam])
        f = 0.5 * height / math.tan(math.radians(float(m.cam_fovy[self._cam])) / 2.0)
        self.camera = PinholeCamera(f, (width - 1) / 2.0, (height - 1) / 2.0, width, height)
        u, v = np.meshgrid(np.arange(width), np.arange(height))
        # Camera-frame rays with z = -1: mj_multiRay's distance is then the z-depth.
        self._rays_cam = np.stack(
            [(u - self.camera.cx) / f, -(v - self.camera.cy) / f, -np.ones(u.shape)], axis=-1
        ).reshape(-1, 3)
        self._reflectance = self._geom_reflectance(m)
        self._rng = seed_rng

    @staticmethod
    def _geom_reflectance(m: mujoco.MjModel) -> FloatArray:
        retro = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, RETROREFLECTIVE_MATERIAL)
        r = np.full(m.ngeom + 1, DIFFUSE_REFLECTANCE)  # the last entry: no hit
        r[-1] = 0.0
        if retro >= 0:
            r[:-1][m.geom_matid == retro] = DIFFUSE_REFLECTANCE * RETRO_GAIN
        return r

    def capture(self) -> ReflectiveFrame:
        w = self._world
        m = w.mj_model  # type: ignore[attr-defined]
        d = w.clone_data()  # type: ignore[attr-defined]
        T_true = w.T_world_camera(self.name, believed=False)  # type: ignore[attr-defined]
        T_believed = w.T_world_camera(self.name, believed=True)  # type: ignore[attr-defined]
        realism = w.realism  # type: ignore[attr-defined]
        n = self._rays_cam.shape[0]
        vec = (self._rays_cam @ T_true[:3, :3].T).ravel()
        dist = np.zeros(n)
        geom = np.zeros(n, dtype=np.int32)
        mujoco.mj_multiRay(
            m,
            d,
            T_true[:3, 3].copy(),
            vec,
            _VISIBLE,
            True,
            self._body,
            geom,
            dist,
            None,
            n,
            MAX_RANGE_M,
        )
        hit = (geom >= 0) & (dist > 0) & (dist <= MAX_RANGE_M)
        z = np.where(hit, dist, np.nan)
        # Range along the ray (the source-to-surface distance the light travels each way).
        r = z * np.sqrt(1.0 + self._rays_cam[:, 0] ** 2 + self._rays_cam[:, 1] ** 2)
        refl = self._reflectance[np.where(hit, geom, -1)]
        with np.errstate(invalid="ignore", divide="ignore"):
            inten = np.where(hit, refl / np.maximum(r, 0.05) ** 2, 0.0)
        inten = inten + self._rng.normal(0.0, INTENSITY_NOISE, n)
        sigma = realism.depth_noise_sigma_m
        if sigma > 0:
            z = z + self._rng.normal(0.0, 1.0, n) * sigma * np.maximum(z, 1.0)
        H, W = self.camera.height, self.camera.width
        return ReflectiveFrame(
            float(d.time),
            np.clip(inten, 0.0, 1.0).reshape(H, W).astype(np.float32),
            z.reshape(H, W).astype(np.float32),
            T_believed,
            self.camera,
        )
