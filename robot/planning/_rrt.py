"""Layer 3: RRT-Connect (Kuffner & LaValle) with task-space-region pose constraints.

Two trees grow toward random samples and toward each other. With a constraint every
extension step is projected back onto the constraint manifold (Berenson's CBiRRT), so each
node, and the short straight steps between nodes, keep the tool axis within tolerance.
Shortcutting afterwards accepts only straight segments that keep the constraint and are free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._spatial import FloatArray
from ._collision import PlanningScene
from ._constraints import AxisConstraint


@dataclass(frozen=True)
class RRTParams:
    step_rad: float = 0.15  # largest joint change of one extension step (unconstrained)
    constrained_step_rad: float = 0.05
    max_samples: int = 3000
    goal_bias: float = 0.1
    shortcut_tries: int = 40
    check_step_rad: float = 0.03


@dataclass
class RRTOutcome:
    success: bool
    path: FloatArray
    samples: int
    reason: str = ""


class _Tree:
    def __init__(self, root: FloatArray) -> None:
        self.nodes = [root]
        self.parent = [-1]
        self._arr = root[None].copy()

    def add(self, q: FloatArray, parent: int) -> int:
        self.nodes.append(q)
        self.parent.append(parent)
        self._arr = np.vstack([self._arr, q])
        return len(self.nodes) - 1

    def nearest(self, q: FloatArray) -> int:
        return int(np.argmin(np.sum((self._arr - q) ** 2, axis=1)))

    def branch(self, i: int) -> list[FloatArray]:
        out = []
        while i >= 0:
            out.append(self.nodes[i])
            i = self.parent[i]
        return out


class RRTConnect:
    def __init__(
        self,
        scene: PlanningScene,
        rng: np.random.Generator,
        params: RRTParams | None = None,
        constraint: AxisConstraint | None = None,
    ) -> None:
        self.scene = scene
        self.rng = rng
        self.p = params or RRTParams()
        self.constraint = constraint

    # -- local steps ---------------------------------------------------------------------------
    def _valid_edge(self, a: FloatArray, b: FloatArray) -> bool:
        if self.constraint is not None:
            n = max(1, int(np.ceil(np.max(np.abs(b - a)) / self.p.check_step_rad)))
            P = a + (b - a) * np.linspace(0, 1, n + 1)[:, None]
            if np.max(self.constraint.error_rad(self.scene, P)) > self.constraint.tol_rad:
                return False
        return self.scene.checker.segment_free(a, b, self.p.check_step_rad)

    def _step(self, q_from: FloatArray, q_to: FloatArray) -> FloatArray | None:
        step = self.p.constrained_step_rad if self.constraint is not None else self.p.step_rad
        d = q_to - q_from
        big = np.max(np.abs(d))
        q = q_to.copy() if big <= step else q_from + d * (step / big)
        if self.constraint is not None:
            qp = self.constraint.project(self.scene, q)
            if qp is None or np.max(np.abs(qp - q_from)) > 3 * step:
                return None
            q = qp
        if not self._valid_edge(q_from, q):
            return None
        return q

    def _extend(self, tree: _Tree, q_target: FloatArray) -> tuple[int, bool]:
        """One step from the nearest node toward q_target: (new node or -1, reached)."""
        i = tree.nearest(q_target)
        q = self._step(tree.nodes[i], q_target)
        if q is None or np.max(np.abs(q - tree.nodes[i])) < 1e-6:
            return -1, False
        j = tree.add(q, i)
        return j, bool(np.max(np.abs(q - q_target)) < 1e-6)

    def _connect(self, tree: _Tree, q_target: FloatArray) -> tuple[int, bool]:
        last, reached = -1, False
        for _ in range(200):
            j, reached = self._extend(tree, q_target)
            if j < 0:
                break
            last = j
            if reached:
                break
        return last, reached

    # -- the planner -------------------------------------------------------------------------------
    def plan(self, q_start: FloatArray, goals: list[FloatArray]) -> RRTOutcome:
        lo, hi = self.scene.q_lower, self.scene.q_upper
        ta, tb = _Tree(np.asarray(q_start, dtype=float)), _Tree(np.asarray(goals[0], dtype=float))
        for g in goals[1:]:
            tb.add(np.asarray(g, dtype=float), -1)  # several goal roots (IK goal sampling)
        start_is_a = True
        for n in range(1, self.p.max_samples + 1):
            if self.rng.random() < self.p.goal_bias:
                q_rand = tb.nodes[int(self.rng.integers(len(tb.nodes)))]
            else:
                q_rand = self.rng.uniform(lo, hi)
            j, _ = self._extend(ta, q_rand)
            if j >= 0:
                k, reached = self._connect(tb, ta.nodes[j])
                if reached:
                    pa, pb = ta.branch(j), tb.branch(k)
                    path = pa[::-1] + pb[1:]
                    if not start_is_a:
                        path = path[::-1]
                    P = self.shortcut(np.array(path))
                    return RRTOutcome(True, P, n)
            ta, tb = tb, ta
            start_is_a = not start_is_a
        return RRTOutcome(False, np.array([q_start]), self.p.max_samples, "no connection found")

    def shortcut(self, path: FloatArray) -> FloatArray:
        P = list(path)
        for _ in range(self.p.shortcut_tries):
            if len(P) < 3:
                break
            i, j = sorted(self.rng.choice(len(P), 2, replace=False))
            if j - i < 2:
                continue
            if self._valid_edge(P[i], P[j]):
                P = P[: i + 1] + P[j:]
        return np.array(P)
