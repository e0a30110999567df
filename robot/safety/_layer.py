"""The safety layer: scanner fields that cap and brake the drive, and the arm's limits near
people, acting inside the World's control step (beside the e-stop latch).

Per control period the World calls `update` (scan at the scanners' rate; apply decisions
whose brake latency has passed; ramp the arm's speed scale) and then `drive_step` in place of
the drive's own step: the commanded speed is clamped to the cap for this one step (the
navigation's command itself is kept, so the fields can be sized for what it asks), and a
vehicle faster than the cap is braked at `brake_decel_m_s2`. Nothing above the World can
bypass it: a navigator commanding full speed at a person still stops.

Decisions (see `SafetyConfig` for the numbers):
- protective field occupied -> protective stop (speed cap 0), latched until that field (sized
  for the speed the vehicle would drive once released) has been clear for `clear_time_s`;
- warning field occupied, or a camera track walking into it within the stopping time plus
  `warning_time_s` -> speed cap `warning_speed_m_s`, lifted after `clear_time_s` clear;
- a person (a return not explained by the static map, or a camera track) within
  `person_radius_m` of the arm's base -> the arm's `ArmLimits`, lifted after `clear_time_s`.
What counts: any return not explained by the static map (people, dropped goods, a vehicle:
anything the map does not know) in the protective or warning field. Returns on mapped racks
and walls (within `static_tolerance_m`) count only inside the bare stopping path (the swept
path for the stopping distance, no margins): the planner routes a few centimetres past racks,
which full fields would take for intrusions, yet a vehicle driven at a rack is still stopped
(the static map is a fixed configuration of the safety function, like a scanner's field-set
table, never the navigation's live state). The fields shrink with speed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from .._control import NO_ARM_LIMITS, ArmLimits
from .._spatial import FloatArray
from ..navigation._drive import ForkliftDrive
from ..navigation._vehicle import DriveState
from ._config import SafetyConfig, SafetyConfigError
from ._fields import Contour, points_in_polygon, swept_field
from ._scanner import Mount, SafetyScanners, corner_mounts
from ._status import SafetyState, SafetyStatus

TRACK_TTL_S = 0.5  # a camera track not refreshed within this is dropped
PERSON_VIEW_M = 1.0  # people are reported this far beyond person_radius_m (the overlay)
_MAX_DRAWN = 40  # points per list in a status (the console draws them; a scan has 272)
_EMPTY = np.zeros((0, 2))


def _rect_distance(pts: FloatArray, boxes: FloatArray) -> FloatArray:
    """Distance of each point (N×2) to the nearest of the rotated rectangles (M×5: cx, cy,
    half_x, half_y, yaw); inf without rectangles."""
    if len(boxes) == 0 or len(pts) == 0:
        return np.full(len(pts), np.inf)
    dx = pts[:, None, 0] - boxes[None, :, 0]
    dy = pts[:, None, 1] - boxes[None, :, 1]
    c, s = np.cos(boxes[:, 4]), np.sin(boxes[:, 4])
    lx, ly = np.abs(c * dx + s * dy), np.abs(-s * dx + c * dy)
    ex = np.maximum(lx - boxes[:, 2], 0.0)
    ey = np.maximum(ly - boxes[:, 3], 0.0)
    return np.hypot(ex, ey).min(axis=1)


def _thin(pts: FloatArray) -> FloatArray:
    if len(pts) <= _MAX_DRAWN:
        return pts
    return pts[np.linspace(0, len(pts) - 1, _MAX_DRAWN).astype(int)]


class SafetyLayer:
    def __init__(
        self,
        model: mujoco.MjModel,
        contour: Contour,
        static_boxes: Sequence[tuple[float, float, float, float, float]],
        arm_base_body: int,
        config: SafetyConfig | None = None,
        base_body: str = "agv_body",
        mounts: tuple[Mount, ...] | None = None,
        wheelbase_m: float = 0.9,
    ) -> None:
        cfg = config if config is not None else SafetyConfig()
        if not isinstance(cfg, SafetyConfig):
            raise SafetyConfigError(f"expected a SafetyConfig, got {type(cfg).__name__}")
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, base_body) < 0:
            raise SafetyConfigError(f"no body {base_body!r} to mount the safety scanners on")
        self.config, self.contour = cfg, contour
        self.contour_now = contour  # grown by the arm's reach at each scan
        self._field_cache: dict[tuple[float, ...], FloatArray] = {}
        self.scanners = SafetyScanners(model, base_body, mounts or corner_mounts(contour), cfg)
        self._boxes = np.array(static_boxes, dtype=float).reshape(-1, 5)
        self._arm_body = int(arm_base_body)
        self._wheelbase = float(wheelbase_m)
        self._next_scan_t = -math.inf
        # Scan results wait out the brake latency: (effective time, protective occupied,
        # warning occupied, person near).
        self._pending: list[tuple[float, bool, bool, bool]] = []
        self._prot = self._warn = self._person = False
        # When each condition was last seen (sim time); a latch lifts clear_time_s after it.
        self._prot_seen = self._warn_seen = self._person_seen = -math.inf
        self._tracks: FloatArray = _EMPTY
        self._track_vel: FloatArray = _EMPTY
        self._track_ids: FloatArray = np.zeros(0)
        self._tracks_t = -math.inf
        self._tracks_ttl = TRACK_TTL_S
        self._scale = 1.0  # the arm's joint speed scale, ramped toward its target
        self._seq = 0
        self._stops = 0
        self._stopped_since: float | None = None
        self._status = SafetyStatus.build(
            t_s=0.0,
            state="clear",
            speed_cap_m_s=None,
            arm=NO_ARM_LIMITS,
            base_pose=np.zeros(3),
            protective_field=_EMPTY,
            warning_field=_EMPTY,
            intrusions_world=_EMPTY,
            persons_world=_EMPTY,
            nearest_person_m=None,
            reasons=(),
            seq=0,
            protective_stops=0,
            stopped_since_s=None,
        )

    # -- inputs -------------------------------------------------------------------------------
    def set_person_tracks(
        self,
        xy_world_m: FloatArray | list[list[float]],
        t_s: float,
        vel_xy_m_s: FloatArray | list[list[float]] | None = None,
        ttl_s: float = TRACK_TTL_S,
        ids: list[int] | tuple[int, ...] | None = None,
    ) -> None:
        """People seen by another sensor (the vest camera's tracks): world (x, y) [m] at
        `t_s`, valid for `ttl_s` of simulated time; with velocities (N×2 [m/s]) each scan
        places them where they walked to since (a camera frame is older than a scan). Raises
        SafetyConfigError on a bad array and keeps the previous tracks."""
        pts = np.asarray(xy_world_m, dtype=float)
        if pts.size == 0:
            pts = _EMPTY
        if pts.ndim != 2 or pts.shape[1] != 2 or not np.all(np.isfinite(pts)):
            raise SafetyConfigError(
                f"person tracks must be an N×2 array of finite world (x, y) [m], got shape "
                f"{pts.shape}"
            )
        vel = np.zeros_like(pts) if vel_xy_m_s is None else np.asarray(vel_xy_m_s, dtype=float)
        if vel.size == 0:
            vel = np.zeros_like(pts)
        if vel.shape != pts.shape or not np.all(np.isfinite(vel)):
            raise SafetyConfigError(
                f"track velocities must match the positions' shape {pts.shape} and be finite "
                f"[m/s], got shape {vel.shape}"
            )
        if not math.isfinite(t_s):
            raise SafetyConfigError(f"track time must be finite, got {t_s!r}")
        if not (math.isfinite(ttl_s) and ttl_s > 0):
            raise SafetyConfigError(f"track ttl_s must be a positive number, got {ttl_s!r}")
        id_arr = np.arange(1, len(pts) + 1, dtype=float) if ids is None else np.asarray(ids, float)
        if id_arr.shape != (len(pts),):
            raise SafetyConfigError(f"track ids must be one per track, got {id_arr.shape}")
        self._tracks, self._tracks_t = pts.copy(), float(t_s)
        self._track_vel, self._track_ids, self._tracks_ttl = vel.copy(), id_arr, float(ttl_s)

    def _live_tracks(self, t_s: float) -> FloatArray:
        """The camera's tracks now (N×5: id, x, y, vx, vy), moved on by their velocity for
        the time since their frame; empty once they are older than their ttl."""
        age = t_s - self._tracks_t
        if not len(self._tracks) or age > self._tracks_ttl:
            return np.zeros((0, 5))
        xy = self._tracks + self._track_vel * max(age, 0.0)
        return np.column_stack([self._track_ids, xy, self._track_vel])

    # -- the per-step hook ----------------------------------------------------------------------
    @property
    def state(self) -> SafetyState:
        if self._prot:
            return "protective_stop"
        return "warning" if self._warn else "clear"

    @property
    def speed_cap_m_s(self) -> float | None:
        if self._prot:
            return 0.0
        return self.config.warning_speed_m_s if self._warn else None

    @property
    def arm_limits(self) -> ArmLimits:
        if not self._person and self._scale >= 1.0:
            return NO_ARM_LIMITS
        c = self.config
        return ArmLimits(self._scale, c.tcp_speed_max_m_s, c.tcp_force_max_N)

    def status(self) -> SafetyStatus:
        return self._status

    def update(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        t_s: float,
        dt_s: float,
        drive: ForkliftDrive | None,
    ) -> None:
        cfg = self.config
        if t_s >= self._next_scan_t:
            self._next_scan_t = t_s + 1.0 / cfg.scan_rate_hz - 1e-9
            self._scan(model, data, t_s, drive)
        before = (self.state, self._person, self._scale >= 1.0)
        while self._pending and self._pending[0][0] <= t_s + 1e-12:
            _, prot, warn, person = self._pending.pop(0)
            self._apply(t_s, prot, warn, person)
        # The latches lift once their condition has been absent for clear_time_s.
        if self._prot and t_s - self._prot_seen >= cfg.clear_time_s:
            self._prot = False
        if self._warn and not self._prot and t_s - self._warn_seen >= cfg.clear_time_s:
            self._warn = False
        if self._person and t_s - self._person_seen >= cfg.clear_time_s:
            self._person = False
        goal = cfg.arm_speed_scale if self._person else 1.0
        step = cfg.arm_scale_rate_1_s * dt_s
        self._scale = min(max(goal, self._scale - step), self._scale + step)
        if self._prot and self._stopped_since is None:
            self._stopped_since = t_s
        elif not self._prot:
            self._stopped_since = None
        if (self.state, self._person, self._scale >= 1.0) != before:
            self._seq += 1
            self._status = self._with_latches(t_s)

    def drive_step(self, drive: ForkliftDrive, dt_s: float) -> None:
        """Step the drive with its command clamped to the cap; brake a vehicle over the cap at
        brake_decel_m_s2 (the drive's own rate limit supplies accel_max of it)."""
        raw = drive.speed_cmd
        cap = self.speed_cap_m_s
        if cap is None:
            drive.step(dt_s)
            return
        v = drive.state.speed_m_s
        if abs(v) > cap:
            extra = max(self.config.brake_decel_m_s2 - drive.params.accel_max_m_s2, 0.0)
            v = math.copysign(max(cap, abs(v) - extra * dt_s), v)
            drive.state = DriveState(v, drive.state.steer_rad)
        drive.speed_cmd = min(max(raw, -cap), cap)
        try:
            drive.step(dt_s)
        finally:
            drive.speed_cmd = raw

    # -- internals ------------------------------------------------------------------------------
    def _apply(self, t_s: float, prot: bool, warn: bool, person: bool) -> None:
        if prot:
            if not self._prot:
                self._stops += 1
            self._prot = True
            self._prot_seen = t_s
        if warn or prot:
            self._warn = True
            self._warn_seen = t_s
        if person:
            self._person = True
            self._person_seen = t_s

    def _fields(
        self, drive: ForkliftDrive | None, contour: Contour
    ) -> tuple[FloatArray, FloatArray, FloatArray, float, bool]:
        """(protective, warning) polygons from `contour` and the chassis' bare stopping path
        for the drive's speed and steering now, the speed the protective field was sized for,
        and whether the vehicle moves (or is commanded to)."""
        if drive is None:
            return _EMPTY, _EMPTY, _EMPTY, 0.0, False
        cfg = self.config
        v_act, cmd = drive.state.speed_m_s, drive.speed_cmd
        if abs(v_act) > 0.02:
            direction = 1 if v_act > 0 else -1
        elif abs(cmd) > 0.01:
            direction = 1 if cmd > 0 else -1
        else:
            direction = 0
        # Sized for the speed it would drive once released (the command, under the warning
        # cap while that holds): a stop must not lift just because the vehicle stands still.
        release_cap = cfg.warning_speed_m_s if self._warn else math.inf
        v_prot = max(abs(v_act), min(abs(cmd), release_cap))
        v_warn = max(abs(v_act), abs(cmd))
        k = math.tan(drive.state.steer_rad) / self._wheelbase
        prot = self._field(
            contour, cfg.protective_length_m(v_prot), cfg.lateral_margin_m, direction, k
        )
        warn = self._field(
            contour, cfg.warning_length_m(v_warn), cfg.warning_lateral_m, direction, k
        )
        bare = self._field(self.contour, cfg.stopping_distance_m(v_prot), 0.0, direction, k)
        return prot, warn, bare, v_prot, direction != 0

    def _field(
        self, contour: Contour, length_m: float, lateral_m: float, direction: int, k: float
    ) -> FloatArray:
        """`swept_field`, remembered to the millimetre: cruising or standing, a vehicle asks
        for the same fields scan after scan."""
        key = (
            round(contour.x_rear_m, 3),
            round(contour.x_front_m, 3),
            round(contour.half_width_m, 3),
            round(length_m, 3),
            round(lateral_m, 3),
            float(direction),
            round(k, 3),
        )
        poly = self._field_cache.get(key)
        if poly is None:
            if len(self._field_cache) > 512:
                self._field_cache.clear()
            poly = swept_field(Contour(key[0], key[1], key[2]), key[3], key[4], direction, key[6])
            self._field_cache[key] = poly
        return poly

    def _scan(
        self, model: mujoco.MjModel, data: mujoco.MjData, t_s: float, drive: ForkliftDrive | None
    ) -> None:
        cfg = self.config
        hits_w, base, _ = self.scanners.scan(model, data)
        c, s = math.cos(base[2]), math.sin(base[2])
        d = hits_w - base[:2]
        hits_b = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
        # The contour now: the chassis and forks, grown to hold an arm reaching out (its tool
        # must keep the fields' distances too, not only the chassis).
        x0, x1, y1 = self.scanners.robot_extent(data, model, base)
        cx = self.contour
        contour = Contour(min(cx.x_rear_m, x0), max(cx.x_front_m, x1), max(cx.half_width_m, y1))
        self.contour_now = contour
        # Returns inside the chassis and forks are the vehicle and its load (the robot's own
        # geoms never return: the scanners drop them).
        outside = ~cx.contains(hits_b)
        hits_b, hits_w = hits_b[outside], hits_w[outside]
        prot_poly, warn_poly, bare_poly, v_prot, moving = self._fields(drive, contour)
        # Only returns that can matter go on: inside the warning field's bounding box (it
        # holds the others), under the arm, or near enough the arm to report as people.
        arm_xy = data.xpos[self._arm_body][:2]
        keep = np.hypot(*(hits_w - arm_xy).T) <= cfg.person_radius_m + PERSON_VIEW_M
        if len(warn_poly):
            lo, hi = warn_poly.min(axis=0), warn_poly.max(axis=0)
            keep |= np.all((hits_b >= lo) & (hits_b <= hi), axis=1)
        if moving:
            keep |= contour.contains(hits_b)
        hits_b, hits_w = hits_b[keep], hits_w[keep]
        # Unknown returns (people, unmapped things) against the full fields, from the grown
        # contour, and under the arm's overhang while moving; mapped ones (racks, walls, the
        # platform the arm reaches over) only against the chassis' bare stopping path.
        unknown = _rect_distance(hits_w, self._boxes) > cfg.static_tolerance_m
        under_arm = contour.contains(hits_b) if moving else np.zeros(len(hits_b), bool)
        in_prot = np.where(
            unknown,
            points_in_polygon(hits_b, prot_poly) | under_arm,
            points_in_polygon(hits_b, bare_poly),
        )
        in_warn = (unknown & points_in_polygon(hits_b, warn_poly)) | in_prot
        # People: returns the static map does not explain, and the camera's live tracks.
        persons = hits_w[unknown]
        tracks = self._live_tracks(t_s)
        if len(tracks):
            persons = np.vstack([persons, tracks[:, 1:3]])
        # Where the camera's tracks walk to: a person crossing from the side enters the swept
        # fields too late for the scanners alone (at 1.6 m/s towards a vehicle at 1 m/s the
        # warning field saw a walker 0.35 m off the arm); one whose track leads into the
        # warning field within the stopping time plus warning_time_s slows the vehicle.
        heading_in = (
            moving and len(warn_poly) and self._track_heading_in(tracks, base, warn_poly, v_prot)
        )
        nearest = float(np.min(np.hypot(*(persons - arm_xy).T))) if len(persons) else None
        person = nearest is not None and nearest <= cfg.person_radius_m
        self._pending.append(
            (
                t_s + cfg.brake_latency_s,
                bool(in_prot.any()),
                bool(in_warn.any()) or bool(heading_in),
                person,
            )
        )
        reasons = []
        if in_prot.any():
            reasons.append(
                f"protective field: {int(in_prot.sum())} returns, nearest "
                f"{self._contour_gap(hits_b[in_prot]):.2f} m from the vehicle"
            )
        elif in_warn.any():
            reasons.append(
                f"warning field: {int(in_warn.sum())} returns, nearest "
                f"{self._contour_gap(hits_b[in_warn]):.2f} m from the vehicle"
            )
        elif heading_in:
            reasons.append("a camera track heads into the warning field")
        if person:
            reasons.append(
                f"person {nearest:.2f} m from the arm (radius {cfg.person_radius_m:.1f} m)"
            )
        self._last_scan = (
            base,
            prot_poly,
            warn_poly,
            _thin(hits_w[in_warn]),
            _thin(persons),
            nearest,
            tuple(reasons),
            v_prot,
            tracks,
        )
        self._status = self._with_latches(t_s)

    def _track_heading_in(
        self, tracks: FloatArray, base: FloatArray, warn_poly: FloatArray, v_m_s: float
    ) -> bool:
        """Whether a track (N×5: id, x, y, vx, vy), walked on at its velocity, enters the
        warning polygon (base frame) within the stopping time plus warning_time_s."""
        if not len(tracks):
            return False
        cfg = self.config
        horizon = cfg.reaction_s + abs(v_m_s) / cfg.brake_decel_m_s2 + cfg.warning_time_s
        taus = np.linspace(0.0, horizon, 9)
        pts = (tracks[:, None, 1:3] + tracks[:, None, 3:5] * taus[None, :, None]).reshape(-1, 2)
        c, s = math.cos(base[2]), math.sin(base[2])
        d = pts - base[:2]
        pts_b = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
        return bool(points_in_polygon(pts_b, warn_poly).any())

    def _contour_gap(self, pts_b: FloatArray) -> float:
        cx = self.contour_now
        ex = np.maximum(np.maximum(cx.x_rear_m - pts_b[:, 0], pts_b[:, 0] - cx.x_front_m), 0.0)
        ey = np.maximum(np.abs(pts_b[:, 1]) - cx.half_width_m, 0.0)
        return float(np.min(np.hypot(ex, ey)))

    def _with_latches(self, t_s: float) -> SafetyStatus:
        scan = getattr(self, "_last_scan", None)
        if scan is None:
            base, prot, warn, intr, persons, nearest, reasons, v, tracks = (
                np.zeros(3),
                _EMPTY,
                _EMPTY,
                _EMPTY,
                _EMPTY,
                None,
                (),
                0.0,
                np.zeros((0, 5)),
            )
        else:
            base, prot, warn, intr, persons, nearest, reasons, v, tracks = scan
        why: tuple[str, ...] = tuple(reasons)
        if not why and self.state != "clear":
            why = (f"{self.state}: waiting {self.config.clear_time_s:.1f} s of clear fields",)
        return SafetyStatus.build(
            t_s=float(t_s),
            state=self.state,
            speed_cap_m_s=self.speed_cap_m_s,
            arm=self.arm_limits,
            base_pose=base,
            protective_field=prot,
            warning_field=warn,
            intrusions_world=intr,
            persons_world=persons,
            nearest_person_m=nearest,
            reasons=why,
            seq=self._seq,
            protective_stops=self._stops,
            stopped_since_s=self._stopped_since,
            field_speed_m_s=float(v),
            tracks=tracks,
        )
