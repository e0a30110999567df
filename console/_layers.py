"""Overlay layers with visibility toggles: point cloud, localised objects, planned trajectory,
grasp envelopes, coordinate frames, camera frustums and the forklift's safety fields."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import viser

from ._safety import COLOURS, safety_overlay

LAYERS = (
    "point_cloud",
    "clusters",
    "objects",
    "trajectory",
    "envelopes",
    "frames",
    "cameras",
    "safety",
)
MAX_CLOUD_POINTS = 8000  # a 50k cloud every frame starves viser's sender (FACTS.md)
# Line widths in screen pixels. viser's `thickness` defaults to *world* units: the 3.0 once
# passed here drew 3 m wide ribbons, the "pink surface" that covered the view (issue 21).
PATH_WIDTH_PX = 3.0
WIRE_WIDTH_PX = 2.0
WAYPOINT_SIZE_M = 0.012


def downsample(points: np.ndarray, max_points: int, rng: np.random.Generator) -> np.ndarray:
    if len(points) <= max_points:
        return points
    return points[rng.choice(len(points), max_points, replace=False)]


class Layers:
    """Each layer is a scene subtree `/layers/<name>` and a checkbox in the viser panel."""

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self._rng = np.random.default_rng(0)
        self._visible = {name: name != "frames" for name in LAYERS}
        self._roots = {
            n: server.scene.add_frame(f"/layers/{n}", show_axes=False, visible=self._visible[n])
            for n in LAYERS
        }
        with server.gui.add_folder("Layers"):
            for name in LAYERS:
                box = server.gui.add_checkbox(name.replace("_", " "), self._visible[name])
                box.on_update(self._toggle(name, box))
        self._handles: dict[str, list[Any]] = {n: [] for n in LAYERS}
        # What each layer last drew: the feeder re-sends overlays at 2 Hz, and re-creating
        # unchanged nodes made them flicker (a frame without them) and cost messages.
        self._drawn: dict[str, bytes] = {}
        self._cameras: dict[str, Any] = {}

    def _toggle(self, name: str, box: Any) -> Any:
        def cb(_: Any) -> None:
            self._visible[name] = bool(box.value)
            self._roots[name].visible = bool(box.value)

        return cb

    def visible(self, name: str) -> bool:
        return self._visible[name]

    def clear(self, name: str) -> None:
        """Remove everything drawn in a layer."""
        self._clear(name)

    def _clear(self, name: str) -> None:
        for h in self._handles[name]:
            h.remove()
        self._handles[name] = []
        self._drawn.pop(name, None)
        if name == "cameras":
            self._cameras.clear()

    def _unchanged(self, name: str, key: bytes) -> bool:
        """True if the layer already shows exactly this; else remember it as drawn next."""
        if self._drawn.get(name) == key:
            return True
        self._clear(name)
        self._drawn[name] = key
        return False

    def set_point_cloud(
        self, points_world_m: np.ndarray, colour: tuple[int, int, int] = (80, 200, 255)
    ) -> None:
        pts = downsample(np.asarray(points_world_m, dtype=np.float32), MAX_CLOUD_POINTS, self._rng)
        self._clear("point_cloud")
        self._handles["point_cloud"].append(
            self.server.scene.add_point_cloud(
                "/layers/point_cloud/cloud", pts, colour, point_size=0.006, precision="float16"
            )
        )

    def set_clusters(self, clusters: list[dict[str, Any]]) -> None:
        """Perception candidates: {points: [[x, y, z], ...], verified: bool}, one colour each."""
        if self._unchanged("clusters", json.dumps(clusters, default=list).encode()):
            return
        for i, c in enumerate(clusters):
            pts = np.asarray(c.get("points", []), dtype=np.float32)
            if len(pts) == 0:
                continue
            colour = (90, 230, 120) if c.get("verified") else (170, 170, 170)
            self._handles["clusters"].append(
                self.server.scene.add_point_cloud(
                    f"/layers/clusters/c{i}", pts, colour, point_size=0.008, precision="float16"
                )
            )

    def set_objects(self, objects: list[dict[str, Any]]) -> None:
        """Localised objects: {name, pose: {pos, quat_wxyz}, size: [x, y, z], score}."""
        if self._unchanged("objects", json.dumps(objects, sort_keys=True, default=list).encode()):
            return
        for o in objects:
            base = f"/layers/objects/{o['name']}"
            pose = o["pose"]
            self._handles["objects"].append(
                self.server.scene.add_box(
                    base,
                    (255, 210, 60),
                    tuple(o.get("size", (0.05, 0.05, 0.05))),
                    wireframe=True,
                    position=tuple(pose["pos"]),
                    wxyz=tuple(pose["quat_wxyz"]),
                )
            )
            label = f"{o['name']} {o.get('score', 0):.2f}" if "score" in o else o["name"]
            self._handles["objects"].append(
                self.server.scene.add_label(
                    f"{base}_label", label, position=tuple(np.add(pose["pos"], [0, 0, 0.08]))
                )
            )

    def set_trajectory(
        self, points_world_m: np.ndarray, colour: tuple[int, int, int] = (255, 90, 200)
    ) -> None:
        """The planned tool path: a thin polyline through its waypoints, and the waypoints."""
        p = np.asarray(points_world_m, dtype=np.float32)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"set_trajectory: expected N×3 points [m], got shape {p.shape}")
        if self._unchanged("trajectory", p.tobytes() + bytes(colour)):
            return
        p = p[np.isfinite(p).all(axis=1)]
        if len(p) < 2:
            return
        segs = np.stack([p[:-1], p[1:]], axis=1)
        scene = self.server.scene
        self._handles["trajectory"].append(
            scene.add_line_segments(
                "/layers/trajectory/path",
                segs,
                colour,
                thickness=PATH_WIDTH_PX,
                thickness_units="screen",
            )
        )
        self._handles["trajectory"].append(
            scene.add_point_cloud(
                "/layers/trajectory/waypoints",
                p,
                colour,
                point_size=WAYPOINT_SIZE_M,
                point_shape="circle",
            )
        )

    def set_safety(self, status: dict[str, Any]) -> None:
        """The safety layer's fields (warning yellow, protective red; full red in a stop),
        the returns it takes for people (magenta) and the intrusions (white)."""
        geo = safety_overlay(status)
        key = b"".join(k.encode() + v.tobytes() for k, v in geo.items())
        if self._unchanged("safety", key):
            return
        scene = self.server.scene
        for name, g in geo.items():
            if not len(g):
                continue
            handle: Any
            if g.ndim == 3:
                handle = scene.add_line_segments(
                    f"/layers/safety/{name}",
                    g,
                    COLOURS[name],
                    thickness=WIRE_WIDTH_PX,
                    thickness_units="screen",
                )
            else:
                handle = scene.add_point_cloud(
                    f"/layers/safety/{name}", g, COLOURS[name], point_size=0.04
                )
            self._handles["safety"].append(handle)

    def set_envelope(
        self, segments_world_m: np.ndarray, colour: tuple[int, int, int] = (120, 255, 120)
    ) -> None:
        """A grasp envelope drawn as wire segments (N×2×3)."""
        segs = np.asarray(segments_world_m, dtype=np.float32)
        if self._unchanged("envelopes", segs.tobytes() + bytes(colour)):
            return
        if len(segs):
            self._handles["envelopes"].append(
                self.server.scene.add_line_segments(
                    "/layers/envelopes/wire",
                    segs,
                    colour,
                    thickness=WIRE_WIDTH_PX,
                    thickness_units="screen",
                )
            )

    def set_frames(self, frames: dict[str, np.ndarray]) -> None:
        """Named coordinate frames (4×4 world transforms)."""
        from robot import matrix_to_quat_wxyz

        key = b"".join(n.encode() + np.asarray(T, dtype=float).tobytes() for n, T in frames.items())
        if self._unchanged("frames", key):
            return
        for name, T in frames.items():
            self._handles["frames"].append(
                self.server.scene.add_frame(
                    f"/layers/frames/{name}",
                    axes_length=0.08,
                    axes_radius=0.004,
                    position=tuple(T[:3, 3]),
                    wxyz=tuple(matrix_to_quat_wxyz(T[:3, :3])),
                )
            )

    def set_camera(
        self,
        name: str,
        T_world_cam: np.ndarray,
        fov_rad: float,
        aspect: float,
        image: np.ndarray | None = None,
    ) -> None:
        from robot import matrix_to_quat_wxyz

        # viser frustums look along +z; MuJoCo cameras along −z: flip about x.
        T = T_world_cam.copy()
        T[:3, 1:3] *= -1
        known = self._cameras.get(name)
        if known is not None and image is None:  # move it: re-adding made it flicker
            known.position = tuple(T[:3, 3])
            known.wxyz = tuple(matrix_to_quat_wxyz(T[:3, :3]))
            return
        if known is not None:
            known.remove()
            self._handles["cameras"].remove(known)
        handle = self.server.scene.add_camera_frustum(
            f"/layers/cameras/{name}",
            fov=fov_rad,
            aspect=aspect,
            scale=0.08,
            image=image,
            position=tuple(T[:3, 3]),
            wxyz=tuple(matrix_to_quat_wxyz(T[:3, :3])),
        )
        self._handles["cameras"].append(handle)
        self._cameras[name] = handle
