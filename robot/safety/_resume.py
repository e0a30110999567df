"""How navigation lives with the safety layer: it holds while the vehicle is in a protective
stop and resumes on the rest of its route, re-timed.

The tracking MPC follows its reference in time, so a vehicle held by the safety layer (stopped,
or capped to the warning speed) falls behind it and would soon count as `lost`. `SafetyPause`
watches the World's `SafetyStatus` for a navigation loop: in a protective stop it says `hold`
(the loop stops calling the MPC; the drive keeps the last command, so the field stays sized for
the speed the vehicle wants, and the stop lasts while someone stands in it); once released, or
when the cap changes or the vehicle lags its reference by `LAG_M`, it hands the navigator the
rest of the route from the nearest reference sample, re-timed from the current speed under
the cap (`resume_reference`). A stop longer than `timeout_s` says `timeout`: the task fails
with `safety_stop`.

A stop that outlasts `CREEP_AFTER_S` with no person within `CREEP_PEOPLE_M` of the vehicle
lowers the held command to `CREEP_M_S`: the fields shrink to that speed's, so a stop kept by
mapped structure alone (braked in a reverse turn beside the rack island, the bare stopping
path for the held command's speed and steering ran into the rack, and the racks never move)
is released, and the route resumes re-timed, slowed near the racks. A person in the field
keeps it stopped as before.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from .._spatial import FloatArray
from ..navigation._errors import NavigationError
from ..navigation._smoothing import Reference
from ._fields import points_in_polygon

LAG_M = 0.2  # re-time once the vehicle is this far from where its reference is now
RETIME_MIN_M = 0.3  # a lifted cap re-times the rest only when this much route is left
CREEP_AFTER_S = 2.0  # a stop this long with nobody near lowers the held command to ...
CREEP_M_S = 0.08  # ... this (STRUCTURE_FLOOR_M_S: its stopping path is ~1 cm)
CREEP_PEOPLE_M = 0.6  # nobody (a return the map does not explain, a track) this close
SEARCH_WINDOW_S = 4.0  # the nearest sample is sought within this of the reference's clock
STOP_TIMEOUT_S = 60.0
RESUME_ACCEL_M_S2 = 0.64  # the reference's own acceleration (80 % of the drive's)
# Slowing near mapped structure (`slow_near_structure`): the bare stopping path is checked
# for the reference speed times this factor plus a margin (the MPC's command leads the
# reference a little), at speeds in these steps, never below the floor.
STRUCTURE_SPEED_FACTOR = 1.25
STRUCTURE_MARGIN_M = 0.03
STRUCTURE_SPEED_STEP_M_S = 0.05
STRUCTURE_FLOOR_M_S = 0.08
STRUCTURE_STEP_M = 0.03  # map outline sampling (finer than the scanners' beam spacing there)


def resume_reference(
    ref: Reference,
    t_ref_s: float,
    pose: FloatArray,
    speed_m_s: float,
    speed_cap_m_s: float | None = None,
    window_s: float = SEARCH_WINDOW_S,
    accel_m_s2: float = RESUME_ACCEL_M_S2,
) -> Reference:
    """The rest of `ref` from its sample nearest `pose` (sought within `window_s` of the
    reference time `t_ref_s`, so a route that passes a place twice resumes at the right
    pass), re-timed: speeds start at the vehicle's `speed_m_s`, never exceed the old profile
    or the cap, and change at most at `accel_m_s2`."""
    t = ref.t_s
    sel = np.nonzero(np.abs(t - t_ref_s) <= window_s)[0]
    if sel.size == 0:
        sel = np.arange(len(t))
    k = int(sel[np.argmin(np.hypot(*(ref.poses[sel, :2] - np.asarray(pose)[:2]).T))])
    poses = ref.poses[k:].copy()
    v_old = ref.speed_m_s[k:]
    if len(poses) < 2:  # at the end already: stand there
        poses = np.vstack([poses, poses])
        v_old = np.zeros(2)
        k = len(ref.t_s) - 2 if len(ref.t_s) >= 2 else 0
    curv = ref.curvature_1_m[k : k + len(poses)]
    steer = ref.steer_rad[k : k + len(poses)]
    if len(curv) < len(poses):
        curv = np.resize(curv, len(poses))
        steer = np.resize(steer, len(poses))
    vmag = np.abs(v_old).astype(float)
    if speed_cap_m_s is not None:
        vmag = np.minimum(vmag, speed_cap_m_s)
    vmag[0] = min(abs(float(speed_m_s)), vmag[0]) if vmag[0] > 0 else 0.0
    old_dt = np.diff(ref.t_s[k : k + len(poses)]) if k + len(poses) <= len(ref.t_s) else None
    return _retimed(poses, v_old, vmag, curv, steer, old_dt, accel_m_s2)


def _retimed(
    poses: FloatArray,
    v_old: FloatArray,
    vmag: FloatArray,
    curv: FloatArray,
    steer: FloatArray,
    old_dt: FloatArray | None,
    accel_m_s2: float,
) -> Reference:
    """A reference along `poses` at speeds under `vmag` (signs from `v_old`), changing at
    most at `accel_m_s2`, never faster in time than the old sample spacing `old_dt`."""
    vmag = np.array(vmag, dtype=float)
    ds = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    for i in range(1, len(vmag)):
        vmag[i] = min(vmag[i], math.sqrt(vmag[i - 1] ** 2 + 2 * accel_m_s2 * ds[i - 1]))
    for i in range(len(vmag) - 2, -1, -1):
        vmag[i] = min(vmag[i], math.sqrt(vmag[i + 1] ** 2 + 2 * accel_m_s2 * ds[i]))
    pair = vmag[1:] + vmag[:-1]
    dt = 2.0 * ds / np.maximum(pair, 1e-3)
    if old_dt is not None and len(old_dt) == len(dt):
        dt = np.where(pair < 1e-6, old_dt, np.maximum(dt, old_dt))
    t_new = np.concatenate([[0.0], np.cumsum(dt)])
    return Reference(t_new, poses, np.sign(v_old) * vmag, curv, steer)


def _map_outline(boxes: FloatArray, step_m: float = STRUCTURE_STEP_M) -> FloatArray:
    """Points (N×2, world) along the outlines of the mapped footprints (cx, cy, hx, hy, yaw):
    what the scanners' beams return from racks and walls."""
    out = []
    for cx, cy, hx, hy, yaw in boxes:
        n_x = max(math.ceil(2 * hx / step_m), 1) + 1
        n_y = max(math.ceil(2 * hy / step_m), 1) + 1
        xs, ys = np.linspace(-hx, hx, n_x), np.linspace(-hy, hy, n_y)
        local = np.vstack(
            [
                np.column_stack([xs, np.full(n_x, -hy)]),
                np.column_stack([xs, np.full(n_x, hy)]),
                np.column_stack([np.full(n_y, -hx), ys]),
                np.column_stack([np.full(n_y, hx), ys]),
            ]
        )
        c, s = math.cos(yaw), math.sin(yaw)
        out.append(local @ np.array([[c, s], [-s, c]]) + (cx, cy))
    return np.vstack(out) if out else np.zeros((0, 2))


