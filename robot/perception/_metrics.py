"""Symmetry-aware pose errors against ground truth (tests, benchmark, task success checks).

Rotation error per object, by its symmetry in the model:
- ``ball``: a sphere about its centre — no rotation error is defined (always 0).
- ``maglite``, ``screwdriver``: bodies of revolution about body x (the long axis) — the
  angle between the estimated and true long axes (roll about the axis is unobservable).
- every other object has no symmetry its model shows — the full relative rotation angle.
Position error is between body origins, which lie on each symmetry axis or centre.
"""

from __future__ import annotations

import numpy as np

from .._spatial import FloatArray

SYMMETRY: dict[str, str] = {"ball": "sphere", "maglite": "axis_x", "screwdriver": "axis_x"}


def pose_errors(name: str, T_est: FloatArray, T_true: FloatArray) -> tuple[float, float]:
    """(position error [m], rotation error [rad]) of an estimate, per the object's symmetry."""
    pos = float(np.linalg.norm(T_est[:3, 3] - T_true[:3, 3]))
    kind = SYMMETRY.get(name)
    if kind == "sphere":
        return pos, 0.0
    if kind == "axis_x":
        c = float(np.clip(T_est[:3, 0] @ T_true[:3, 0], -1.0, 1.0))
        return pos, float(np.arccos(c))
    R = T_est[:3, :3].T @ T_true[:3, :3]
    return pos, float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)))
