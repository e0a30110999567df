"""Human detection (APPLE II-B): reflective safety garments seen by an active-NIR camera,
ranged, gated to 1-20 m and the 100 deg field, and tracked with velocities.

- `ReflectiveCamera` renders a `ReflectiveFrame` (intensity where retro-reflective material
  shows bright under the camera's own illumination, and z-depth), GL-free by ray casting;
- `detect_people(frame)` → `PersonDetection`s (blob detection, depth ranging, gating);
- `PeopleTracker` → `Track`s (constant-velocity Kalman filter per track, gating, birth and
  death): id, world xy position, xy velocity, 4×4 covariance;
- `PeopleDetector(world)` puts them together on a World's safety camera (`observe()`);
- `visible_walkers` is the ground truth that scores it (walkers in coverage and in sight);
  `WalkerProximity` measures how close the robot came to people (geometry, contacts).
"""

from ._camera import (
    RETRO_GAIN,
    PinholeCamera,
    ReflectiveCamera,
    ReflectiveFrame,
)
from ._detect import (
    FIELD_OF_VIEW_RAD,
    MAX_RANGE_M,
    MIN_RANGE_M,
    DetectorConfig,
    PersonDetection,
    detect_people,
)
from ._system import SAFETY_CAMERA, PeopleDetector, PeopleObservation
from ._tracker import PeopleTracker, Track, TrackerConfig
from ._truth import SEPARATION_CAP_M, WalkerProximity, visible_walkers

__all__ = [
    "FIELD_OF_VIEW_RAD",
    "MAX_RANGE_M",
    "MIN_RANGE_M",
    "RETRO_GAIN",
    "SAFETY_CAMERA",
    "SEPARATION_CAP_M",
    "DetectorConfig",
    "PeopleDetector",
    "PeopleObservation",
    "PeopleTracker",
    "PersonDetection",
    "PinholeCamera",
    "ReflectiveCamera",
    "ReflectiveFrame",
    "Track",
    "TrackerConfig",
    "WalkerProximity",
    "detect_people",
    "visible_walkers",
]
