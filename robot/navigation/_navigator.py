"""The forklift's navigation loop on a World: localise, plan, track, detect pallets, dock.

A `Navigator` is stepped by its caller (a task leaf, once per behavior tick): `localise()`
folds in odometry every call and a lidar scan at the scanner's rate; `track()` runs the MPC at
its own rate (20 Hz of simulated time) on the localised pose and commands the drive. Planning
and detection are calls that return at once (they compute; simulated time waits).
Everything it does uses the robot's sensors; ground truth is read only into `truth` records
for benchmarks and judges.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Generator
from dataclasses import dataclass, field

import numpy as np

from .._errors import UnknownNameError
from .._spatial import FloatArray
from ._drive import FORK_LIFT_RANGE_M
from ._errors import NavigationError, StartBlockedError
from ._grid import OccupancyGrid, grid_from_boxes
from ._lattice import LatticeConfig, LatticePlanner
from ._localisation import Localiser, transform_points
from ._map import pallet_footprint, scene_extent, static_boxes
from ._mpc import MpcConfig, TrackingMpc
from ._pallet import PalletDetection, detect_pallet, fork_camera_points, insertion_pose
from ._planner import plan_reference
from ._smoothing import Reference, straight_reference
from ._status import NavStatus, TrackingSample, pose_tuple, thin_path
from ._vehicle import FORKLIFT, DriveState, ForkliftParams, check_pose

MAP_RESOLUTION_M = 0.05
# Curved routes: heading held stiffly (tight turns near racks); the straight docking stroke
# uses the default, whose soft heading lets the cross-track error converge within the
# horizon at a crawl.
ROUTE_MPC = MpcConfig(q_yaw=30.0)


@dataclass
class NavStats:
    """Compute times and (ground-truth) localisation errors, for benchmarks."""

    lattice_ms: list[float] = field(default_factory=list)
    optimise_ms: list[float] = field(default_factory=list)
    mpc_ms: list[float] = field(default_factory=list)
    loc_err_m: list[float] = field(default_factory=list)
    detect_ms: list[float] = field(default_factory=list)


class Navigator:
    """`publish`, when given, receives every new `NavStatus` (on the caller's thread; it must
    not block): how a task hands what the base plans and tracks to the console."""

    def __init__(
        self,
        world: object,
        params: ForkliftParams = FORKLIFT,
        publish: Callable[[NavStatus], None] | None = None,
    ) -> None:
        import mujoco

        self.world, self.params = world, params
        w = world
        model = w.mj_model  # type: ignore[attr-defined]
        data = w.clone_data()  # type: ignore[attr-defined]
        mujoco.mj_forward(model, data)
        self._boxes = static_boxes(model, data, (0.05, 2.0))
        self._extent = scene_extent(self._boxes, 0.3)
        self.map: OccupancyGrid = grid_from_boxes(self._boxes, self._extent, MAP_RESOLUTION_M)
        self.scene = w.scene_spec  # type: ignore[attr-defined]
        odo = w.read_sensor("odometry")  # type: ignore[attr-defined]
        # The robot starts where it was left (its odometry origin) to within ~10 cm / 3 deg.
        self.loc = Localiser(self.map, odo.pose, initial_sigma=(0.1, 0.1, math.radians(3.0)))
        self.loc.predict(odo)
        self._next_scan_t = -1.0
        self._next_mpc_t = -1.0
        self.mpc: TrackingMpc | None = None
        self.reference: Reference | None = None
        self._t0 = 0.0
        self.stats = NavStats()
        self.last_cmd = (0.0, 0.0)
        self.trace: list[tuple[float, float, float]] = []  # believed poses while tracking
        self.tracking_error_m: list[float] = []
        self.last_detection: PalletDetection | None = None  # the approach's, a dock's prior
        self._publish = publish
        self._planners: list[tuple[OccupancyGrid, LatticeConfig, LatticePlanner]] = []
        self.status = NavStatus(estimate=pose_tuple(self.loc.pose))

    # -- names ----------------------------------------------------------------------------------
    def zone_pose(self, name: str) -> FloatArray:
        zones = {z.name: z for z in self.scene.zones}
        if name not in zones:
            raise UnknownNameError("zone", name, zones)
        return np.array(zones[name].pose, dtype=float)

    # -- status -------------------------------------------------------------------------------
    def _set_status(self, **changes: object) -> None:
        self.status = self.status.with_(**changes)
        if self._publish is not None:
            self._publish(self.status)

    # -- localisation ------------------------------------------------------------------------
    def localise(self) -> None:
        w = self.world
        self.loc.predict(w.read_sensor("odometry"))  # type: ignore[attr-defined]
        now = w.now()  # type: ignore[attr-defined]
        if now >= self._next_scan_t:
            self._next_scan_t = now + 0.1
            self.loc.update(w.read_sensor("lidar"))  # type: ignore[attr-defined]
            true = w.true_base_pose()  # type: ignore[attr-defined]
            self.stats.loc_err_m.append(float(math.hypot(*(self.loc.pose[:2] - true[:2]))))
            # A scan's fix is news while standing; while tracking, the MPC step publishes it.
            if self.status.mode != "tracking":
                mode = "localising" if self.status.mode == "idle" else self.status.mode
                self._set_status(mode=mode, estimate=pose_tuple(self.loc.pose))

    @property
    def pose(self) -> FloatArray:
        return self.loc.pose.copy()

    # -- planning -------------------------------------------------------------------------------
    def planning_grid(self, pallets: list[tuple[FloatArray, float]] = ()) -> OccupancyGrid:  # type: ignore[assignment]
        """The static map plus pallet footprints ((pose, margin)) as obstacles."""
        extra = [pallet_footprint(_pose_T(p), m) for p, m in pallets]
        if not extra:
            return self.map
        return grid_from_boxes(self._boxes + extra, self._extent, MAP_RESOLUTION_M)

    def planner(
        self, grid: OccupancyGrid | None = None, clearance_m: float | None = None
    ) -> LatticePlanner:
        """The lattice planner of a grid, kept for the grids last used: its configuration
        space (an FFT per heading) and heuristic tables are the costly part of a query, and
        a task checks, plans and re-plans on the same grid."""
        g = grid or self.map
        cfg = LatticeConfig() if clearance_m is None else LatticeConfig(clearance_m=clearance_m)
        for i, (grid_i, cfg_i, planner) in enumerate(self._planners):
            if grid_i is g and cfg_i == cfg:
                self._planners.append(self._planners.pop(i))  # most recently used last
                return planner
        planner = LatticePlanner(g, self.params, cfg)
        self._planners.append((g, cfg, planner))
        del self._planners[:-3]
        return planner

    def check_goal(self, goal: FloatArray, grid: OccupancyGrid | None = None) -> FloatArray:
        return self.planner(grid).check_goal(goal)

    def plan(self, goal: FloatArray, grid: OccupancyGrid | None = None) -> Reference:
        """A reference from the believed pose to `goal` (NoPathError / NavigationError)."""
        start, goal = self.pose, check_pose(goal, "goal")
        try:
            planned = plan_reference(self.planner(grid), start, goal, self.params)
        except StartBlockedError:
            # Stopped close to something: leave it with no margin beyond the cell rounding.
            planned = plan_reference(self.planner(grid, 0.0), start, goal, self.params)
        self.stats.lattice_ms.append(planned.lattice_s * 1e3)
        self.stats.optimise_ms.append(planned.optimise_s * 1e3)
        return planned.reference

    def straight(self, goal: FloatArray, speed_m_s: float) -> Reference:
        return straight_reference(self.pose, goal, speed_m_s, self.params)

    # -- tracking -------------------------------------------------------------------------------
    def follow(self, reference: Reference, config: MpcConfig | None = None) -> None:
        self.reference = reference
        self.mpc = TrackingMpc(reference, self.params, config or MpcConfig())
        self._t0 = self.world.now()  # type: ignore[attr-defined]
        self._next_mpc_t = -1.0
        self._set_status(
            mode="tracking",
            goal=pose_tuple(reference.poses[-1]),
            path_xy=thin_path(reference.poses),
            path_rev=self.status.path_rev + 1,
        )

    def track(self, settle_s: float = 4.0, tol_m: float = 0.005) -> str:
        """One control step: 'running', 'done' (at the end within `tol_m`, or settled as
        well as it will) or 'lost' (more than 0.5 m off the reference)."""
        if self.mpc is None or self.reference is None:
            raise NavigationError("track() before follow(): no reference to track")
        w = self.world
        now = w.now()  # type: ignore[attr-defined]
        t = now - self._t0
        if now >= self._next_mpc_t:
            self._next_mpc_t = now + self.mpc.config.dt_s - 1e-9
            odo = w.read_sensor("odometry")  # type: ignore[attr-defined]
            cmd = self.mpc.command(t, self.loc.pose, DriveState(odo.speed_m_s, odo.steer_rad))
            self.stats.mpc_ms.append(cmd.solve_s * 1e3)
            if not cmd.ok:
                w.drive_base(0.0, odo.steer_rad)  # type: ignore[attr-defined]
                self._set_status(mode="lost")
                return "lost"
            w.drive_base(cmd.speed_m_s, cmd.steer_rad)  # type: ignore[attr-defined]
            self.last_cmd = (cmd.speed_m_s, cmd.steer_rad)
            err = math.hypot(cmd.error_along_m, cmd.error_cross_m)
            self.tracking_error_m.append(err)
            self.trace.append(tuple(self.loc.pose))
            sample = TrackingSample(now, cmd.error_along_m, cmd.error_cross_m, cmd.error_yaw_rad)
            self._set_status(estimate=pose_tuple(self.loc.pose), tracking=sample)
            if err > 0.5:
                w.drive_base(0.0, odo.steer_rad)  # type: ignore[attr-defined]
                self._set_status(mode="lost")
                return "lost"
            end = t >= self.reference.duration_s
            if end and (err <= tol_m or t >= self.reference.duration_s + settle_s):
                w.drive_base(0.0, cmd.steer_rad)  # type: ignore[attr-defined]
                self._set_status(mode="arrived")
                return "done"
        return "running"

    def halt(self) -> None:
        odo = self.world.read_sensor("odometry")  # type: ignore[attr-defined]
        self.world.drive_base(0.0, odo.steer_rad)  # type: ignore[attr-defined]
        if self.status.mode == "tracking":
            self._set_status(mode="stopped")

    # -- pallets --------------------------------------------------------------------------------
    def detect_pallet(self, prior: FloatArray) -> PalletDetection | None:
        """The pallet near `prior` in the map frame, from the fork camera and the belief."""
        t0 = time.perf_counter()
        pts = fork_camera_points(self.world)
        ok = np.all(np.isfinite(pts), axis=1)
        pts = pts[ok]
        world_pts = np.column_stack([transform_points(self.loc.pose, pts[:, :2]), pts[:, 2]])
        det = detect_pallet(world_pts, prior, level_floor=True)
        self.stats.detect_ms.append((time.perf_counter() - t0) * 1e3)
        if det is not None:
            self._set_status(detection=(pose_tuple(det.pose), bool(det.usable)))
        return det

    def set_lift(self, height_m: float) -> None:
        lo, hi = FORK_LIFT_RANGE_M
        self.world.set_fork_lift(min(max(height_m, lo), hi))  # type: ignore[attr-defined]


def _pose_T(pose: FloatArray) -> FloatArray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[0, 3], T[1, 3] = pose[0], pose[1]
    return T


def pre_dock_pose(insertion: FloatArray, standoff_m: float = 1.6) -> FloatArray:
    """The pose `standoff_m` out from the insertion pose along the pallet's axis."""
    x, y, yaw = insertion
    return np.array([x + standoff_m * math.cos(yaw), y + standoff_m * math.sin(yaw), yaw])