def _structure_cap(
    layer: Any,
    pts_w: FloatArray,
    reach_m: float,
    pose: FloatArray,
    v: float,
    steer: float,
    candidates: FloatArray,
) -> float | None:
    """The highest candidate speed under |v| whose bare stopping path from `pose` (driving
    in v's direction at `steer`) holds none of the map points; None when |v| itself does."""
    if abs(v) <= STRUCTURE_FLOOR_M_S:
        return None
    d = pts_w - pose[:2]
    near = np.abs(d).max(axis=1) <= reach_m
    if not near.any():
        return None
    c, s = math.cos(pose[2]), math.sin(pose[2])
    d = d[near]
    pts_b = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
    direction = 1 if v > 0 else -1
    k = math.tan(steer) / layer._wheelbase
    cfg = layer.config
    for cand in [abs(v), *candidates[candidates < abs(v)][::-1]]:
        cand = max(float(cand), STRUCTURE_FLOOR_M_S)
        length = cfg.stopping_distance_m(cand * STRUCTURE_SPEED_FACTOR) + STRUCTURE_MARGIN_M
        field = layer._field(layer.contour, length, 0.0, direction, k)
        if not points_in_polygon(pts_b, field).any():
            return None if cand >= abs(v) else cand
        if cand <= STRUCTURE_FLOOR_M_S:
            return cand
    return STRUCTURE_FLOOR_M_S


