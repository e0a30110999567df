"""Task-space-region pose constraints: keep a tool axis pointing along a world direction.

An upright carry keeps the held object's up axis vertical; with the palm-down grasps we use,
that is the tool z axis along world −z within a tolerance. Configurations are projected onto
the constraint manifold by iterating damped pseudo-inverse steps of the angular Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._spatial import FloatArray
from ._collision import PlanningScene
from ._errors import PlanningError


@dataclass(frozen=True)
class AxisConstraint:
    """The tool's `axis_tool` stays within `tol_rad` of `axis_world` (e.g. an upright carry)."""

    axis_world: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))
    axis_tool: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    tol_rad: float = np.deg2rad(5.0)

    def __post_init__(self) -> None:
        for name in ("axis_world", "axis_tool"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.linalg.norm(v) < 1e-9:
                raise PlanningError(f"{name} must be a finite non-zero 3-vector, got {v.tolist()}")
            object.__setattr__(self, name, v / np.linalg.norm(v))
        if not (np.isfinite(self.tol_rad) and 0 < self.tol_rad < np.pi):
            raise PlanningError(f"tol_rad must be in (0, pi), got {self.tol_rad}")

    def error_rad(self, scene: PlanningScene, Q: FloatArray) -> FloatArray:
        """Angle (B,) between the tool axis and the target direction at each configuration."""
        T = scene.chain.ee_pose(Q)
        v = T[:, :3, :3] @ self.axis_tool
        return np.arccos(np.clip(v @ self.axis_world, -1.0, 1.0))

    def project(
        self, scene: PlanningScene, q: FloatArray, max_iterations: int = 20
    ) -> FloatArray | None:
        """A nearby configuration within half the tolerance, or None when projection fails."""
        q = np.array(q, dtype=float)
        for _ in range(max_iterations):
            T, J = scene.chain.ee_jacobian(q)
            v = T[0, :3, :3] @ self.axis_tool
            r = np.cross(v, self.axis_world)  # rotation that turns v toward the target
            s = float(np.linalg.norm(r))
            ang = float(np.arctan2(s, v @ self.axis_world))
            if ang <= 0.5 * self.tol_rad:
                return q
            w = r / max(s, 1e-12) * ang
            Jw = J[0, 3:]
            dq = Jw.T @ np.linalg.solve(Jw @ Jw.T + 1e-4 * np.eye(3), w)
            q = np.clip(q + dq, scene.q_lower, scene.q_upper)
        return None
