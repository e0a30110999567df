"""Trajectory optimisation: the lattice path into a smooth, continuous, collision-free reference.

Per direction segment (between cusps) the path's points p_0..p_N are optimised by sequential
quadratic programming: minimise the squared second differences (smoothness: curvature and its
change) plus a small pull to the lattice path, subject to the linearised curvature limit along
each point's normal (|n_i . (p_{i+1} - 2 p_i + p_{i-1})| <= kappa_max h^2), a linearised
clearance constraint on every footprint disc (d(c) + grad d . dc >= margin) and a trust region.
The end points and their neighbours are fixed, which fixes the end headings: the segment starts
at the vehicle's pose and ends exactly at the goal (the lattice only got within its tolerance,
so the last segment's end is moved onto the goal and the first QP spreads that correction).

Why our own SQP on DAQP: DAQP is already a dependency (the stack-of-tasks controller), it solves
these dense QPs of a few hundred variables in about a millisecond, and the problem is a handful
of quadratic terms and linear rows: casadi/IPOPT would add a large dependency for no gain, and
OSQP is not installed here (FACTS: 9 ms on the SoT QPs, slower than DAQP).
Then a speed profile (forward-backward passes under the speed, acceleration, lateral
acceleration and steering-rate limits, stopping at every cusp) times it: a `Reference`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._spatial import FloatArray
from ._errors import NavigationError
from ._grid import Footprint, OccupancyGrid
from ._lattice import LatticePath
from ._vehicle import FORKLIFT, ForkliftParams, check_pose, wrap_angle


@dataclass(frozen=True)
class SmoothingConfig:
    step_m: float = 0.1  # point spacing along the path
    w_smooth: float = 1.0
    w_anchor: float = 0.02
    clearance_m: float = 0.03
    trust_m: float = 0.15
    iterations: int = 4
    lateral_accel_max_m_s2: float = 0.5


@dataclass(frozen=True)
class Reference:
    """A timed reference: t [s], pose (x, y, yaw), signed speed v [m/s], curvature [1/m] and
    steering angle [rad] per sample (the vehicle's reference point, see _vehicle)."""

    t_s: FloatArray
    poses: FloatArray
    speed_m_s: FloatArray
    curvature_1_m: FloatArray
    steer_rad: FloatArray

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1])

    def sample(self, t_s: FloatArray | float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(poses (…,3), speed (…), steer (…)) at times t (clamped to the reference)."""
        t = np.clip(np.asarray(t_s, dtype=float), self.t_s[0], self.t_s[-1])
        x = np.interp(t, self.t_s, self.poses[:, 0])
        y = np.interp(t, self.t_s, self.poses[:, 1])
        yaw = np.interp(t, self.t_s, np.unwrap(self.poses[:, 2]))
        v = np.interp(t, self.t_s, self.speed_m_s)
        st = np.interp(t, self.t_s, self.steer_rad)
        return np.stack([x, y, yaw], axis=-1), v, st

    def nearest_index(self, xy: FloatArray) -> int:
        return int(np.argmin(np.hypot(self.poses[:, 0] - xy[0], self.poses[:, 1] - xy[1])))


def _resample(points: FloatArray, step: float) -> FloatArray:
    seg = np.hypot(*np.diff(points, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(math.ceil(s[-1] / step), 3)
    si = np.linspace(0.0, s[-1], n + 1)
    return np.stack([np.interp(si, s, points[:, 0]), np.interp(si, s, points[:, 1])], axis=1)


def split_segments(path: LatticePath) -> list[tuple[FloatArray, float]]:
    """The path's direction segments: (poses, direction), cusp poses shared by neighbours."""
    segs: list[tuple[FloatArray, float]] = []
    d = path.directions
    start = 0
    for i in range(1, len(d) + 1):
        if i == len(d) or d[i] != d[start]:
            segs.append((path.poses[start : i + 1], float(d[start])))
            start = i
    return segs


def _headings(p: FloatArray, direction: float) -> FloatArray:
    t = np.gradient(p, axis=0)
    yaw = np.arctan2(t[:, 1], t[:, 0])
    return yaw if direction > 0 else wrap_angle(yaw + math.pi)  # type: ignore[return-value]


def smooth_segment(
    p0: FloatArray,
    start: FloatArray,
    end: FloatArray,
    direction: float,
    grid: OccupancyGrid,
    footprint: Footprint,
    params: ForkliftParams = FORKLIFT,
    config: SmoothingConfig = SmoothingConfig(),
) -> FloatArray:
    """Optimised points (N+1)×2 of one segment from pose `start` to pose `end`."""
    import daqp

    pts = _resample(p0, config.step_m)
    n = len(pts) - 1
    h = float(np.mean(np.hypot(*np.diff(pts, axis=0).T)))
    # Fixed ends: p0, p1 along the start heading and p_{n-1}, p_n along the end heading.
    mdir = direction
    pts[0], pts[-1] = start[:2], end[:2]
    if n < 4:
        return np.linspace(start[:2], end[:2], 4)
    pts[1] = start[:2] + mdir * h * np.array([math.cos(start[2]), math.sin(start[2])])
    pts[-2] = end[:2] - mdir * h * np.array([math.cos(end[2]), math.sin(end[2])])
    anchor = pts.copy()
    free = np.arange(2, n - 1)  # the optimised points
    m = len(free)
    if m == 0:
        return pts
    kmax = params.curvature_max_1_m * 0.95
    x = pts.copy()
    # Second-difference operator on all points, split into free and fixed columns.
    D = np.zeros((n - 1, n + 1))
    for i in range(1, n):
        D[i - 1, i - 1 : i + 2] = (1.0, -2.0, 1.0)
    Df, Dx = D[:, free], np.delete(D, free, axis=1)
    fixed = np.delete(np.arange(n + 1), free)
    for _ in range(config.iterations):
        # Variables: dx (m), dy (m) of the free points, stacked [dx..., dy...].
        cx, cy = x[fixed, 0], x[fixed, 1]
        Hs = Df.T @ Df
        H = np.zeros((2 * m, 2 * m))
        H[:m, :m] = H[m:, m:] = config.w_smooth * Hs + config.w_anchor * np.eye(m)
        xf = x[free]
        rx = Df @ xf[:, 0] + Dx @ cx
        ry = Df @ xf[:, 1] + Dx @ cy
        f = np.concatenate(
            [
                config.w_smooth * Df.T @ rx + config.w_anchor * (xf[:, 0] - anchor[free, 0]),
                config.w_smooth * Df.T @ ry + config.w_anchor * (xf[:, 1] - anchor[free, 1]),
            ]
        )
        rows, lo, hi = [], [], []
        # Curvature along each interior point's normal (interior points 1..n-1: D's rows).
        tang = np.gradient(x, axis=0)
        tang /= np.maximum(np.linalg.norm(tang, axis=1, keepdims=True), 1e-9)
        nrm = np.stack([-tang[:, 1], tang[:, 0]], axis=1)
        for r in range(n - 1):
            i = r + 1
            a = np.zeros(2 * m)
            a[:m] = nrm[i, 0] * Df[r]
            a[m:] = nrm[i, 1] * Df[r]
            cur = nrm[i, 0] * rx[r] + nrm[i, 1] * ry[r]
            if not np.any(a):
                continue
            rows.append(a)
            lo.append(-kmax * h * h - cur)
            hi.append(kmax * h * h - cur)
        # Clearance of every footprint disc at every free point, linearised in (dx, dy, dyaw)
        # with dyaw dropped: the footprint is checked again on the result.
        yaw = _headings(x, direction)
        discs = footprint.world_discs(np.column_stack([x[free], yaw[free]]))  # (m, k, 2)
        dist, grad = grid.distance_and_gradient(discs)
        gap = dist - footprint.radii_m
        for k in range(footprint.radii_m.size):
            near = gap[:, k] < 0.5
            for j in np.nonzero(near)[0]:
                a = np.zeros(2 * m)
                a[j], a[m + j] = grad[j, k, 0], grad[j, k, 1]
                rows.append(a)
                # Where the (conservative) disc is already inside the margin, only forbid
                # getting closer: the constraint stays feasible at no change.
                lo.append(min(config.clearance_m - gap[j, k], 0.0))
                hi.append(1e3)
        A = np.array(rows) if rows else np.zeros((0, 2 * m))
        bu = np.concatenate([np.full(2 * m, config.trust_m), np.array(hi)])
        bl = np.concatenate([np.full(2 * m, -config.trust_m), np.array(lo)])
        sense = np.zeros(len(bu), dtype=np.int32)
        sol, _, flag, _ = daqp.solve(H, f, A, bu, bl, sense)
        if flag not in (1, 2):
            break  # keep the last feasible iterate (the lattice path itself at worst)
        dxy = np.asarray(sol)
        x[free, 0] += dxy[:m]
        x[free, 1] += dxy[m:]
        if np.max(np.abs(dxy)) < 1e-4:
            break
    return x


def speed_profile(
    points: FloatArray,
    direction: float,
    params: ForkliftParams = FORKLIFT,
    config: SmoothingConfig = SmoothingConfig(),
    speed_cap_m_s: float | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(|speed| per point [m/s], curvature [1/m], arc length [m]) from rest to rest."""
    seg = np.hypot(*np.diff(points, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    yaw = np.unwrap(np.arctan2(*np.gradient(points, axis=0)[:, ::-1].T))
    kappa = np.gradient(yaw, s, edge_order=1) * direction
    kappa = np.clip(kappa, -params.curvature_max_1_m, params.curvature_max_1_m)
    # 90 % of the top speed: the tracking controller keeps headroom to catch up.
    vmax = 0.9 * (params.speed_max_m_s if direction > 0 else params.speed_reverse_max_m_s)
    if speed_cap_m_s is not None:
        vmax = min(vmax, speed_cap_m_s)
    lim = np.minimum(vmax, np.sqrt(config.lateral_accel_max_m_s2 / np.maximum(np.abs(kappa), 1e-6)))
    # Steering rate: d(steer)/dt = v * d(steer)/ds must stay under the rate limit.
    steer = np.arctan(params.wheelbase_m * kappa)
    dsteer = np.abs(np.gradient(steer, s))
    lim = np.minimum(lim, 0.8 * params.steer_rate_max_rad_s / np.maximum(dsteer, 1e-6))
    v = lim.copy()
    v[0] = v[-1] = 0.0
    a = params.accel_max_m_s2 * 0.8
    for i in range(1, len(v)):
        v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2 * a * seg[i - 1]))
    for i in range(len(v) - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * a * seg[i]))
    return v, kappa, s


def _smoothstep(u: FloatArray) -> FloatArray:
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3 - 2 * u)


def blend_ends(
    path: LatticePath, start: FloatArray, goal: FloatArray, blend_m: float = 3.0
) -> LatticePath:
    """The lattice path bent onto the exact start and goal poses: the lattice snapped the
    start heading onto a bin and stopped within its tolerance of the goal, so the difference
    (a rotation about the path's end and a shift) is blended in smoothly over the last (and
    first) `blend_m` of the path, keeping the primitives' shape; the optimiser then smooths."""
    p = path.poses.copy()
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p[:, :2], axis=0).T))])
    total = max(float(s[-1]), 1e-6)
    lb = min(blend_m, total)

    def bend(p: FloatArray, alpha: FloatArray, pivot: FloatArray, target: FloatArray) -> FloatArray:
        dth = float(wrap_angle(target[2] - pivot[2]))
        a = alpha * dth
        c, sn = np.cos(a), np.sin(a)
        rx, ry = p[:, 0] - pivot[0], p[:, 1] - pivot[1]
        out = p.copy()
        out[:, 0] = pivot[0] + c * rx - sn * ry + alpha * (target[0] - pivot[0])
        out[:, 1] = pivot[1] + sn * rx + c * ry + alpha * (target[1] - pivot[1])
        out[:, 2] = p[:, 2] + a
        return out

    p = bend(p, _smoothstep((s - (total - lb)) / lb), p[-1].copy(), goal)
    p = bend(p, _smoothstep((lb - s) / lb), p[0].copy(), start)
    return LatticePath(p, path.directions, path.cost, path.expansions, path.planning_s)


