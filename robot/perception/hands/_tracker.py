"""Stereo RAPiD hand tracking (paper II-C): seeds → re-projection iterations → best by classifier.

Per frame: build the edge model at the FK prediction, keep the control points the ray caster
says both cameras see, then from each seed pose iterate: project, search each normal for the
strongest gradient peaks, keep left/right-consistent edges, take a robust pose step (each
pair's mean and left−right offsets weighted by their own scales, each edge judged as a
whole) together with the depth camera's pixels on the hand (point-to-surface rows, their own
robust scale: _depth.py), which pin down the depth stereo edges see poorly. The seed at the
FK prediction runs first; the other seeds only when the classifier is not confident of it.
Seeds that meet merge, and stop once their step is negligible. The convergence classifier
scores each seed's final statistics; the best seed's pose is refined with the edge model,
visibility and depth points rebuilt there, and reported only when the classifier calls the
refined run converged.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray, invert_transform, make_transform
from ..._world import World
from ._classifier import FEATURES, ConvergenceClassifier, load_classifier
from ._depth import DepthPoints, hand_pixels, hand_sdf, pixel_rays
from ._edges import EdgeModel, edge_model
from ._errors import HandTrackingError
from ._frame import StereoFrame, tool_site
from ._image import (
    F_MJ_OPT,
    Gradients,
    edge_normals,
    image_gradients,
    in_image,
    project,
    search_normals,
)
from ._model import HandGeometry, hand_geometry, hand_geoms
from ._pose import apply_steps, irls_steps, pose_rows, translation_std_m
from ._stereo import consistent_pairs

TRACKED, NOT_VISIBLE, NOT_CONVERGED = "tracked", "not_visible", "not_converged"


@dataclass(frozen=True)
class TrackerConfig:
    """Tuning of the tracker; the defaults are what bench/hand_tracking.py measures."""

    step_m: float = 0.004  # control point spacing along edges
    radii_px: tuple[int, ...] = (8, 6, 5, 4, 3, 3)  # search range per iteration (also the count)
    # Seeds that reach one another's pose this closely are merged (they would find the same
    # edges from then on): most seeds land in the same basin, and each costs an iteration.
    merge_m: float = 5e-4
    merge_rad: float = np.deg2rad(0.2)
    # Iterations with a search radius above the last one use every n-th control point: they
    # only bring the pose into the last radius, and cost most (all seeds are still apart).
    coarse_stride: int = 3
    seed_offsets_m: tuple[tuple[float, float, float], ...] = (
        (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.012),
        (0.0, 0.0, -0.012),
        (0.008, 0.0, 0.0),
        (-0.008, 0.0, 0.0),
        (0.0, 0.008, 0.0),
        (0.0, -0.008, 0.0),
    )  # around the FK prediction, left optical frame (z = depth, the weak direction)
    prior_m: float = 0.012  # std of a control point's 3-D error, for the consistency test
    sigma_px: float = 0.6  # edge localisation noise, for the consistency test
    min_strength: float = 2.0  # weakest gradient peak accepted [grey levels / px]
    stereo_consistency: bool = True  # False: use each image's strongest edge (ablation)
    min_points: int = 60  # fewer visible control points in both images → not_visible
    min_visible_frac: float = 0.15  # ... or fewer than this share of those in both images
    occlusion_margin_m: float = 0.012  # points this close to an arm outline are not used
    visibility_tol_m: float = 0.004  # a ray stopping this much short of a point occludes it
    # Visibility rays aim this far outside the geom (EdgeModel.outward): an outline point of a
    # round geom is a tangent point for the cameras' midpoint, so the ray from either camera,
    # 6 cm aside, would cut 5-6 mm of the palm or F/T cylinder on its way to it.
    visibility_push_m: float = 0.001
    margin_px: float = 4.0
    # Robust scale floors [px] of a consistent pair's mean and half-difference offsets. The
    # two cameras, 12 cm apart, see nearly the same view, so what the edge model gets wrong
    # (shading at a curved outline, facets, the blur of a neighbour) shifts an edge alike in
    # both images: left/right offsets correlate 0.6–0.9 at the true pose. Their difference
    # (disparity: depth) is several times more precise than their mean, and weighting each by
    # its own scale keeps that common-mode error out of the depth, which at 1 m and a 12 cm
    # baseline moves 29 mm per pixel of disparity.
    floor_px: tuple[float, float] = (0.2, 0.05)
    edge_robust: bool = True  # False: every control point is an independent measurement
    max_step_m: float = 0.015
    max_step_rad: float = np.deg2rad(5.0)
    frame: str | None = None  # the tracked frame; None: the robot's tool site
    # Re-projection iterations after the edge model and visibility are rebuilt at the best
    # seed's pose (the first pass decides them at the FK prediction, 1 cm off: points that
    # are hidden or beside another outline at the true pose get used, and biased the fit).
    refine_radii_px: tuple[int, ...] = (3, 3, 3)
    # The seed at the FK prediction runs first, and the others only when the classifier is
    # less sure than this that it converged: most frames need one seed, and a run this
    # confident was never a diverged one in training (see tools/train_hand_tracker.py).
    confident_p: float = 0.9
    # A seed stops iterating at the final search range once its step is below both of these.
    stop_m: float = 1e-4
    stop_rad: float = np.deg2rad(0.05)
    # Depth fusion (see _depth.py): the frame's depth pixels on the hand enter the pose step
    # as a third kind of row, with its own robust scale floored at `depth_floor_m` (what the
    # primitives' facets and mixed pixels leave even without sensor noise). Pixels within
    # `depth_erode_px` of the hand's outline at the model pose are not used (the pose is up
    # to a centimetre off there), nor are points farther than `depth_gate_m` from the surface.
    use_depth: bool = True
    depth_floor_m: float = 0.001
    depth_erode_px: int = 2
    depth_gate_m: float = 0.02
    min_depth_points: int = 20  # fewer hand pixels: edges alone


@dataclass(frozen=True)
class SeedRun:
    """One seed's tracking run: final pose (left optical frame), statistics, iterations."""

    T_opt_hand: FloatArray
    features: FloatArray  # in _classifier.FEATURES order
    iterations: int
    n_consistent: int


