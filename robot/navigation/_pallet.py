"""Pallet detection: the EUR pallet's model as a signed distance field, fitted to the fork
camera's depth points by robust Gauss-Newton over the pallet's floor pose (x, y, yaw).

The pallet stands on the floor, so height, roll and pitch are known; the three free
parameters are found from the points in the pallet's height band near the expected pose (the
floor, the forks and anything far from the prior are cropped away). A coarse yaw sweep picks
the start; points farther than the truncation from the model carry no weight. Confidence is
the fraction of cropped points on the model's surface and the number of points seen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._spatial import FloatArray

# EUR pallet geometry in its frame (x: the 800 mm depth, entry face at +x; y: the 1200 mm
# length; z up from the floor): (centre, half extents) of every board and block, as in
# assets/warehouse_hall.xml.
PALLET_DEPTH_M = 0.8
PALLET_LENGTH_M = 1.2
PALLET_HEIGHT_M = 0.144
_XS = ((0.35, 0.05), (0.0, 0.0725), (-0.35, 0.05))
_YS = (0.5275, 0.0, -0.5275)
_BOXES: list[tuple[tuple[float, float, float], tuple[float, float, float]]] = (
    [((x, 0.0, 0.011), (hx, 0.6, 0.011)) for x, hx in _XS]
    + [((x, y, 0.061), (hx, 0.0725, 0.039)) for x, hx in _XS for y in _YS]
    + [((0.0, y, 0.111), (0.4, 0.0725, 0.011)) for y in _YS]
    + [
        ((x, 0.0, 0.133), (hx, 0.6, 0.011))
        for x, hx in (
            (0.3275, 0.0725),
            (0.16375, 0.05),
            (0.0, 0.0725),
            (-0.16375, 0.05),
            (-0.3275, 0.0725),
        )
    ]
)
PALLET_BOX_CENTRES = np.array([b[0] for b in _BOXES])
PALLET_BOX_HALVES = np.array([b[1] for b in _BOXES])


def pallet_sdf(local: FloatArray) -> FloatArray:
    """Signed distance [m] of pallet-frame points (N×3) to the pallet's boards and blocks."""
    q = np.abs(local[:, None, :] - PALLET_BOX_CENTRES[None]) - PALLET_BOX_HALVES[None]
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=2)
    inside = np.minimum(q.max(axis=2), 0.0)
    return (outside + inside).min(axis=1)


def _to_local(pose: FloatArray, pts: FloatArray) -> FloatArray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    dx, dy = pts[:, 0] - pose[0], pts[:, 1] - pose[1]
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy, pts[:, 2]])


@dataclass(frozen=True)
class PalletDetection:
    """The pallet's floor pose (x, y, yaw) in the frame the points were given in."""

    pose: FloatArray
    fitness: float  # fraction of the cropped points within 1.5 cm of the model's surface
    n_points: int
    rms_m: float

    @property
    def confident(self) -> bool:
        # Measured: ideal fits score 1.0; realistic ones (3 mm noise, dropout, calibration
        # error) 0.8-0.97 from the pre-dock pose and less from the staging pose, 3.5 m out.
        return self.fitness >= 0.6 and self.n_points >= 80

    @property
    def usable(self) -> bool:
        """Good enough to re-plan the approach on (from the staging pose, 3.5 m out, a
        realistic camera sees 50-150 points of a pallet turned away); the pre-dock pose's
        detection, the one docked on, must be `confident`."""
        return self.fitness >= 0.4 and self.n_points >= 50

    def insertion_pose(self, fork_root_x_m: float = -0.22, gap_m: float = 0.02) -> FloatArray:
        """Base pose with the forks fully in the pockets: base yaw along the pallet's +x (the
        forks point to the base's -x), the fork root `gap_m` short of the entry face."""
        return insertion_pose(self.pose, fork_root_x_m, gap_m)


def insertion_pose(
    pallet_pose: FloatArray, fork_root_x_m: float = -0.22, gap_m: float = 0.02
) -> FloatArray:
    d = PALLET_DEPTH_M / 2 - fork_root_x_m + gap_m
    x, y, yaw = pallet_pose
    return np.array([x + d * math.cos(yaw), y + d * math.sin(yaw), yaw])


