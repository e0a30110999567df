"""The safety overlay's geometry: a published safety status (`SafetyStatus.to_dict()`) as
world-frame line segments and points for the 3-D view (pure: no viser, testable)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

FIELD_Z_M = 0.03  # drawn just above the floor
COLOURS: dict[str, tuple[int, int, int]] = {
    "warning": (255, 200, 40),
    "protective": (255, 60, 50),
    "protective_stop": (255, 0, 0),  # the protective field while it holds the vehicle
    "persons": (230, 60, 230),
    "intrusions": (255, 255, 255),
}


def polygon_segments(poly_base: Any, base_pose: Any, z_m: float = FIELD_Z_M) -> np.ndarray:
    """A closed base-frame polygon (N×2) as world line segments (N×2×3); empty for none."""
    p = np.asarray(poly_base, dtype=float).reshape(-1, 2)
    if len(p) < 3:
        return np.zeros((0, 2, 3), dtype=np.float32)
    x0, y0, yaw = (float(v) for v in base_pose)
    c, s = math.cos(yaw), math.sin(yaw)
    w = np.column_stack([x0 + c * p[:, 0] - s * p[:, 1], y0 + s * p[:, 0] + c * p[:, 1]])
    w3 = np.column_stack([w, np.full(len(w), z_m)])
    return np.stack([w3, np.roll(w3, -1, axis=0)], axis=1).astype(np.float32)


def points_3d(xy: Any, z_m: float) -> np.ndarray:
    p = np.asarray(xy, dtype=float).reshape(-1, 2)
    return np.column_stack([p, np.full(len(p), z_m)]).astype(np.float32)


def safety_overlay(status: dict[str, Any]) -> dict[str, np.ndarray]:
    """Named geometry: `warning` and `protective` field outlines, `persons` and `intrusions`
    (points), each in the world frame; the protective outline is named `protective_stop` while
    a stop holds (drawn in full red)."""
    pose = status.get("base_pose", (0.0, 0.0, 0.0))
    fields = status.get("fields", {})
    stopped = status.get("state") == "protective_stop"
    return {
        "warning": polygon_segments(fields.get("warning", []), pose),
        "protective_stop" if stopped else "protective": polygon_segments(
            fields.get("protective", []), pose, FIELD_Z_M + 0.005
        ),
        "persons": points_3d(status.get("persons", []), 0.2),
        "intrusions": points_3d(status.get("intrusions", []), 0.21),
    }
