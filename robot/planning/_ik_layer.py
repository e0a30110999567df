"""Layer 1: many IK solutions per pose, ranked by utility; the straight C-space path to the best.

The paper uses IK-fast's closed-form solution set; we get a set the numerical way: damped
least squares from many seeds at once (the chain is batched, so 16 seeds cost about what one
does in a Python loop), de-duplicated, filtered by exact collision checks and ranked in a
priority queue by a utility: manipulability, C-space distance from the start, joint-limit margin
and obstacle proximity.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from .._ik import pose_error
from .._spatial import FloatArray
from ._chain import rotvec_batch
from ._collision import PlanningScene


@dataclass(frozen=True)
class UtilityWeights:
    """Weights of the IK utility F_IK (higher is better)."""

    manipulability: float = 1.0  # per unit of sqrt(det(J Jᵀ)) / 0.05
    distance: float = 0.5  # per rad of C-space distance from the start
    limit_margin: float = 1.0  # per unit of the smallest normalised margin to a joint limit
    clearance: float = 2.0  # per m of obstacle clearance, counted up to 0.1 m


@dataclass(frozen=True)
class IKCandidate:
    q_arm_rad: FloatArray
    utility: float
    manipulability: float
    clearance_m: float


def batch_ik(
    scene: PlanningScene,
    T_world_target: FloatArray,
    seeds: FloatArray,
    *,
    pos_tol_m: float = 1e-4,
    rot_tol_rad: float = 1e-3,
    max_iterations: int = 25,
    damping: float = 0.1,
    give_up_after: int = 10,
) -> tuple[FloatArray, FloatArray]:
    """Damped least squares from every seed at once; returns (Q (B, 7), converged (B,))."""
    lo, hi = scene.q_lower, scene.q_upper
    Q = np.clip(np.array(seeds, dtype=float), lo, hi)
    B = len(Q)
    done = np.zeros(B, dtype=bool)
    ok_all = np.zeros(B, dtype=bool)
    lam2 = damping**2 * np.eye(6)
    for it in range(max_iterations):
        act = np.nonzero(~done)[0]
        if len(act) == 0:
            break
        T, J = scene.chain.ee_jacobian(Q[act])
        e = np.empty((len(act), 6))
        e[:, :3] = T_world_target[:3, 3] - T[:, :3, 3]
        R_err = T_world_target[:3, :3] @ np.swapaxes(T[:, :3, :3], 1, 2)
        e[:, 3:] = rotvec_batch(R_err)
        pos = np.linalg.norm(e[:, :3], axis=1)
        rot = np.linalg.norm(e[:, 3:], axis=1)
        ok = (pos < pos_tol_m) & (rot < rot_tol_rad)
        done[act[ok]] = True
        # Seeds still far off after a while are stuck at limits or in a bad basin: drop them.
        go = ~ok & ((it < give_up_after) | (pos < 0.05))
        done[act[~ok & ~go]] = True
        ok_all[act[ok]] = True
        if not np.any(go):
            break
        a, Jg, eg = act[go], J[go], e[go]
        # Far from the target DLS overshoots: cap the Cartesian step.
        eg = eg * np.minimum(1.0, 0.3 / np.maximum(pos[go], 1e-9))[:, None]
        y = np.linalg.solve(Jg @ np.swapaxes(Jg, 1, 2) + lam2, eg[..., None])
        Q[a] = np.clip(Q[a] + (np.swapaxes(Jg, 1, 2) @ y)[..., 0], lo, hi)
    return Q, ok_all


def manipulability(scene: PlanningScene, Q: FloatArray) -> FloatArray:
    _, J = scene.chain.ee_jacobian(Q)
    return np.sqrt(np.maximum(np.linalg.det(J @ np.swapaxes(J, 1, 2)), 0.0))


def limit_margin(scene: PlanningScene, Q: FloatArray) -> FloatArray:
    """Smallest distance to a joint limit as a fraction of that joint's half range (0..1)."""
    lo, hi = scene.q_lower, scene.q_upper
    half = (hi - lo) / 2
    return np.min(1.0 - np.abs(np.atleast_2d(Q) - (lo + hi) / 2) / half, axis=1)


