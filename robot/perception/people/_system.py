"""The human detection system on a World: safety camera frame → detections → tracks.

`PeopleDetector(world)` owns the safety camera's renderer (its CameraSpec of role "safety",
`SAFETY_CAMERA` on APPLE) and a `PeopleTracker`; `observe()` takes one frame now and returns a
`PeopleObservation` (detections, confirmed tracks, the detection compute time). Call it at
the rate you want (APPLE's system ran at camera rate; 10 Hz of simulated time is plenty for
walking people). Noise draws come from the World's seed: the same seed, the same tracks.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..._seeds import derive_seed
from .._errors import PerceptionError
from ._camera import ReflectiveCamera, ReflectiveFrame
from ._detect import DetectorConfig, PersonDetection, detect_people
from ._tracker import PeopleTracker, Track, TrackerConfig

SAFETY_CAMERA = "safety_cam"


@dataclass(frozen=True)
class PeopleObservation:
    t_s: float
    detections: tuple[PersonDetection, ...]
    tracks: tuple[Track, ...]
    detection_ms: float  # wall time of render + blob detection (not tracking)

    def to_dict(self) -> dict[str, Any]:
        return {
            "t_s": self.t_s,
            "detections": [
                {
                    "pos_xy_m": d.pos_xy_m.tolist(),
                    "range_m": d.range_m,
                    "bearing_rad": d.bearing_rad,
                }
                for d in self.detections
            ],
            "tracks": [t.to_dict() for t in self.tracks],
        }


class PeopleDetector:
    """Human detection and tracking from a World's safety camera."""

    def __init__(
        self,
        world: object,
        camera: str | None = None,
        detector: DetectorConfig | None = None,
        tracker: TrackerConfig | None = None,
    ) -> None:
        spec = world.robot_spec  # type: ignore[attr-defined]
        cams = [c for c in spec.cameras if c.role == "safety"]
        if camera is None:
            if not cams:
                raise PerceptionError(
                    "bad_input", f"robot {spec.name!r} has no camera of role 'safety'"
                )
            cam = cams[0]
        else:
            cam = spec.camera(camera)
        rng = np.random.default_rng(derive_seed(world.seed, "people_camera"))  # type: ignore[attr-defined]
        self.camera = ReflectiveCamera(world, cam.name, cam.width, cam.height, rng)
        self.detector_config = detector or DetectorConfig()
        self.tracker = PeopleTracker(tracker)
        self.last_frame: ReflectiveFrame | None = None

    def observe(self) -> PeopleObservation:
        t0 = time.perf_counter()
        frame = self.camera.capture()
        dets = detect_people(frame, self.detector_config)
        ms = (time.perf_counter() - t0) * 1e3
        tracks = self.tracker.update(dets, frame.t_s)
        self.last_frame = frame
        return PeopleObservation(frame.t_s, tuple(dets), tuple(tracks), ms)