KINK_FACTOR = 1.5  # a heading change this much over the turning limit per step is a kink


def _drivable(
    pts: FloatArray,
    direction: float,
    start: FloatArray,
    end: FloatArray,
    params: ForkliftParams,
    config: SmoothingConfig,
) -> bool:
    """Whether optimised points are a path the forklift can drive: no step turns the heading
    (including onto the fixed start and end headings) faster than KINK_FACTOR × its
    curvature limit, and no two points bunch to under a fifth of the point spacing."""
    ds = np.hypot(*np.diff(pts, axis=0).T)
    if np.any(ds < 0.2 * config.step_m):
        return False
    chord = np.arctan2(*np.diff(pts, axis=0)[:, ::-1].T)
    if direction < 0:
        chord = chord + math.pi
    yaw = np.unwrap(np.concatenate([[start[2]], chord, [end[2]]]))
    # Between consecutive chords the heading turns over about one step; the first and last
    # chord meet the fixed headings over half a step.
    arc = np.concatenate([[ds[0] / 2], (ds[1:] + ds[:-1]) / 2, [ds[-1] / 2]])
    turn = np.abs(np.diff(yaw))
    return bool(np.all(turn <= KINK_FACTOR * params.curvature_max_1_m * arc + 1e-6))


def optimise_path(
    path: LatticePath,
    start: FloatArray,
    goal: FloatArray,
    grid: OccupancyGrid,
    params: ForkliftParams = FORKLIFT,
    config: SmoothingConfig = SmoothingConfig(),
    footprint: Footprint | None = None,
) -> Reference:
    """The lattice path smoothed segment by segment and timed into a `Reference`."""
    start, goal = check_pose(start, "start"), check_pose(goal, "goal")
    fp = Footprint.of(params)  # discs for the optimiser's linearised clearance rows
    exact = footprint or Footprint.outline(params)
    path = blend_ends(path, start, goal)
    segs = split_segments(path)
    out_t, out_p, out_v, out_k = [], [], [], []
    t0 = 0.0
    last_steer = 0.0  # the drive starts straight and stops at cusps; steer while standing
    for i, (poses, direction) in enumerate(segs):
        s_pose = start if i == 0 else poses[0]
        e_pose = goal if i == len(segs) - 1 else poses[-1]
        if len(poses) < 6:  # too short to optimise: the (blended) primitive as it is
            pts = _resample(poses[:, :2], config.step_m)
            pts[0], pts[-1] = s_pose[:2], e_pose[:2]
        else:
            pts = smooth_segment(poses[:, :2], s_pose, e_pose, direction, grid, fp, params, config)
            if not _drivable(pts, direction, s_pose, e_pose, params, config):
                # The optimiser can bunch points into a kink where the segment is at the
                # turning limit (its curvature rows, linearised, then fight the fixed ends):
                # the lattice's own primitives are drivable, so keep them.
                pts = _resample(poses[:, :2], config.step_m)
                pts[0], pts[-1] = s_pose[:2], e_pose[:2]
        v, k, s = speed_profile(pts, direction, params, config)
        yaw = _headings(pts, direction)
        yaw[0], yaw[-1] = s_pose[2], e_pose[2]
        steer0 = math.atan(params.wheelbase_m * k[0])
        dwell = abs(steer0 - last_steer) / (0.8 * params.steer_rate_max_rad_s)
        if dwell > 0.0:  # stand at the segment's start while the wheel turns
            out_t.append(np.array([t0]))
            out_p.append(np.array([[*s_pose[:2], s_pose[2]]]))
            out_v.append(np.zeros(1))
            out_k.append(np.array([math.tan(last_steer) / params.wheelbase_m]))
            t0 += dwell
        dt = 2 * np.diff(s) / np.maximum(v[1:] + v[:-1], 1e-3)
        t = t0 + np.concatenate([[0.0], np.cumsum(dt)])
        sl = slice(0 if (i == 0 or dwell > 0.0) else 1, None)  # a cusp's point appears once
        out_t.append(t[sl])
        out_p.append(np.column_stack([pts, yaw])[sl])
        out_v.append(direction * v[sl])
        out_k.append(k[sl])
        t0 = float(t[-1])
        last_steer = math.atan(params.wheelbase_m * k[-1])
    poses = np.vstack(out_p)
    poses[:, 2] = np.unwrap(poses[:, 2])
    kap = np.concatenate(out_k)
    ref = Reference(
        np.concatenate(out_t),
        poses,
        np.concatenate(out_v),
        kap,
        np.arctan(params.wheelbase_m * kap),
    )
    gaps = exact.clearance(grid, ref.poses)
    if np.min(gaps) < 0.0:
        worst = int(np.argmin(gaps))
        raise NavigationError(
            f"the optimised path touches an obstacle at ({poses[worst, 0]:.2f}, "
            f"{poses[worst, 1]:.2f}) m (clearance {gaps[worst]:.3f} m)"
        )
    return ref


