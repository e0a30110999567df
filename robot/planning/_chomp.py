"""Layer 2: CHOMP, covariant trajectory optimisation (paper eqs. 1-4, Ratliff et al. 2009).

A trajectory is n interior waypoints ξ (n × 7) between fixed ends. Its cost (eq. 1) is a
weighted sum of a smoothness term (eqs. 2-3, ½ ξᵀAξ + ξᵀb + c with A = Kᵀ K from the
finite-difference matrix K), an obstacle term over the robot's spheres (c(d) of the signed
distance, weighted by each sphere's workspace speed) and workspace potentials (eq. 4). The
update is covariant: ξ ← ξ − (1/η) A⁻¹ ∇F, which smooths every step along the trajectory.
Everything is vectorised over waypoints × spheres × obstacles.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .._spatial import FloatArray
from ._chain import ChainFrames
from ._collision import PlanningScene, obstacle_cost
from ._errors import PlanningError


@dataclass(frozen=True)
class ChompParams:
    n_waypoints: int = 20  # interior waypoints
    max_iterations: int = 60
    step: float = 0.25  # 1/η of the covariant update
    w_smooth: float = 1.0
    w_obstacle: float = 20.0
    w_workspace: float = 200.0
    epsilon_m: float = 0.04  # obstacle cost reaches zero this far from a surface
    max_step_rad: float = 0.12  # largest joint change of one update
    check_every: int = 2  # exact collision check of the path every k iterations
    check_step_rad: float = 0.03

    def __post_init__(self) -> None:
        if self.n_waypoints < 2 or self.max_iterations < 1:
            raise PlanningError("CHOMP needs n_waypoints >= 2 and max_iterations >= 1")
        for name in ("step", "epsilon_m", "max_step_rad", "check_step_rad"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise PlanningError(f"ChompParams.{name} must be finite and > 0, got {v}")


@dataclass(frozen=True)
class WorkspaceBound:
    """Eq. 4 on the tool point: c(x) = (x − lower)² below `lower`, (x − upper)² above `upper`."""

    axis: int  # 0, 1, 2 = world x, y, z
    lower: float = -np.inf
    upper: float = np.inf

    def __post_init__(self) -> None:
        if self.axis not in (0, 1, 2):
            raise PlanningError(f"WorkspaceBound.axis must be 0, 1 or 2, got {self.axis}")
        if np.isnan(self.lower) or np.isnan(self.upper) or self.lower > self.upper:
            raise PlanningError(
                f"WorkspaceBound needs lower <= upper, got {self.lower}, {self.upper}"
            )


@dataclass(frozen=True)
class ChompCost:
    total: float
    smooth: float
    obstacle: float
    workspace: float


@dataclass
class ChompOutcome:
    success: bool
    path: FloatArray  # (n + 2, 7) including both ends
    iterations: int
    costs: list[float] = field(default_factory=list)
    reason: str = ""


class ChompProblem:
    """The CHOMP objective and its gradients for one pair of end configurations."""

    def __init__(
        self,
        scene: PlanningScene,
        q_start: FloatArray,
        q_goal: FloatArray,
        params: ChompParams | None = None,
        workspace: Sequence[WorkspaceBound] = (),
    ) -> None:
        self.scene = scene
        self.p = params or ChompParams()
        self.q_start = np.asarray(q_start, dtype=float)
        self.q_goal = np.asarray(q_goal, dtype=float)
        self.workspace = tuple(workspace)
        n = self.p.n_waypoints
        self.dt = 1.0 / (n + 1)
        # K: (n+1) × n first differences; e holds the fixed ends (eq. 2).
        K = np.eye(n + 1, n) - np.eye(n + 1, n, -1)
        e = np.zeros((n + 1, scene.chain.n))
        e[0] = -self.q_start
        e[n] = self.q_goal
        self.K, self.e = K, e
        self.A = (n + 1) * K.T @ K  # eq. 3's metric, positive definite (tridiagonal 2, −1)
        self.b = (n + 1) * K.T @ e
        self.A_inv = np.linalg.inv(self.A)

    # -- eq. 2/3: smoothness --------------------------------------------------------------------
    def smoothness(self, xi: FloatArray) -> tuple[float, FloatArray]:
        n = self.p.n_waypoints
        r = self.K @ xi + self.e
        return 0.5 * (n + 1) * float(np.sum(r * r)), self.A @ xi + self.b

    def full(self, xi: FloatArray) -> FloatArray:
        return np.vstack([self.q_start, xi, self.q_goal])

    # -- obstacle term ----------------------------------------------------------------------------
    def _sphere_costs(
        self, Q: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, ChainFrames]:
        sc = self.scene
        x, fr = sc.spheres.centers_world(sc.chain, Q)  # (T, S, 3)
        d, g = sc.env.distances(x, sc.spheres.radius_m, self.p.epsilon_m)
        c, dc = obstacle_cost(d, self.p.epsilon_m)
        return x, c.sum(-1), np.einsum("tso,tsoi->tsi", dc, g), fr

    def obstacle_static(self, xi: FloatArray) -> tuple[float, FloatArray]:
        """Σ_t Σ_s c(d(x_s(q_t))) Δt and its exact gradient Σ_s J_sᵀ ∇c (no speed weighting)."""
        x, c, gc, fr = self._sphere_costs(xi)
        J = self.scene.chain.point_jacobian(fr, x, self.scene.spheres.link)
        grad = np.einsum("tsij,tsi->tj", J, gc) * self.dt
        return float(c.sum() * self.dt), grad

    def obstacle(self, xi: FloatArray) -> tuple[float, FloatArray]:
        """Speed-weighted obstacle cost Σ c ‖ẋ‖ Δt and CHOMP's functional gradient.

        Per sphere: ‖ẋ‖ [(I − x̂′x̂′ᵀ) ∇c − c κ] with curvature κ = (I − x̂′x̂′ᵀ) ẍ / ‖ẋ‖², mapped
        to joints by the sphere's Jacobian. Projecting out the direction of travel keeps the
        obstacle from just slowing the trajectory down instead of moving it.
        """
        Q = self.full(xi)
        x, c, gc, fr = self._sphere_costs(Q)
        dt = self.dt
        xd = (x[2:] - x[:-2]) / (2 * dt)  # (n, S, 3) interior velocities
        xdd = (x[2:] - 2 * x[1:-1] + x[:-2]) / dt**2
        speed = np.linalg.norm(xd, axis=-1)
        xhat = xd / np.maximum(speed, 1e-9)[..., None]
        ci, gci = c[1:-1], gc[1:-1]
        proj_g = gci - np.sum(gci * xhat, -1)[..., None] * xhat
        kappa = (xdd - np.sum(xdd * xhat, -1)[..., None] * xhat) / np.maximum(speed, 1e-9)[
            ..., None
        ] ** 2
        f_x = speed[..., None] * (proj_g - ci[..., None] * kappa) * dt  # (n, S, 3)
        # The interior waypoints' frames.
        sub = ChainFrames(fr.T_world_link[1:-1], fr.axis_world[1:-1], fr.origin_world_m[1:-1])
        J = self.scene.chain.point_jacobian(sub, x[1:-1], self.scene.spheres.link)
        grad = np.einsum("tsij,tsi->tj", J, f_x)
        return float(np.sum(ci * speed) * dt), grad

    # -- eq. 4: workspace potentials on the tool point ------------------------------------------
    def workspace_cost(self, xi: FloatArray) -> tuple[float, FloatArray]:
        if not self.workspace:
            return 0.0, np.zeros_like(xi)
        T, J = self.scene.chain.ee_jacobian(xi)
        p = T[:, :3, 3]
        f, gp = 0.0, np.zeros_like(p)
        for wb in self.workspace:
            x = p[:, wb.axis]
            lo = np.minimum(x - wb.lower, 0.0) if np.isfinite(wb.lower) else np.zeros_like(x)
            hi = np.maximum(x - wb.upper, 0.0) if np.isfinite(wb.upper) else np.zeros_like(x)
            f += float(np.sum(lo**2 + hi**2))
            gp[:, wb.axis] += 2 * (lo + hi)
        return f * self.dt, np.einsum("tij,ti->tj", J[:, :3], gp) * self.dt

    # -- eq. 1 -------------------------------------------------------------------------------
    def cost(self, xi: FloatArray) -> ChompCost:
        fs, _ = self.smoothness(xi)
        fo, _ = self.obstacle(xi)
        fw, _ = self.workspace_cost(xi)
        p = self.p
        return ChompCost(p.w_smooth * fs + p.w_obstacle * fo + p.w_workspace * fw, fs, fo, fw)

    def gradient(self, xi: FloatArray) -> tuple[float, FloatArray]:
        p = self.p
        fs, gs = self.smoothness(xi)
        fo, go = self.obstacle(xi)
        fw, gw = self.workspace_cost(xi)
        total = p.w_smooth * fs + p.w_obstacle * fo + p.w_workspace * fw
        return total, p.w_smooth * gs + p.w_obstacle * go + p.w_workspace * gw

    def optimise(
        self, xi0: FloatArray, constraint: object | None = None, deadline_s: float | None = None
    ) -> ChompOutcome:
        """Covariant gradient descent until the path is collision-free (checked exactly), for
        at most max_iterations or until time.perf_counter() passes `deadline_s`."""
        p = self.p
        lo, hi = self.scene.q_lower, self.scene.q_upper
        xi = np.clip(np.asarray(xi0, dtype=float).copy(), lo, hi)
        costs: list[float] = []
        checker = self.scene.checker
        for it in range(1, p.max_iterations + 1):
            if deadline_s is not None and time.perf_counter() > deadline_s:
                return ChompOutcome(False, self.full(xi), it - 1, costs, "out of time")
            f, g = self.gradient(xi)
            costs.append(f)
            dxi = -p.step * (self.A_inv @ g)
            big = np.max(np.abs(dxi))
            if big > p.max_step_rad:
                dxi *= p.max_step_rad / big
            xi = np.clip(xi + dxi, lo, hi)
            if it % p.check_every == 0 or it == p.max_iterations:
                path = self.full(xi)
                ok = constraint is None or bool(
                    np.max(constraint.error_rad(self.scene, path)) <= constraint.tol_rad  # type: ignore[attr-defined]
                )
                if ok and checker.path_free(path, p.check_step_rad):
                    costs.append(self.gradient(xi)[0])
                    return ChompOutcome(True, path, it, costs)
        return ChompOutcome(False, self.full(xi), p.max_iterations, costs, "still in collision")


def resample(waypoints: FloatArray, n_interior: int) -> FloatArray:
    """n_interior points evenly spaced (by C-space arc length) along a polyline, ends excluded."""
    W = np.asarray(waypoints, dtype=float)
    seg = np.linalg.norm(np.diff(W, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(W[:1], n_interior, axis=0)
    t = np.linspace(0.0, s[-1], n_interior + 2)[1:-1]
    return np.stack([np.interp(t, s, W[:, j]) for j in range(W.shape[1])], axis=1)