def detect_pallet(
    points: FloatArray,
    prior: FloatArray,
    search_radius_m: float = 1.1,
    yaw_sweep_rad: float = math.radians(14.0),
    truncation_m: tuple[float, ...] = (0.08, 0.03, 0.015),
    floor_z_m: float = 0.0,
    shift_sweep_m: float = 0.3,
    z_min_m: float = 0.03,
    level_floor: bool = False,
) -> PalletDetection | None:
    """Fit the pallet model to world-frame points (N×3) near `prior` (x, y, yaw); None when
    too few points are there. `floor_z_m`: the height the pallet's bottom stands at (0 on the
    floor; a lifted pallet's on the forks). `shift_sweep_m`: how far from the prior the coarse
    start is searched (the deck boards repeat every 16 cm: a narrow search for a tight prior).
    `z_min_m`: the lowest point height used over `floor_z_m` (above the floor; above the fork
    tops, 0.1 m, for a pallet on the forks). `level_floor`: heights are taken over the floor
    plane fitted to the points themselves (`level_points`), not over z = `floor_z_m`."""
    prior = np.asarray(prior, dtype=float)
    points = points - np.array([0.0, 0.0, floor_z_m])
    if level_floor:
        points = level_points(points, prior[:2], search_radius_m + 1.0)
    z = points[:, 2]
    near = np.hypot(points[:, 0] - prior[0], points[:, 1] - prior[1]) < search_radius_m
    band = (z > z_min_m) & (z < PALLET_HEIGHT_M + 0.03)
    pts = points[near & band & np.all(np.isfinite(points), axis=1)]
    if len(pts) < 30:
        return None
    if len(pts) > 1500:
        pts = pts[:: math.ceil(len(pts) / 1500)]
    # Start: the prior's position, the yaw (and a shift to the points' centre along the
    # entry face normal) that fits best in a coarse sweep.
    best, start = math.inf, prior
    # A fine sweep on a subsample: the deck boards repeat every 16 cm, so a start more than
    # half that off along the depth can settle one board over.
    sub = pts[:: max(len(pts) // 300, 1)]
    for dyaw in np.linspace(-yaw_sweep_rad, yaw_sweep_rad, 8):
        for dx in np.arange(-shift_sweep_m, shift_sweep_m + 1e-3, min(0.06, shift_sweep_m)):
            for dy in np.arange(-shift_sweep_m, shift_sweep_m + 1e-3, min(0.1, shift_sweep_m)):
                cand = prior + np.array([dx, dy, dyaw])
                cost = float(np.mean(np.minimum(np.abs(pallet_sdf(_to_local(cand, sub))), 0.1)))
                if cost < best:
                    best, start = cost, cand
    pose = start.copy()
    eps = np.array([1e-4, 1e-4, 1e-4])
    r = np.zeros(0)
    for tau in truncation_m:
        for _ in range(8):
            d0 = pallet_sdf(_to_local(pose, pts))
            ok = np.abs(d0) < tau
            if ok.sum() < 20:
                break
            J = np.zeros((int(ok.sum()), 3))
            for k in range(3):
                p = pose.copy()
                p[k] += eps[k]
                J[:, k] = (pallet_sdf(_to_local(p, pts[ok])) - d0[ok]) / eps[k]
            r = d0[ok]
            H = J.T @ J + 1e-6 * np.eye(3)
            step = -np.linalg.solve(H, J.T @ r)
            n = np.hypot(step[0], step[1])
            scale = min(1.0, 0.1 / max(n, 1e-9), 0.05 / max(abs(step[2]), 1e-9))
            pose = pose + scale * step
            if n < 1e-5 and abs(step[2]) < 1e-5:
                break
    d = pallet_sdf(_to_local(pose, pts))
    on = np.abs(d) < 0.015
    return PalletDetection(
        pose,
        float(on.mean()),
        len(pts),
        float(np.sqrt(np.mean(d[on] ** 2))) if on.any() else math.inf,
    )


def level_points(points: FloatArray, centre_xy: FloatArray, radius_m: float) -> FloatArray:
    """`points` with heights over the floor plane fitted to those of them near the floor
    within `radius_m` of `centre_xy`. A camera's extrinsic error of half a degree tilts the
    floor it sees by 3 cm at 3.5 m: a fixed height band then takes floor for pallet (the
    staging pose's fits scored under 0.4 with the pose right, seen). Unchanged when fewer
    than 200 points look like floor."""
    near = np.hypot(points[:, 0] - centre_xy[0], points[:, 1] - centre_xy[1]) < radius_m
    cand = points[near & np.all(np.isfinite(points), axis=1) & (np.abs(points[:, 2]) < 0.05)]
    if len(cand) < 200:
        return points
    A = np.column_stack([np.ones(len(cand)), cand[:, 0], cand[:, 1]])
    coef = np.linalg.lstsq(A, cand[:, 2], rcond=None)[0]
    for tol in (0.02, 0.01):  # the pallet's lowest boards out, then the floor's noise only
        ok = np.abs(A @ coef - cand[:, 2]) < tol
        if ok.sum() < 200:
            return points
        coef = np.linalg.lstsq(A[ok], cand[ok, 2], rcond=None)[0]
    out = points.copy()
    out[:, 2] -= coef[0] + coef[1] * points[:, 0] + coef[2] * points[:, 1]
    return out


def fork_camera_points(world: object, camera: str = "fork_depth", noisy: bool = True) -> FloatArray:
    """The fork camera's points in the BASE frame (x, y, z; z up from the floor) through the
    believed camera extrinsics; robot/ only."""
    cloud = world.point_cloud(camera, noisy=noisy, believed=True)  # type: ignore[attr-defined]
    true = world.true_base_pose()  # type: ignore[attr-defined]
    # The cloud's world frame comes from the simulated base pose; re-expressed in the base
    # frame it is what the camera and its mounting alone say (the localiser then places it).
    c, s = math.cos(true[2]), math.sin(true[2])
    dx, dy = cloud[:, 0] - true[0], cloud[:, 1] - true[1]
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy, cloud[:, 2]])