def expected_pose(world: object, body: str) -> FloatArray:
    """A floor object's nominal pose (x, y, yaw) as the scene's MJCF places it: the prior a
    warehouse system has (the pallet was put down there, give or take)."""
    import mujoco

    m = world.mj_model  # type: ignore[attr-defined]
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)
    if b < 0:
        raise UnknownNameError("body", body, [m.body(i).name for i in range(m.nbody)])
    w, _, _, z = m.body_quat[b]
    return np.array([m.body_pos[b][0], m.body_pos[b][1], 2.0 * math.atan2(z, w)])


@dataclass
class DockOutcome:
    ok: bool
    reason: str = ""
    detail: str = ""
    detection: PalletDetection | None = None
    replanned: bool = False


class PalletApproach:
    """The approach to a pallet expected at `prior` in steps a task schedules apart: route
    planning (`plan_to_staging`, `plan_to_pre_dock`: blocking compute, for a worker leaf)
    and driving (`drive_to_staging`, `drive_to_pre_dock`: generators yielding once per tick).

    First to a staging pose `staging_m` out on the expected pallet's axis: the fork camera
    sees the pallet on the way (and standing there, if it has not yet), and the last leg onto
    the detected pallet's pre-dock pose (`standoff_m` out) has room to turn. The last
    confident detection ends up in `nav.last_detection` (the docking's prior)."""

    MARGIN_M = 0.35  # the prior's uncertainty (+-0.3 m) and a little

    def __init__(
        self,
        nav: Navigator,
        prior: FloatArray,
        others: list[FloatArray],
        standoff_m: float = 2.0,
        staging_m: float = 3.0,
    ) -> None:
        self.nav, self.prior, self.others = nav, np.asarray(prior, dtype=float), others
        self.standoff_m, self.staging_m = standoff_m, staging_m
        self.reference: Reference | None = None
        self.confident: PalletDetection | None = None
        self.goal = pre_dock_pose(insertion_pose(self.prior), staging_m)
        self._grid: OccupancyGrid | None = None

    def _others(self) -> list[tuple[FloatArray, float]]:
        return [(o, self.MARGIN_M) for o in self.others]

    def _plan(self, grid: OccupancyGrid) -> DockOutcome | None:
        try:
            self.reference = self.nav.plan(self.goal, grid)
        except NavigationError as exc:
            return DockOutcome(False, getattr(exc, "reason", "unreachable"), str(exc))
        return None

    def plan_to_staging(self) -> DockOutcome | None:
        """Plan to the staging pose around the pallets' expected poses; None when planned."""
        self.confident = None
        self.goal = pre_dock_pose(insertion_pose(self.prior), self.staging_m)
        return self._plan(self.nav.planning_grid([(self.prior, self.MARGIN_M), *self._others()]))

    def drive_to_staging(self) -> Generator[None, None, DockOutcome]:
        """Drive the staging route, detecting the pallet on the way (two agreeing usable
        looks make it confident) and, if not yet, standing at the end; `not_found` when no
        look there is usable."""
        nav = self.nav
        if self.reference is None:
            raise NavigationError("drive_to_staging() before plan_to_staging()")
        nav.follow(self.reference, ROUTE_MPC)
        last: PalletDetection | None = None
        next_detect = 0.0
        while True:
            nav.localise()
            status = nav.track()
            if status == "lost":
                return DockOutcome(False, "lost", "the base left its reference by more than 0.5 m")
            if status == "done":
                break
            now = nav.world.now()  # type: ignore[attr-defined]
            near = math.hypot(*(nav.pose[:2] - self.goal[:2])) < 3.0
            if self.confident is None and near and now >= next_detect:
                next_detect = now + 0.5
                det = nav.detect_pallet(self.prior)
                if det is not None and det.usable:
                    if last is not None and _agree(last.pose, det.pose):
                        # Confident on the way: the last leg is planned onto it from rest at
                        # the staging pose (re-planning wherever the vehicle happened to be
                        # failed near racks).
                        self.confident = det
                    last = det
                else:
                    last = None
            yield
        det = self.confident
        for _ in range(0 if det is not None else 4):  # not yet: look while standing
            for _ in range(10):
                nav.localise()
                yield
            det = nav.detect_pallet(self.prior)
            if det is not None and det.usable:
                break
        if det is None or not det.usable:
            return DockOutcome(
                False, "not_found", "no confident pallet detection from the staging pose"
            )
        self.confident = det
        self.goal = pre_dock_pose(det.insertion_pose(), self.standoff_m)
        self._grid = nav.planning_grid([(det.pose, 0.05), *self._others()])
        return DockOutcome(True, detection=det)

    def plan_to_pre_dock(self) -> DockOutcome | None:
        """Plan (from where the base stands) to the detected pallet's pre-dock pose."""
        if self._grid is None:
            raise NavigationError("plan_to_pre_dock() before drive_to_staging() detected it")
        return self._plan(self._grid)

    def drive_to_pre_dock(self) -> Generator[None, None, DockOutcome]:
        """Drive the last leg; `off_target` when it ends wide of the pre-dock pose (a tight
        final turn missed it: plan again from there)."""
        nav = self.nav
        if self.reference is None:
            raise NavigationError("drive_to_pre_dock() before plan_to_pre_dock()")
        nav.follow(self.reference, ROUTE_MPC)
        while True:
            nav.localise()
            status = nav.track()
            if status == "lost":
                return DockOutcome(False, "lost", "the base left its reference by more than 0.5 m")
            if status == "done":
                break
            yield
        e = nav.pose - self.goal
        # Near is enough here: the straight docking stroke takes out what is left.
        if math.hypot(e[0], e[1]) > 0.15 or abs(_wrap(e[2])) > math.radians(7.0):
            return DockOutcome(
                False,
                "off_target",
                f"the base stopped {math.hypot(e[0], e[1]) * 100:.1f} cm / "
                f"{math.degrees(abs(_wrap(e[2]))):.1f} deg from the pre-dock pose",
            )
        nav.last_detection = self.confident
        return DockOutcome(True, detection=self.confident, replanned=True)


