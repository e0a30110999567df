"""APPLE's safety layer in the lowest layer (EN 1525-style scanner fields, ISO/TS 15066-style
arm limits), beside the e-stop latch: it caps and brakes the drive and limits the arm inside
the World's control step, whatever navigation or the behavior tree command.

Public surface: `SafetyConfig` (every constant, documented; `SafetyConfigError` on a bad one),
`SafetyLayer` (the World's hook), `PeopleMonitor` (the vest camera's
tracks fed to it at `camera_rate_hz`), `SafetyStatus` (its published snapshot; `SAFETY_STATES`),
the field geometry (`Contour`, `swept_field`, `points_in_polygon`), the scanners
(`SafetyScanners`, `Mount`, `corner_mounts`), and navigation's side (`SafetyPause`,
`resume_reference`).
"""

from ._config import DEFAULT_SAFETY, SafetyConfig, SafetyConfigError
from ._fields import Contour, points_in_polygon, swept_field, to_world
from ._layer import TRACK_TTL_S, SafetyLayer
from ._monitor import PeopleMonitor
from ._resume import CREEP_AFTER_S, CREEP_M_S, STOP_TIMEOUT_S, SafetyPause, resume_reference
from ._scanner import Mount, SafetyScanners, corner_mounts
from ._status import SAFETY_STATES, SafetyState, SafetyStatus

__all__ = [
    "CREEP_AFTER_S",
    "CREEP_M_S",
    "DEFAULT_SAFETY",
    "SAFETY_STATES",
    "STOP_TIMEOUT_S",
    "TRACK_TTL_S",
    "Contour",
    "Mount",
    "PeopleMonitor",
    "SafetyConfig",
    "SafetyConfigError",
    "SafetyLayer",
    "SafetyPause",
    "SafetyScanners",
    "SafetyState",
    "SafetyStatus",
    "corner_mounts",
    "points_in_polygon",
    "resume_reference",
    "swept_field",
    "to_world",
]