def slow_near_structure(
    ref: Reference, layer: Any, accel_m_s2: float = RESUME_ACCEL_M_S2
) -> Reference:
    """`ref` re-timed so that at each sample the safety layer's bare stopping path (the
    field mapped racks and walls count in, `SafetyLayer`) for a little more than the
    reference's speed holds no mapped structure: the planner routes a few centimetres past
    racks, and a vehicle reversing at full speed towards a rack corner it will turn away
    from would still (rightly) trip a protective stop. Speeds only go down, never below
    `STRUCTURE_FLOOR_M_S` (whose stopping distance is within the planner's clearance)."""
    cfg = layer.config
    pts_w = _map_outline(layer._boxes)
    if len(pts_w) == 0 or len(ref.t_s) < 2:
        return ref
    vmag = np.abs(ref.speed_m_s).astype(float)
    caps = vmag.copy()
    candidates = np.arange(
        0.0, float(vmag.max()) + STRUCTURE_SPEED_STEP_M_S, STRUCTURE_SPEED_STEP_M_S
    )
    reach = cfg.stopping_distance_m(float(vmag.max()) * STRUCTURE_SPEED_FACTOR) + 2.0 * max(
        abs(layer.contour.x_rear_m), abs(layer.contour.x_front_m), layer.contour.half_width_m
    )
    # Between samples (0.1-0.3 m apart) the reference is interpolated: each segment is
    # checked at points STRUCTURE_STEP_M apart and its cap bounds both its ends.
    yaw = np.unwrap(ref.poses[:, 2])
    for i in range(len(ref.t_s) - 1):
        v0, v1 = float(ref.speed_m_s[i]), float(ref.speed_m_s[i + 1])
        if max(abs(v0), abs(v1)) <= STRUCTURE_FLOOR_M_S:
            continue
        seg = float(np.hypot(*(ref.poses[i + 1, :2] - ref.poses[i, :2])))
        for f in np.linspace(0.0, 1.0, max(math.ceil(seg / STRUCTURE_STEP_M), 1) + 1):
            pose = (1 - f) * ref.poses[i] + f * ref.poses[i + 1]
            pose[2] = (1 - f) * yaw[i] + f * yaw[i + 1]
            v = (1 - f) * v0 + f * v1
            steer = (1 - f) * float(ref.steer_rad[i]) + f * float(ref.steer_rad[i + 1])
            cap = _structure_cap(layer, pts_w, reach, pose, v, steer, candidates)
            if cap is not None:
                caps[i], caps[i + 1] = min(caps[i], cap), min(caps[i + 1], cap)
    if np.all(caps >= vmag - 1e-9):
        return ref
    return _retimed(
        ref.poses,
        ref.speed_m_s,
        caps,
        ref.curvature_1_m,
        ref.steer_rad,
        np.diff(ref.t_s),
        accel_m_s2,
    )


def _people_gap_m(status: Any, contour: Any) -> float:
    """The distance from the vehicle's contour to the nearest person of `status` (inf when
    none): returns the static map does not explain and camera tracks, as the layer sees
    them."""
    pts = np.asarray(status.persons_world, dtype=float).reshape(-1, 2)
    if not len(pts):
        return math.inf
    x, y, yaw = (float(v) for v in status.base_pose)
    c, s = math.cos(yaw), math.sin(yaw)
    d = pts - (x, y)
    bx, by = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]
    ex = np.maximum(np.maximum(contour.x_rear_m - bx, bx - contour.x_front_m), 0.0)
    ey = np.maximum(np.abs(by) - contour.half_width_m, 0.0)
    return float(np.min(np.hypot(ex, ey)))