# A lifted pallet seen from the mast (`detect_lifted_pallet`): the top band it is measured in
# (over the pallet's bottom: the stringer tops at 122 mm, the deck tops at 144 mm, and what a
# ~1 cm calibration tilt adds), and the bins its far edge and sides are read in.
_TOP_BAND_M = (0.112, 0.175)
_EDGE_BIN_M = 0.05
_EDGE_MIN_POINTS = 3


def detect_lifted_pallet(
    points: FloatArray, nominal: FloatArray, floor_z_m: float, max_off_m: float = 0.15
) -> PalletDetection | None:
    """A pallet on the forks (base frame x, y, yaw) from the mast camera's points (N×3, base
    frame, the robot's own forks already removed), `floor_z_m` the pallet's bottom height.

    The mast camera looks down on the pallet's far half: its top is a few repeating boards
    whose fit slides along them (by 4-14 cm, seen), but its outline is unambiguous. The far
    edge (where every board and stringer ends, pallet x = -depth/2) gives x and yaw, the two
    sides (y = +-length/2) give y. Each edge is read per bin as the extreme point (the
    `_EDGE_MIN_POINTS`-th, so a lone noisy pixel does not count) and fitted with a line.
    None when the outline is not seen within `max_off_m` of `nominal` (x, y, yaw)."""
    nominal = np.asarray(nominal, dtype=float)
    z = points[:, 2] - floor_z_m
    keep = np.all(np.isfinite(points), axis=1) & (z > _TOP_BAND_M[0]) & (z < _TOP_BAND_M[1])
    # Around the nominal footprint, with room for the offsets it is measured for.
    local = _to_local(nominal, points[keep])
    half = np.array([PALLET_DEPTH_M / 2, PALLET_LENGTH_M / 2]) + max_off_m
    inside = (np.abs(local[:, 0]) < half[0]) & (np.abs(local[:, 1]) < half[1])
    pts = local[inside]
    if len(pts) < 50:
        return None
    # Far edge: per bin across the pallet's length, the farthest points (lowest local x).
    ys = np.arange(-PALLET_LENGTH_M / 2 + 0.1, PALLET_LENGTH_M / 2 - 0.1 + 1e-9, _EDGE_BIN_M)
    far: list[tuple[float, float]] = []
    for y0 in ys:
        sel = np.abs(pts[:, 1] - y0) < _EDGE_BIN_M / 2
        if sel.sum() >= _EDGE_MIN_POINTS:
            far.append((y0, float(np.sort(pts[sel, 0])[_EDGE_MIN_POINTS - 1])))
    # Sides: per bin along the depth (the visible far half), the extreme points in y.
    xs = np.arange(-PALLET_DEPTH_M / 2 + 0.05, 0.0 + 1e-9, _EDGE_BIN_M)
    mids: list[tuple[float, float]] = []
    for x0 in xs:
        sel = np.abs(pts[:, 0] - x0) < _EDGE_BIN_M / 2
        if sel.sum() >= 2 * _EDGE_MIN_POINTS:
            yy = np.sort(pts[sel, 1])
            lo, hi = yy[_EDGE_MIN_POINTS - 1], yy[-_EDGE_MIN_POINTS]
            # Both sides seen: the extremes span (nearly) the pallet's length.
            if hi - lo > PALLET_LENGTH_M - 0.05:
                mids.append((x0, 0.5 * (lo + hi)))
    if len(far) < 6 or len(mids) < 2:
        return None
    fy, fx = np.array(far).T
    # A robust line x = a + b y: fit, drop bins off by more than 1.5 cm, fit again.
    b, a = np.polyfit(fy, fx, 1)
    ok = np.abs(fx - (a + b * fy)) < 0.015
    if ok.sum() >= 4:
        b, a = np.polyfit(fy[ok], fx[ok], 1)
    dyaw = -math.atan(b)  # in the nominal frame: x_far(y) = dx - depth/2 - dyaw * y
    dx = a + PALLET_DEPTH_M / 2 * math.cos(dyaw)
    mx, my = np.array(mids).T
    dy = float(np.median(my - math.tan(dyaw) * (mx - dx)))  # the sides' middle line at x = dx
    c, s = math.cos(nominal[2]), math.sin(nominal[2])
    pose = np.array([nominal[0] + c * dx - s * dy, nominal[1] + s * dx + c * dy, nominal[2] + dyaw])
    top = points[keep][inside] - np.array([0.0, 0.0, floor_z_m])
    d = pallet_sdf(_to_local(pose, top))
    on = np.abs(d) < 0.015
    return PalletDetection(
        pose,
        float(on.mean()),
        len(pts),
        float(np.sqrt(np.mean(d[on] ** 2))) if on.any() else math.inf,
    )
