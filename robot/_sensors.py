"""Head cameras: RGB and depth by MuJoCo's offscreen renderer, or by ray casting without GL.

Depth images hold z-depth along the camera's optical axis in metres, NaN where nothing was hit.
Point clouds are expressed in the world frame through whichever camera pose the caller passes:
the true one for ground truth, the believed (mis-calibrated) one for perception.
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from ._errors import UnknownNameError
from ._names import model_id
from ._realism import Realism
from ._spatial import FloatArray, make_transform
from ._spec import CameraSpec

log = logging.getLogger(__name__)

# Geom groups the cameras see: 0-2 are visual groups; group 3+ holds collision-only helpers.
VISIBLE_GROUPS = np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8)
MAX_DEPTH_M = 4.0  # beyond this the time-of-flight camera returns nothing


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels; MuJoCo cameras have square pixels and a centred axis."""

    f_px: float
    cx: float
    cy: float
    width: int
    height: int


class CameraRig:
    """Renders a robot's cameras (its spec's `cameras`) from the World's MjModel/MjData."""

    def __init__(
        self,
        model: mujoco.MjModel,
        cameras: tuple[CameraSpec, ...],
        use_gl: bool | None = None,
    ) -> None:
        self._model = model
        self._specs = {c.name: c for c in cameras}
        self._renderers: dict[tuple[int, int], Any] = {}
        self._cam_ids = {name: model_id(model, "camera", name) for name in self._specs}
        self.use_gl = self._probe_gl() if use_gl is None else use_gl
        self._ray_cache: dict[str, FloatArray] = {}

    @property
    def specs(self) -> tuple[CameraSpec, ...]:
        return tuple(self._specs.values())

    def spec(self, name: str) -> CameraSpec:
        if name not in self._specs:
            raise UnknownNameError("camera", name, self._specs)
        return self._specs[name]

    def _probe_gl(self) -> bool:
        if not self._specs:
            return False
        depth = [c for c in self._specs.values() if c.kind == "depth"]
        try:
            self._renderer((depth or list(self._specs.values()))[0])
        except Exception as exc:  # any GL failure means: use the ray-cast fallback
            log.warning("offscreen GL unavailable (%s); using ray-cast depth, no RGB", exc)
            return False
        return True

    def _renderer(self, spec: CameraSpec) -> Any:
        key = (spec.width, spec.height)
        if key not in self._renderers:
            self._renderers[key] = mujoco.Renderer(self._model, spec.height, spec.width)
            _release_gl_context()
        return self._renderers[key]

    def close(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def intrinsics(self, name: str) -> Intrinsics:
        spec = self.spec(name)
        fovy = np.deg2rad(self._model.cam_fovy[self._cam_ids[name]])
        f = 0.5 * spec.height / np.tan(fovy / 2.0)
        return Intrinsics(
            f, (spec.width - 1) / 2.0, (spec.height - 1) / 2.0, spec.width, spec.height
        )

    def T_world_cam(self, data: mujoco.MjData, name: str) -> FloatArray:
        """True camera pose; MuJoCo cameras look along their −z axis with +y up."""
        cid = self._cam_ids[self.spec(name).name]
        return make_transform(data.cam_xmat[cid].reshape(3, 3).copy(), data.cam_xpos[cid].copy())

    def render_rgb(self, data: mujoco.MjData, name: str) -> NDArray[np.uint8]:
        """H×W×3 image; without GL a flat grey frame stands in (and says so in the log once)."""
        spec = self.spec(name)
        if not self.use_gl:
            return np.full((spec.height, spec.width, 3), 96, dtype=np.uint8)
        r = self._renderer(spec)
        r.disable_depth_rendering()
        r.update_scene(data, camera=self._cam_ids[name])
        try:
            return np.asarray(r.render(), dtype=np.uint8)
        finally:
            _release_gl_context()

    def render_depth(self, data: mujoco.MjData, name: str) -> NDArray[np.float32]:
        """H×W z-depth [m], NaN where nothing is within range."""
        spec = self.spec(name)
        if self.use_gl:
            r = self._renderer(spec)
            r.enable_depth_rendering()
            r.update_scene(data, camera=self._cam_ids[name])
            try:
                depth = np.asarray(r.render(), dtype=np.float32).copy()
            finally:
                r.disable_depth_rendering()
                _release_gl_context()
        else:
            depth = self._raycast_depth(data, name)
        depth[~(depth < MAX_DEPTH_M)] = np.nan
        depth[depth <= 0] = np.nan
        return depth

    def _raycast_depth(self, data: mujoco.MjData, name: str) -> NDArray[np.float32]:
        # Rays with camera-frame z = -1 make mj_multiRay's distance equal to z-depth.
        K = self.intrinsics(name)
        if name not in self._ray_cache:
            u, v = np.meshgrid(np.arange(K.width), np.arange(K.height))
            rays_cam = np.stack(
                [(u - K.cx) / K.f_px, -(v - K.cy) / K.f_px, -np.ones_like(u, dtype=float)],
                axis=-1,
            ).reshape(-1, 3)
            self._ray_cache[name] = rays_cam
        T = self.T_world_cam(data, name)
        vec = (self._ray_cache[name] @ T[:3, :3].T).ravel()
        n = K.width * K.height
        dist = np.zeros(n)
        geomid = np.zeros(n, dtype=np.int32)
        mujoco.mj_multiRay(
            self._model,
            data,
            T[:3, 3].copy(),
            vec,
            VISIBLE_GROUPS,
            True,
            int(self._model.cam_bodyid[self._cam_ids[name]]),  # not the head it sits in
            geomid,
            dist,
            None,
            n,
            MAX_DEPTH_M * 2,
        )
        dist[geomid < 0] = np.nan
        return dist.reshape(K.height, K.width).astype(np.float32)


def _release_gl_context() -> None:
    """Un-bind the EGL context from this thread so the next render may come from another one.

    An EGL context can be current in one thread at a time; MuJoCo's renderer makes it current
    on each render but never releases it, so a render from a second thread (an HTTP request
    while the simulation thread rendered before) failed with EGL_BAD_ACCESS.
    """
    if os.environ.get("MUJOCO_GL") != "egl":
        return
    from mujoco import egl

    if egl.EGL_DISPLAY is not None:
        egl.EGL.eglMakeCurrent(
            egl.EGL_DISPLAY, egl.EGL.EGL_NO_SURFACE, egl.EGL.EGL_NO_SURFACE, egl.EGL.EGL_NO_CONTEXT
        )


def apply_depth_noise(
    depth: NDArray[np.float32], realism: Realism, rng: np.random.Generator
) -> NDArray[np.float32]:
    """Gaussian range noise, random dropout, and extra dropout on depth discontinuities."""
    out = depth.copy()
    if realism.depth_noise_sigma_m > 0:
        out += rng.normal(0.0, realism.depth_noise_sigma_m, out.shape).astype(np.float32)
    if realism.depth_edge_dropout > 0:
        # Time-of-flight pixels straddling a depth jump mix two returns: drop many of them.
        pad = np.pad(depth, 1, mode="edge")
        jump = np.zeros(depth.shape, dtype=bool)
        for dy, dx in ((0, 1), (2, 1), (1, 0), (1, 2)):
            nb = pad[dy : dy + depth.shape[0], dx : dx + depth.shape[1]]
            with np.errstate(invalid="ignore"):
                jump |= ~(np.abs(nb - depth) < realism.depth_edge_jump_m)
        jump &= np.isfinite(depth)
        out[jump & (rng.random(out.shape) < realism.depth_edge_dropout)] = np.nan
    if realism.depth_dropout > 0:
        out[rng.random(out.shape) < realism.depth_dropout] = np.nan
    return out


def depth_to_points(
    depth: NDArray[np.float32], K: Intrinsics, T_world_cam: FloatArray
) -> FloatArray:
    """N×3 world points of every finite depth pixel, through the given camera pose."""
    v, u = np.nonzero(np.isfinite(depth))
    z = depth[v, u].astype(float)
    pts_cam = np.stack([(u - K.cx) / K.f_px * z, -(v - K.cy) / K.f_px * z, -z], axis=1)
    return pts_cam @ T_world_cam[:3, :3].T + T_world_cam[:3, 3]


@dataclass(frozen=True)
class ImageSample:
    """One camera frame: RGB (H×W×3 uint8) or z-depth [m] (H×W float32, NaN: no return)."""

    t_s: float
    camera: str
    kind: str
    image: NDArray[Any]


class CameraSensor:
    """A camera as a `Sensor`: frames at `rate_hz` of simulated time, depth with the realism
    preset's noise. (Perception grabs frames on demand through `World.depth_image`; the rate
    matters to streaming consumers such as a recorder.)"""

    def __init__(self, rig: CameraRig, spec: CameraSpec, rate_hz: float, delay_s: float = 0.0):
        self.name = spec.name
        self.rate_hz, self.delay_s = rate_hz, delay_s
        self._rig, self._spec = rig, spec

    def read(self, ctx: Any) -> ImageSample:
        if self._spec.kind == "depth":
            depth = self._rig.render_depth(ctx.data, self.name)
            img: NDArray[Any] = apply_depth_noise(depth, ctx.realism, ctx.rng)
        else:
            img = self._rig.render_rgb(ctx.data, self.name)
        return ImageSample(float(ctx.data.time), self.name, self._spec.kind, img)