class SafetyPause:
    """A navigation loop's view of the safety layer (see the module docstring). `check()`
    once per tick, before tracking: 'go', 'hold' or 'timeout'."""

    def __init__(self, world: Any, nav: Any, timeout_s: float = STOP_TIMEOUT_S) -> None:
        self.world, self.nav, self.timeout_s = world, nav, float(timeout_s)
        self._ref: Reference | None = None
        self._t0 = 0.0
        self._stop_t: float | None = None
        self._stop_ref_t = 0.0
        self._cap: float | None = None
        self.holds = 0  # protective stops this loop waited out
        self.retimed = 0
        self.replanned = 0  # routes planned afresh on resuming off the route
        self.crept = 0  # held commands lowered to CREEP_M_S

    def _follow(self, ref: Reference) -> None:
        """Track `ref`, slowed where the safety layer's stopping path would meet racks."""
        layer = getattr(self.world, "safety", None)
        if layer is not None:
            ref = slow_near_structure(ref, layer)
        nav = self.nav
        nav.follow(ref, nav.mpc.config if nav.mpc is not None else None)

    def _adopt(self, now: float) -> None:
        ref = self.nav.reference
        if ref is not self._ref:
            if ref is not None and getattr(self.world, "safety", None) is not None:
                self._follow(ref)  # a route the navigation just planned
                ref = self.nav.reference
            self._ref, self._t0 = ref, now

    def _retime(self, now: float, t_ref: float, cap: float | None) -> None:
        nav = self.nav
        if self._ref is None:
            return
        odo = self.world.read_sensor("odometry")
        pose = nav.pose
        new = resume_reference(self._ref, t_ref, pose, odo.speed_m_s, cap)
        if float(np.hypot(*(new.poses[0, :2] - pose[:2]))) > LAG_M:
            # Off the route itself, not only behind it in time (a stop braked it out of a
            # turn, or it drifted past a cusp): re-timing cannot bring it back; a route from
            # where it stands to the same end can.
            try:
                new = nav.plan(self._ref.poses[-1])
                self.replanned += 1
            except NavigationError:
                pass  # keep the re-timed rest: the MPC tracks back or reports lost
        self._follow(new)
        self._ref, self._t0, self._cap = nav.reference, now, cap
        self.retimed += 1

    def _cap_matters(self, t_ref: float, cap: float | None) -> bool:
        """Whether a new speed cap calls for re-timing the rest of the route: a tighter cap
        only where the rest is faster than it, a lifted one only with RETIME_MIN_M or more
        left. At a route's end a re-time would restart the tracker's settling clock: a
        person standing by the goal toggled the warning cap every clear time, and each
        re-time kept the vehicle from ever arriving."""
        ref = self._ref
        if ref is None:
            return False
        k = int(np.searchsorted(ref.t_s, t_ref))
        if k >= len(ref.t_s) - 1:
            return False
        rest = ref.poses[k:, :2]
        if float(np.hypot(*np.diff(rest, axis=0).T).sum()) < RETIME_MIN_M:
            return False
        if cap is None:
            return True
        return bool(np.abs(ref.speed_m_s[k:]).max() > cap + 1e-6)

    def check(self) -> Literal["go", "hold", "timeout"]:
        status = self.world.safety_status()
        if status is None:
            return "go"
        now = float(self.world.now())
        self._adopt(now)
        if status.state == "protective_stop":
            if self._stop_t is None:
                self._stop_t, self._stop_ref_t = now, now - self._t0
                self.holds += 1
            if now - self._stop_t >= CREEP_AFTER_S:
                self._creep(status)
            return "timeout" if now - self._stop_t > self.timeout_s else "hold"
        if self._ref is None or self.nav.mpc is None:
            self._stop_t = None
            return "go"
        cap = status.speed_cap_m_s
        if self._stop_t is not None:  # released: the rest of the route, from rest
            t_ref = self._stop_ref_t
            self._stop_t = None
            self._retime(now, t_ref, cap)
        elif cap != self._cap:
            if self._cap_matters(now - self._t0, cap):
                self._retime(now, now - self._t0, cap)
            else:
                self._cap = cap
        else:
            along, cross, _ = self.nav.mpc.errors(now - self._t0, self.nav.pose)
            if cap is not None and math.hypot(along, cross) > LAG_M:
                self._retime(now, now - self._t0, cap)
        return "go"

    def _creep(self, status: Any) -> None:
        """Hold at CREEP_M_S (same direction and steering) instead of the last command,
        unless a person is near the vehicle."""
        drive = getattr(self.world, "base_drive", None)
        layer = getattr(self.world, "safety", None)
        if drive is None or layer is None or abs(drive.speed_cmd) <= CREEP_M_S:
            return
        if _people_gap_m(status, layer.contour_now) < CREEP_PEOPLE_M:
            return
        self.world.drive_base(math.copysign(CREEP_M_S, drive.speed_cmd), drive.steer_cmd)
        self.crept += 1

    @property
    def stopped_for_s(self) -> float:
        return 0.0 if self._stop_t is None else float(self.world.now()) - self._stop_t