def straight_reference(
    start: FloatArray,
    end: FloatArray,
    speed_m_s: float,
    params: ForkliftParams = FORKLIFT,
    step_m: float = 0.02,
) -> Reference:
    """A straight rest-to-rest reference from `start`'s position to `end` (the final docking
    stroke), held at `end`'s heading, driven forward or in reverse as the heading says."""
    start, end = check_pose(start, "start"), check_pose(end, "goal")
    heading = np.array([math.cos(end[2]), math.sin(end[2])])
    # The stroke runs along the goal's axis from abreast of the start: a sideways offset of
    # the start is an error for the tracker to take out, never an oblique reference the
    # nonholonomic vehicle cannot follow with its heading held.
    along = float((start[:2] - end[:2]) @ heading)
    s0 = end[:2] + along * heading
    d = end[:2] - s0
    length = abs(along)
    n = max(math.ceil(length / step_m), 2)
    pts = s0 + np.linspace(0.0, 1.0, n + 1)[:, None] * d
    direction = 1.0 if float(d @ heading) >= 0 else -1.0
    v, _, s = speed_profile(pts, direction, params, speed_cap_m_s=speed_m_s)
    dt = 2 * np.diff(s) / np.maximum(v[1:] + v[:-1], 1e-3)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    poses = np.column_stack([pts, np.full(len(pts), end[2])])
    zeros = np.zeros(len(pts))
    return Reference(t, poses, direction * v, zeros, zeros)
