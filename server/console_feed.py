"""Feeds the viser scene from the World and the running job (the console thread's work)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from console import ConsoleScene
from robot import World

from .base_feed import NAV_STATUS_KEY

CLOUD_EVERY = 6  # of the 30 Hz steps: a 5 Hz point cloud
OVERLAY_EVERY = 15  # 2 Hz overlays from the job's blackboard
CAMERA_EVERY = 30  # 1 Hz camera frustums
NAV_PATH_Z_M = 0.02
NAV_COLOUR = (79, 209, 255)  # the map panel's path colour
SAFETY_EVERY = 3  # 10 Hz safety fields: they follow the vehicle's speed


class ConsoleFeeder:
    def __init__(self, console: ConsoleScene, world: World, active_job: Callable[[], Any]) -> None:
        self.console = console
        self.world = world
        self._active_job = active_job
        self._model = world.mj_model
        self._steps = 0

    def step(self) -> None:
        world, console = self.world, self.console
        if world.mj_model is not self._model:  # the scene was reset with other objects
            self._model = world.mj_model
            console.rebuild(world.geom_specs(), world.body_names())
        pos, quat = world.body_poses()
        console.update_poses(pos, quat)
        # A copy of a few hundred rows: cheap next to the poses, and sends nothing unless a
        # fixture recoloured a geom (the flashlight's lens on/off).
        console.update_colours(world.geom_rgba())
        self._steps += 1
        if console.clients == 0:
            return  # nobody is looking: skip the expensive layers
        layers = console.layers
        if self._steps % CLOUD_EVERY == 0 and layers.visible("point_cloud"):
            layers.set_point_cloud(world.point_cloud("tof", noisy=True, believed=True))
        if self._steps % CAMERA_EVERY == 0 and layers.visible("cameras"):
            assert world.cameras is not None
            for spec in world.cameras.specs:
                name = spec.name
                K = world.cameras.intrinsics(name)
                fov = 2.0 * float(np.arctan(0.5 * spec.height / K.f_px))
                layers.set_camera(
                    name, world.T_world_camera(name, believed=True), fov, spec.width / spec.height
                )
        if self._steps % SAFETY_EVERY == 0 and layers.visible("safety"):
            self._safety_overlay()
        if self._steps % OVERLAY_EVERY == 0:
            self._overlays()

    def _safety_overlay(self) -> None:
        """The forklift's safety fields and the people it sees (robots without: nothing)."""
        status = self.world.safety_status()
        if status is not None:
            self.console.layers.set_safety(status.to_dict())

    def _tool_path(self, path_arm: np.ndarray) -> np.ndarray:
        """Tool positions along a joint-space plan (the rest of the robot as it is now)."""
        s = self.world.state()
        q = s.q_rad
        out = []
        for q_arm in path_arm:
            q[:7] = q_arm
            out.append(self.world.robot.frame_pose(q)[:3, 3])
        return np.asarray(out)

    def _overlays(self) -> None:
        job = self._active_job()
        if job is None:
            return
        bb = job.ctx.blackboard
        layers = self.console.layers
        if "localized" in bb:
            objs = []
            sizes = {o.name: o.size_m for o in self.world.objects_info()}
            for name, loc in dict(bb["localized"]).items():
                entry = {"name": name, "pose": loc["pose"], "score": loc.get("score", 0.0)}
                if name in sizes:
                    entry["size"] = sizes[name].tolist()
                objs.append(entry)
            layers.set_objects(objs)
        if "candidates" in bb:
            layers.set_clusters(list(bb["candidates"]))
        if "planned_path_world" in bb:
            layers.set_trajectory(np.asarray(bb["planned_path_world"], dtype=float))
        elif "plan" in bb and getattr(bb["plan"], "success", False):
            layers.set_trajectory(self._tool_path(np.asarray(bb["plan"].path, dtype=float)))
        elif (nav := bb.get(NAV_STATUS_KEY, None)) is not None and len(nav.path_xy) >= 2:
            # The base's reference path on the floor (2 cm up: not z-fighting the floor); the
            # trajectory layer's thin line, so the same toggle hides it.
            xy = np.asarray(nav.path_xy, dtype=float)
            layers.set_trajectory(np.column_stack([xy, np.full(len(xy), NAV_PATH_Z_M)]), NAV_COLOUR)
        if "envelope_segments" in bb:
            layers.set_envelope(np.asarray(bb["envelope_segments"], dtype=float))
        frames = {}
        if "grasp_pose" in bb:
            frames["grasp"] = np.asarray(bb["grasp_pose"], dtype=float)
        frames["tool"] = self.world.true_ee_pose()
        layers.set_frames(frames)
