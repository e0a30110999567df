"""The mobile base as the console sees it: the `base` event (true pose, drive, the navigator's
status) and the static map (GET /api/map), built from the World and the running job."""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from robot import World
from robot.navigation import FORKLIFT, NavStatus, footprint_rectangles, pallet_footprint, static_map

BASE_PERIOD_S = 0.1  # `base` events, in wall time: 10 Hz draws a smooth trace and plot
# tasks.navigate_to.NAV_STATUS_KEY: where the navigation tasks put the navigator's status.
NAV_STATUS_KEY = "nav_status"


def has_base(world: World) -> bool:
    return world.base_drive is not None


class BaseFeed:
    """Builds `base` events; remembers the last job that navigated, so its path and the
    estimate stay on the map after it finished (until another job navigates or the scene
    is reset)."""

    def __init__(self) -> None:
        self._last: tuple[object, int, Any] | None = None  # (scene model, job id, blackboard)

    def event(self, world: World, job: Any | None) -> dict[str, Any] | None:
        """The `base` event's data, or None on a scene whose robot has no base."""
        if not has_base(world):
            return None
        model = world.mj_model
        if job is not None and job.ctx.blackboard.get(NAV_STATUS_KEY, None) is not None:
            self._last = (model, job.id, job.ctx.blackboard)
        last = self._last
        if last is not None and last[0] is not model:
            last = self._last = None
        return base_event(world, None if last is None else last[2], last and last[1])


def base_event(world: World, blackboard: Any | None, job_id: int | None) -> dict[str, Any]:
    """The `base` event's data: the true pose (the simulation's, as the 3-D view shows it), the
    drive's actual speed and steering, the fork lift, and a job's navigation status (mode,
    localised estimate, reference path, tracking error, pallet detection) or idle.
    Reads no sensor: a sensor read draws noise and would change the run."""
    drive = world.base_drive
    if drive is None:
        raise ValueError(f"scene {world.scene!r} has no mobile base")
    with world.lock:
        speed, steer = float(drive.state.speed_m_s), float(drive.state.steer_rad)
    pose = world.true_base_pose()
    status = blackboard.get(NAV_STATUS_KEY, None) if blackboard is not None else None
    if not isinstance(status, NavStatus):
        status = NavStatus()
    return {
        "scene": world.scene,
        "job_id": job_id,
        "pose": [float(v) for v in pose],
        "speed_m_s": speed,
        "steer_rad": steer,
        "fork_lift_m": world.true_fork_lift_m(),
        **status.to_dict(),
    }


def run_lengths(occupied: np.ndarray) -> list[int]:
    """Row-major run lengths of a boolean grid, starting with a (possibly empty) free run."""
    flat = np.asarray(occupied, dtype=bool).ravel()
    edges = np.flatnonzero(flat[1:] != flat[:-1]) + 1
    bounds = np.concatenate([[0], edges, [flat.size]])
    runs = np.diff(bounds).tolist()
    return [0, *runs] if flat.size and flat[0] else runs


class MapCache:
    """The static map of the World's current scene, built once per scene model (a reset to
    another scene or seed builds another model)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._model: object = None
        self._payload: dict[str, Any] | None = None

    def get(self, world: World) -> dict[str, Any]:
        model = world.mj_model
        with self._lock:
            if self._payload is None or self._model is not model:
                self._payload, self._model = _map_payload(world), model
            return self._payload


def _map_payload(world: World) -> dict[str, Any]:
    grid = static_map(world)
    ny, nx = grid.shape
    return {
        "scene": world.scene,
        "resolution_m": grid.resolution_m,
        "origin_xy_m": [float(v) for v in grid.origin_xy_m],
        "width": nx,
        "height": ny,
        "extent_m": [float(v) for v in grid.extent_m],
        "encoding": "rle",
        "runs": run_lengths(grid.occupied),
        # Body-frame rectangles (x_min, x_max, y_min, y_max) [m]: the base and its forks.
        "footprint_m": [[float(v) for v in r] for r in footprint_rectangles(FORKLIFT)],
        "pallet_half_xy_m": [float(v) for v in pallet_footprint(np.eye(4))[2:4]],
        "zones": [
            {
                "name": z.name,
                "pose": [float(v) for v in z.pose],
                "half_xy_m": [float(v) for v in z.half_xy_m],
            }
            for z in world.scene_spec.zones
        ],
    }