def ik_solutions(
    scene: PlanningScene,
    T_world_target: FloatArray,
    q_start: FloatArray,
    rng: np.random.Generator,
    n_seeds: int = 24,
    weights: UtilityWeights | None = None,
    distinct_rad: float = 0.2,
) -> tuple[list[IKCandidate], int]:
    """Collision-free IK solutions ranked best first, and how many solutions IK found at all."""
    w = weights or UtilityWeights()
    seeds = np.vstack(
        [q_start, rng.uniform(scene.q_lower, scene.q_upper, (n_seeds - 1, scene.chain.n))]
    )
    Q, ok = batch_ik(scene, T_world_target, seeds)
    if not np.all(ok):
        # Near the workspace edge or a wrist limit the damped step crawls: seeds that ended
        # close get a second, less damped pass (far ones are dropped after 3 iterations).
        idx = np.flatnonzero(np.logical_not(ok))
        Q2, ok2 = batch_ik(scene, T_world_target, Q[idx], damping=0.03, give_up_after=3)
        Q[idx[ok2]], ok[idx[ok2]] = Q2[ok2], True
    sols: list[FloatArray] = []
    for q in Q[ok]:
        if all(np.max(np.abs(q - s)) > distinct_rad for s in sols):
            sols.append(q)
    n_found = len(sols)
    free = [q for q in sols if not scene.checker.in_collision(q)]
    if not free:
        return [], n_found
    F = np.array(free)
    man = manipulability(scene, F)
    clear = scene.sphere_distances(F, cutoff_m=0.1).min(axis=1)  # counted up to 0.1 m
    dist = np.linalg.norm(F - q_start, axis=1)
    util = (
        w.manipulability * man / 0.05
        - w.distance * dist
        + w.limit_margin * limit_margin(scene, F)
        + w.clearance * np.minimum(clear, 0.1)
    )
    # The paper's priority queue: pop in order of decreasing utility.
    heap = [(-float(u), i) for i, u in enumerate(util)]
    heapq.heapify(heap)
    out = []
    while heap:
        u, i = heapq.heappop(heap)
        out.append(IKCandidate(F[i], -u, float(man[i]), float(clear[i])))
    return out, n_found


def straight_path(q0: FloatArray, q1: FloatArray, max_step_rad: float) -> FloatArray:
    n = max(1, int(np.ceil(np.max(np.abs(q1 - q0)) / max_step_rad)))
    return q0 + (q1 - q0) * np.linspace(0.0, 1.0, n + 1)[:, None]


def check_straight(
    scene: PlanningScene,
    q0: FloatArray,
    q1: FloatArray,
    *,
    max_step_rad: float = 0.03,
    min_manipulability: float = 1e-3,
    constraint: object | None = None,
) -> str | None:
    """Why the straight path q0 → q1 is not usable (None when it is): samples at regular
    intervals checked for collision, joint limits, singularities and the pose constraint."""
    P = straight_path(q0, q1, max_step_rad)
    if np.any(scene.q_lower - 1e-9 > P) or np.any(scene.q_upper + 1e-9 < P):
        return "joint limits"
    if np.min(manipulability(scene, P)) < min_manipulability:
        return "passes near a singularity"
    if constraint is not None:
        err = constraint.error_rad(scene, P)  # type: ignore[attr-defined]
        if np.max(err) > constraint.tol_rad:  # type: ignore[attr-defined]
            return "violates the pose constraint"
    if not scene.checker.segment_free(q0, q1, max_step_rad):
        return "collides"
    return None


def pose_distance(T_a: FloatArray, T_b: FloatArray) -> tuple[float, float]:
    e = pose_error(T_a, T_b)
    return float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