@dataclass(frozen=True)
class EdgeMatches:
    """One search pass over M = S×N control points (S poses): where each projected, its
    image normals, the offsets [px] of the edges used and whether each image's edge is used."""

    X_left: FloatArray  # M×3, left optical frame
    uv_left: FloatArray  # M×2 pixels
    uv_right: FloatArray
    n_left: FloatArray  # M×2 unit image normals
    n_right: FloatArray
    a_left: FloatArray  # M×3 px per metre of point motion (left optical frame)
    a_right: FloatArray
    off_left: FloatArray  # M offsets along the normal (NaN: none)
    off_right: FloatArray
    ok_left: NDArray[np.bool_]  # M: this image's edge enters the pose update
    ok_right: NDArray[np.bool_]
    strength_left: FloatArray  # M |gradient| of each image's strongest peak
    strength_right: FloatArray


@dataclass(frozen=True)
class HandTrack:
    """The tracker's answer for one frame.

    `status` is ``tracked`` (poses set), ``not_visible`` (a camera does not see enough of the
    hand at the FK prediction) or ``not_converged`` (no seed converged); only ``tracked``
    carries poses, so a wrong pose is never reported. Camera-frame poses are in the MuJoCo
    frame of `camera` (the left stereo camera, −z forward), world poses through its believed
    extrinsics. `T_fk_to_seen` = T_world_hand_fk⁻¹ · T_world_hand: the hand frame the cameras
    see, expressed in the frame forward kinematics predicts (tasks aim with it).
    """

    status: str
    camera: str
    T_world_hand_fk: FloatArray
    T_cam_hand_fk: FloatArray
    T_cam_hand: FloatArray | None = None
    T_world_hand: FloatArray | None = None
    T_fk_to_seen: FloatArray | None = None
    probability: float = 0.0
    n_points: int = 0  # control points visible in both cameras
    n_consistent: int = 0  # of those, edges found consistently in the best seed's last pass
    iterations: int = 0
    seeds: int = 0
    compute_s: float = 0.0  # tracking wall time, rendering excluded
    detail: str = ""
    features: FloatArray | None = None
    model: EdgeModel | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return self.status == TRACKED