PRE_DOCK_TRIES = 4  # the last leg planned and driven again from where a miss left the base


def approach(
    nav: Navigator,
    prior: FloatArray,
    others: list[FloatArray],
    standoff_m: float = 2.0,
    staging_m: float = 3.0,
) -> Generator[None, None, DockOutcome]:
    """`PalletApproach`'s steps in one generator, planning inline (a task plans in a worker
    leaf instead). Yields once per tick; returns the outcome (with the confident detection)."""
    a = PalletApproach(nav, prior, others, standoff_m, staging_m)
    out = a.plan_to_staging()
    if out is not None:
        return out
    out = yield from a.drive_to_staging()
    if not out.ok:
        return out
    for _ in range(PRE_DOCK_TRIES):
        planned = a.plan_to_pre_dock()
        if planned is not None:
            return planned
        out = yield from a.drive_to_pre_dock()
        if out.ok or out.reason != "off_target":
            return out
    return out


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _agree(a: FloatArray, b: FloatArray) -> bool:
    return math.hypot(*(a[:2] - b[:2])) < 0.02 and abs(a[2] - b[2]) < math.radians(0.5)


def insert_forks(
    nav: Navigator, prior: FloatArray, lift_during_m: float = 0.015, speed_m_s: float = 0.2
) -> Generator[None, None, DockOutcome]:
    """At the pre-dock pose: detect the pallet (standing still), lower the forks to pocket
    height and drive them straight in to the insertion pose."""
    if nav.last_detection is not None:  # the approach's detection: a far better prior
        prior = nav.last_detection.pose
    dets = []
    for _ in range(3):
        for _ in range(5):  # a few ticks between looks: new noise, a fresh lidar fix
            nav.localise()
            yield
        det = nav.detect_pallet(prior)
        if det is not None and det.usable:
            dets.append(det)
    if len(dets) < 2:
        return DockOutcome(False, "not_found", "no confident pallet detection at the pre-dock pose")
    poses = np.array([d.pose for d in dets])
    pallet = np.median(poses, axis=0)
    target = insertion_pose(pallet)
    nav.set_lift(lift_during_m)
    w = nav.world
    t_end = w.now() + 1.0  # type: ignore[attr-defined]
    while w.now() < t_end:  # type: ignore[attr-defined]
        nav.localise()
        yield
    nav.follow(nav.straight(target, speed_m_s))
    while True:
        nav.localise()
        status = nav.track(settle_s=3.0, tol_m=0.003)
        if status == "lost":
            return DockOutcome(False, "lost", "the forks left the docking line by more than 0.5 m")
        if status == "done":
            break
        yield
    return DockOutcome(True, detection=dets[-1])


def lift(
    nav: Navigator, height_m: float = 0.12, wait_s: float = 1.5
) -> Generator[None, None, None]:
    nav.set_lift(height_m)
    t_end = nav.world.now() + wait_s  # type: ignore[attr-defined]
    while nav.world.now() < t_end:  # type: ignore[attr-defined]
        nav.localise()
        yield