@dataclass
class _Prepared:
    """Per-frame state shared by every seed."""

    model: EdgeModel
    grads: tuple[Gradients, Gradients]
    T_opt_hand_fk: FloatArray  # the pose the model was built at (the FK prediction at first)
    T_rl: FloatArray  # right optical ← left optical
    geometry: HandGeometry | None = None  # the hand's primitives (for depth rows)
    depth: DepthPoints | None = None  # depth pixels on the hand (None: edges alone)


class HandTracker:
    """Tracks the hand of one World's robot (keeps a private MjData for visibility rays)."""

    def __init__(
        self,
        world: World,
        config: TrackerConfig | None = None,
        classifier: ConvergenceClassifier | None = None,
    ) -> None:
        self.config = config or TrackerConfig()
        # The latest frame tracked and its answer (latest wins), for the console's overlay.
        self.last: tuple[HandTrack, StereoFrame] | None = None
        self._classifier = classifier  # loaded on first use: training runs without one
        self._model = world.mj_model
        self.frame = tool_site(world) if self.config.frame is None else self.config.frame
        self._qadr = world.robot_qpos_addresses
        self._data = mujoco.MjData(self._model)
        self._geoms = hand_geoms(self._model, self.frame)
        self._slices = int(self._model.vis.quality.numslices)  # how round geoms are drawn
        self._prim_of_geom = {int(g): i for i, g in enumerate(self._geoms)}
        # Scene objects are not part of the robot's belief about itself: park every free body
        # far below the floor so visibility rays meet only the robot (and fixed furniture).
        for j in range(self._model.njnt):
            if self._model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                a = self._model.jnt_qposadr[j]
                self._data.qpos[a : a + 3] = (0.0, 0.0, -100.0)

    @property
    def classifier(self) -> ConvergenceClassifier:
        if self._classifier is None:
            self._classifier = load_classifier()
        return self._classifier

    def serves(self, world: World) -> bool:
        return world.mj_model is self._model

    # -- per frame ------------------------------------------------------------------------
    def _geometry(self, q_rad: FloatArray) -> HandGeometry:
        self._data.qpos[self._qadr] = q_rad
        mujoco.mj_kinematics(self._model, self._data)
        return hand_geometry(self._model, self._data, self.frame, self._geoms)

    def _visible(
        self, frame: StereoFrame, model: EdgeModel, cam: str
    ) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """Control points (at the FK prediction) in `cam`'s image, and those of them it sees
        clear of occluders by a margin.

        A ray to the point itself must reach it (anything may occlude: another hand geom, the
        arm). Rays to the point shifted by ±`occlusion_margin_m` across the view must not meet
        anything but the hand first: a point that close to an arm outline would have that
        outline's strong edge within its search range.
        """
        cfg = self.config
        T_wh = frame.T_world_hand_fk
        P_w = model.points_m @ T_wh[:3, :3].T + T_wh[:3, 3]
        T_wc = frame.T_world_cam[cam]
        X_opt = (P_w - T_wc[:3, 3]) @ T_wc[:3, :3] @ F_MJ_OPT[:3, :3]
        uv, _, front = project(frame.intrinsics[cam], X_opt)
        in_view = front & in_image(frame.intrinsics[cam], uv, cfg.margin_px)
        ok = in_view.copy()
        idx = np.nonzero(ok)[0]
        if len(idx) == 0:
            return in_view, ok
        e = cfg.occlusion_margin_m
        shifts = [s * e * T_wc[:3, k] for k in (0, 1) for s in (-1.0, 1.0)]
        push_w = cfg.visibility_push_m * model.outward[idx] @ T_wh[:3, :3].T
        # The cameras moved with a model pose (see `prepare`) may sit inside their own head.
        head = self._camera_body(cam)
        geomid, short = self._cast(T_wc[:3, 3], P_w[idx] + push_w, head)
        clear = ~short
        # Only points the camera sees at all need the (four times dearer) margin rays.
        keep = np.nonzero(clear)[0]
        if len(keep):
            m = len(keep)
            geomid, short = self._cast(
                T_wc[:3, 3], np.concatenate([P_w[idx[keep]] + d for d in shifts]), head
            )
            foreign = (short & ~np.isin(geomid, self._geoms)).reshape(len(shifts), m)
            clear[keep] = ~foreign.any(axis=0)
        ok[idx] = clear
        return in_view, ok

    def _camera_body(self, cam: str) -> int:
        cam_id = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_CAMERA, cam)
        return int(self._model.cam_bodyid[cam_id]) if cam_id >= 0 else -1

    def _cast(
        self, origin_m: FloatArray, targets_m: FloatArray, exclude_body: int = -1
    ) -> tuple[NDArray[np.int32], NDArray[np.bool_]]:
        """First geom hit by each ray origin → target, and whether it stops short of the target
        by more than the visibility tolerance."""
        rays = targets_m - origin_m
        n = len(rays)
        geomid = np.full(n, -1, dtype=np.int32)
        dist = np.zeros(n)
        mujoco.mj_multiRay(
            self._model, self._data, origin_m.copy(), rays.ravel(),
            np.array([1, 1, 1, 0, 0, 0], dtype=np.uint8), 1, exclude_body,
            geomid, dist, None, n, 1e9,
        )  # fmt: skip
        length = np.linalg.norm(rays, axis=1)
        # Unnormalised rays: dist is the fraction of the way to the target.
        short = (geomid >= 0) & (dist * length < length - self.config.visibility_tol_m)
        return geomid, short

    def prepare(
        self,
        frame: StereoFrame,
        T_opt_hand: FloatArray | None = None,
        grads: tuple[Gradients, Gradients] | None = None,
    ) -> _Prepared | str:
        """The per-frame edge model and gradients, or the reason the hand is not visible.

        The model and visibility are those of the hand at `T_opt_hand` (left optical frame;
        default: the FK prediction). The private MjData holds the arm at its believed joints,
        so a pose other than the prediction is modelled by moving both cameras rigidly
        instead: the hand then sits where that pose puts it relative to them. `grads` are
        the images' gradients where already computed.
        """
        if T_opt_hand is not None:
            left = frame.cameras[0]
            T_world_hand = frame.T_world_cam[left] @ F_MJ_OPT @ T_opt_hand
            move = frame.T_world_hand_fk @ invert_transform(T_world_hand)
            depth = frame.depth
            if depth is not None:
                depth = replace(depth, T_world_cam=move @ depth.T_world_cam)
            frame = replace(
                frame,
                T_world_cam={c: move @ T for c, T in frame.T_world_cam.items()},
                depth=depth,
            )
        left, right = frame.cameras
        geometry = self._geometry(frame.q_rad)
        T_hw = invert_transform(frame.T_world_hand_fk)
        eye_w = 0.5 * (frame.T_world_cam[left][:3, 3] + frame.T_world_cam[right][:3, 3])
        model = edge_model(
            geometry, T_hw[:3, :3] @ eye_w + T_hw[:3, 3], self.config.step_m, self._slices
        )
        view_l, vis_l = self._visible(frame, model, left)
        view_r, vis_r = self._visible(frame, model, right)
        both = vis_l & vis_r
        n_view = int(np.count_nonzero(view_l & view_r))
        need = max(self.config.min_points, int(self.config.min_visible_frac * n_view))
        if np.count_nonzero(both) < need:
            return (
                f"{np.count_nonzero(vis_l)} of {len(model)} hand edge points visible in "
                f"{left}, {np.count_nonzero(vis_r)} in {right}, {np.count_nonzero(both)} in "
                f"both ({n_view} in both images before occlusion); {need} needed"
            )
        T_opt_model = F_MJ_OPT @ invert_transform(frame.T_world_cam[left]) @ frame.T_world_hand_fk
        return _Prepared(
            model.subset(both),
            grads or (image_gradients(frame.images[left]), image_gradients(frame.images[right])),
            T_opt_model,
            invert_transform(frame.T_left_right_opt),
            geometry,
            self._depth_points(frame, model),
        )

    def _depth_points(self, frame: StereoFrame, model: EdgeModel) -> DepthPoints | None:
        """The depth pixels whose rays, cast at the model pose, hit the hand well inside its
        outline, as points in the left optical frame; None without depth or with too few."""
        cfg, view = self.config, frame.depth
        if not cfg.use_depth or view is None:
            return None
        K, T_wc = view.intrinsics, view.T_world_cam
        T_wh = frame.T_world_hand_fk
        # The hand's image in the depth camera, bounded by its edge points (plus the erosion).
        X = (model.points_m @ T_wh[:3, :3].T + T_wh[:3, 3] - T_wc[:3, 3]) @ T_wc[:3, :3]
        X = X[X[:, 2] < -0.05]
        if len(X) == 0:
            return None
        u = K.cx + K.f_px * X[:, 0] / -X[:, 2]
        v = K.cy - K.f_px * X[:, 1] / -X[:, 2]
        m = cfg.depth_erode_px + 1
        u0, u1 = max(int(np.floor(u.min())) - m, 0), min(int(np.ceil(u.max())) + m, K.width - 1)
        v0, v1 = max(int(np.floor(v.min())) - m, 0), min(int(np.ceil(v.max())) + m, K.height - 1)
        if u1 < u0 or v1 < v0:
            return None
        vv, uu = np.mgrid[v0 : v1 + 1, u0 : u1 + 1]
        rays_c = pixel_rays(K, uu.ravel(), vv.ravel())
        head = self._camera_body(view.camera)  # as in `_visible`
        geomid, _ = self._cast(T_wc[:3, 3], T_wc[:3, 3] + rays_c @ T_wc[:3, :3].T, head)
        hit = np.isin(geomid, self._geoms).reshape(uu.shape)
        z = view.depth_m[v0 : v1 + 1, u0 : u1 + 1]
        sel = (hand_pixels(hit, cfg.depth_erode_px) & np.isfinite(z)).ravel()
        if np.count_nonzero(sel) < cfg.min_depth_points:
            return None
        p_c = rays_c[sel] * z.ravel()[sel, None].astype(float)  # rays have z = −1: z-depth
        T_lc = F_MJ_OPT @ invert_transform(frame.T_world_cam[frame.cameras[0]]) @ T_wc
        X_left = p_c @ T_lc[:3, :3].T + T_lc[:3, 3]
        prim = np.array([self._prim_of_geom[int(g)] for g in geomid[sel]], dtype=int)
        return DepthPoints(X_left, prim)

    def _measure(
        self, frame: StereoFrame, prep: _Prepared, R: FloatArray, t: FloatArray, radius: int
    ) -> EdgeMatches:
        """Project the control points at S poses (R S×3×3, t S×3) and find their edges."""
        cfg = self.config
        Kl, Kr = (frame.intrinsics[c] for c in frame.cameras)
        X_h, T_h = prep.model.points_m, prep.model.tangents
        R_rl, t_rl = prep.T_rl[:3, :3], prep.T_rl[:3, 3]
        X_l = ((R @ X_h.T).transpose(0, 2, 1) + t[:, None, :]).reshape(-1, 3)
        Tg_l = (R @ T_h.T).transpose(0, 2, 1).reshape(-1, 3)
        X_r = X_l @ R_rl.T + t_rl
        uv_l, J_l, f_l = project(Kl, X_l)
        uv_r, J_r, f_r = project(Kr, X_r)
        n_l = edge_normals(J_l, Tg_l)
        n_r = edge_normals(J_r, Tg_l @ R_rl.T)
        a_l = n_l[:, 0:1] * J_l[:, 0] + n_l[:, 1:2] * J_l[:, 1]
        a_r = (n_r[:, 0:1] * J_r[:, 0] + n_r[:, 1:2] * J_r[:, 1]) @ R_rl  # in the left frame
        valid = f_l & f_r & in_image(Kl, uv_l, 2.0) & in_image(Kr, uv_r, 2.0)
        off_l, str_l = search_normals(prep.grads[0], uv_l, n_l, radius, 2, cfg.min_strength)
        off_r, str_r = search_normals(prep.grads[1], uv_r, n_r, radius, 2, cfg.min_strength)
        if cfg.stereo_consistency:
            d_l, d_r, _, ok = consistent_pairs(
                a_l, a_r, off_l, str_l, off_r, str_r, cfg.prior_m, cfg.sigma_px
            )
            ok_l = ok_r = ok & valid
        else:
            d_l, d_r = off_l[:, 0], off_r[:, 0]
            ok_l, ok_r = valid & np.isfinite(d_l), valid & np.isfinite(d_r)
        return EdgeMatches(
            X_l, uv_l, uv_r, n_l, n_r, a_l, a_r, d_l, d_r, ok_l, ok_r,
            np.abs(str_l[:, 0]), np.abs(str_r[:, 0]),
        )  # fmt: skip

    def edge_matches(
        self, frame: StereoFrame, T_cam_hand: FloatArray, radius_px: int
    ) -> EdgeMatches:
        """The edges found around the control points projected at one pose (MuJoCo camera
        frame of the left camera): what one tracking iteration would use. For inspection."""
        prep = self.prepare(frame)
        if isinstance(prep, str):
            raise HandTrackingError("bad_input", f"the hand is not visible: {prep}")
        T = F_MJ_OPT @ np.asarray(T_cam_hand, dtype=float)
        return self._measure(frame, prep, T[None, :3, :3], T[None, :3, 3], radius_px)

    def run_seeds(
        self,
        frame: StereoFrame,
        prep: _Prepared,
        seeds: list[FloatArray],
        radii_px: tuple[int, ...] | None = None,
        T_opt_hand_fk: FloatArray | None = None,
    ) -> list[SeedRun]:
        """Re-projection iterations from every seed pose (left optical frame), in lockstep.

        All seeds advance together as one batch of S×N control points, so a seed costs a
        fraction of an iteration's fixed overhead; each seed keeps its own robust solve.
        `radii_px` overrides the search schedule; `T_opt_hand_fk` the FK prediction that the
        moved/turned features are measured from (default: the pose `prep` was built at).
        """
        cfg = self.config
        radii = cfg.radii_px if radii_px is None else radii_px
        S, N = len(seeds), len(prep.model)
        R = np.array([T[:3, :3] for T in seeds])
        t = np.array([T[:3, 3] for T in seeds])
        T0 = prep.T_opt_hand_fk if T_opt_hand_fk is None else T_opt_hand_fk
        stats = np.zeros((S, len(FEATURES)))
        n_ok = np.zeros(S, dtype=int)
        twin = np.arange(S)  # a seed that joined another's pose follows that one from then on
        iters = np.zeros(S, dtype=int)
        act = np.arange(S)
        coarse = replace(prep, model=prep.model.subset(np.arange(N) % cfg.coarse_stride == 0))
        full = prep
        for i, radius in enumerate(radii):
            prep = coarse if radius > radii[-1] else full
            A, N = len(act), len(prep.model)
            m = self._measure(frame, prep, R[act], t[act], radius)
            t_pt = np.repeat(t[act], N, axis=0)
            rows_l = pose_rows(m.a_left, m.X_left, t_pt).reshape(A, N, 6)
            rows_r = pose_rows(m.a_right, m.X_left, t_pt).reshape(A, N, 6)
            d_l, d_r = m.off_left.reshape(A, N), m.off_right.reshape(A, N)
            ok_l, ok_r = m.ok_left.reshape(A, N), m.ok_right.reshape(A, N)
            strength = np.concatenate(
                [m.strength_left.reshape(A, N), m.strength_right.reshape(A, N)], axis=1
            )
            if cfg.stereo_consistency:
                # A consistent pair's offsets, as their mean (where the edge is) and their
                # difference (how far it is): see TrackerConfig.floor_px.
                k = np.sqrt(0.5)
                rows = np.concatenate([k * (rows_l + rows_r), k * (rows_l - rows_r)], axis=1)
                d = np.concatenate([k * (d_l + d_r), k * (d_l - d_r)], axis=1)
                mask = np.concatenate([ok_l, ok_l], axis=1)
                groups, floor = np.repeat([0, 1], N), np.asarray(cfg.floor_px)
            else:
                rows = np.concatenate([rows_l, rows_r], axis=1)
                d = np.concatenate([d_l, d_r], axis=1)
                mask = np.concatenate([ok_l, ok_r], axis=1)
                groups, floor = np.zeros(2 * N, dtype=int), np.asarray(cfg.floor_px[:1])
            d = np.where(mask, d, 0.0)
            eid = np.tile(prep.model.edge_id, 2) if cfg.edge_robust else None
            n_edge_rows = rows.shape[1]
            if prep.depth is not None and prep.geometry is not None:
                rows_d, d_d, mask_d = self._depth_rows(prep, R[act], t[act])
                rows = np.concatenate([rows, rows_d], axis=1)
                d = np.concatenate([d, d_d], axis=1)
                mask = np.concatenate([mask, mask_d], axis=1)
                groups = np.concatenate([groups, np.full(len(prep.depth), groups.max() + 1)])
                floor = np.append(floor, cfg.depth_floor_m)
                if eid is not None:
                    eid = np.concatenate([eid, eid.max() + 1 + prep.depth.prim])
            delta, w, scale, H = irls_steps(rows, d, mask, groups, floor, edges=eid)
            depth_stats = np.full((A, 2), np.nan)
            if rows.shape[1] > n_edge_rows:
                depth_stats[:, 0] = np.mean(w[:, n_edge_rows:] > 0, axis=1)
                depth_stats[:, 1] = scale[:, -1] * 1e3
                # The classifier's statistics describe the edges (what it was trained on).
                info_d = w[:, n_edge_rows:] / scale[:, -1:] ** 2
                rows_d = rows[:, n_edge_rows:]
                H = H - (rows_d * info_d[..., None]).transpose(0, 2, 1) @ rows_d
                rows, d, mask = rows[:, :n_edge_rows], d[:, :n_edge_rows], mask[:, :n_edge_rows]
                w = w[:, :n_edge_rows]
            r = d - (rows @ delta[..., None])[..., 0]
            residual = np.sqrt(np.sum(w * r**2, axis=1) / np.maximum(w.sum(axis=1), 1e-9))
            R[act], t[act] = apply_steps(R[act], t[act], delta, cfg.max_step_m, cfg.max_step_rad)
            n_ok[act] = (ok_l & ok_r).sum(axis=1)
            used = np.maximum(mask.sum(axis=1), 1)
            m_str = np.where(mask, np.nan_to_num(strength), 0.0).sum(axis=1) / used
            turned = np.arccos(
                np.clip((np.trace(R[act] @ T0[:3, :3].T, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
            )
            stats[act] = np.stack(
                [
                    n_ok[act] / max(N, 1),
                    np.count_nonzero(w > 0, axis=1) / (2.0 * max(N, 1)),
                    residual,
                    scale[:, 0],
                    m_str,
                    np.linalg.norm(delta[:, :3], axis=1) * 1e3,
                    np.linalg.norm(t[act] - T0[:3, 3], axis=1) * 1e3,
                    np.rad2deg(turned),
                    translation_std_m(H) * 1e3,
                    depth_stats[:, 0],
                    depth_stats[:, 1],
                ],
                axis=1,
            )
            iters[act] = i + 1
            if radius <= radii[-1]:
                # At the final search range, a seed whose step has become negligible has
                # converged to where its edges are: further iterations would find them again.
                moved = np.linalg.norm(delta[:, :3], axis=1) >= cfg.stop_m
                moved |= np.linalg.norm(delta[:, 3:], axis=1) >= cfg.stop_rad
                act = act[moved]
                if len(act) == 0:
                    break
            if i + 1 < len(radii):
                act = self._merge(R, t, act, twin)
        # A merged seed ends where the seed it joined ends (follow chains of joins).
        for k in range(S):
            j = k
            while twin[j] != j:
                j = int(twin[j])
            twin[k] = j
        return [
            SeedRun(
                make_transform(R[twin[k]], t[twin[k]]),
                stats[twin[k]].copy(),
                int(iters[twin[k]]),
                int(n_ok[twin[k]]),
            )
            for k in range(S)
        ]

    def _depth_rows(
        self, prep: _Prepared, R: FloatArray, t: FloatArray
    ) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        """Pose rows (A×P×6), signed surface distances [m] (A×P) and use mask of the depth
        points at A poses: moving the hand by (v, ω) moves its surface at a point X by
        n·(v + ω × (X − t)) along the normal n, so the step that zeroes a point's distance
        satisfies that row · step = distance."""
        assert prep.depth is not None and prep.geometry is not None
        X = prep.depth.X_left
        A, P = len(t), len(X)
        p_h = np.einsum("spi,sij->spj", X[None, :, :] - t[:, None, :], R)  # Rᵀ (X − t)
        dist, n_h = hand_sdf(prep.geometry, p_h, prep.depth.prim)
        n_c = np.einsum("sij,spj->spi", R, n_h)
        rows = pose_rows(n_c.reshape(-1, 3), np.tile(X, (A, 1)), np.repeat(t, P, axis=0)).reshape(
            A, P, 6
        )
        mask = np.abs(dist) < self.config.depth_gate_m
        return rows, np.where(mask, dist, 0.0), mask

    def _merge(
        self, R: FloatArray, t: FloatArray, act: NDArray[np.int_], twin: NDArray[np.int_]
    ) -> NDArray[np.int_]:
        """Active seeds after dropping those that reached another active seed's pose (within
        `merge_m` / `merge_rad`): from the same pose the same edges are found, so they would
        follow it step for step. `twin` records whom each dropped seed joined."""
        cfg = self.config
        keep: list[int] = []
        for k in act:
            for j in keep:
                dt = float(np.linalg.norm(t[k] - t[j]))
                c = (float(np.trace(R[k] @ R[j].T)) - 1.0) / 2.0
                if dt < cfg.merge_m and np.arccos(np.clip(c, -1.0, 1.0)) < cfg.merge_rad:
                    twin[k] = j
                    break
            else:
                keep.append(int(k))
        return np.array(keep, dtype=int)

    def seeds(self, prep: _Prepared) -> list[FloatArray]:
        out = []
        for off in self.config.seed_offsets_m:
            T = prep.T_opt_hand_fk.copy()
            T[:3, 3] += np.asarray(off)
            out.append(T)
        return out

    def track(self, frame: StereoFrame) -> HandTrack:
        """Track the hand in one frame (and keep the answer as `last`)."""
        track = self._track(frame)
        self.last = (track, frame)
        return track

    def _track(self, frame: StereoFrame) -> HandTrack:
        t0 = time.perf_counter()
        left = frame.cameras[0]
        base = HandTrack(
            NOT_VISIBLE,
            left,
            frame.T_world_hand_fk,
            invert_transform(frame.T_world_cam[left]) @ frame.T_world_hand_fk,
        )
        prep = self.prepare(frame)
        if isinstance(prep, str):
            return replace(base, compute_s=time.perf_counter() - t0, detail=prep)
        seeds = self.seeds(prep)
        runs = self.run_seeds(frame, prep, seeds[:1])
        prob = self.classifier.probability(np.array([r.features for r in runs]))
        if len(seeds) > 1 and prob[0] < max(self.config.confident_p, self.classifier.accept_p):
            # The FK prediction's own run is not convincing: try the other seeds (in one
            # batch, where they may merge) and take the best of all.
            runs = runs + self.run_seeds(frame, prep, seeds[1:])
            prob = np.concatenate(
                [prob, self.classifier.probability(np.array([r.features for r in runs[1:]]))]
            )
        best = int(np.argmax(prob))
        run, T_fk, refined = runs[best], prep.T_opt_hand_fk, 0
        if self.config.refine_radii_px:
            again = self.prepare(frame, run.T_opt_hand, prep.grads)
            if not isinstance(again, str):
                prep = again
                run = self.run_seeds(
                    frame, prep, [run.T_opt_hand], self.config.refine_radii_px, T_fk
                )[0]
                refined = run.iterations
                prob[best] = self.classifier.probability(run.features[None])[0]
        scored = replace(
            base,
            probability=float(prob[best]),
            n_points=len(prep.model),
            n_consistent=run.n_consistent,
            iterations=int(sum(r.iterations for r in runs)) + refined,
            seeds=len(runs),
            features=run.features,
            model=prep.model,
        )
        accept = self.classifier.accept_p
        if prob[best] < accept:
            return replace(
                scored,
                status=NOT_CONVERGED,
                compute_s=time.perf_counter() - t0,
                detail=f"best of {len(runs)} seeds has p(converged) = {prob[best]:.2f}"
                f" < {accept:.2f}",
            )
        T_cam_hand = F_MJ_OPT @ run.T_opt_hand
        T_world_hand = frame.T_world_cam[left] @ T_cam_hand
        return replace(
            scored,
            status=TRACKED,
            T_cam_hand=T_cam_hand,
            T_world_hand=T_world_hand,
            T_fk_to_seen=invert_transform(frame.T_world_hand_fk) @ T_world_hand,
            compute_s=time.perf_counter() - t0,
        )
