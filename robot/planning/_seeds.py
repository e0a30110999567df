"""Initial CHOMP trajectories and their order, learned as a greedy submodular sequence.

The paper (after Dey et al. 2012) orders a few seed trajectories so that each next one
maximises the marginal probability of success given that the ones before it failed. We keep
the outcome of every CHOMP query (which seeds were tried, which succeeded) per context in a
JSON file and rebuild the order greedily from those records, with a Laplace prior for seeds
never tried in a situation.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from .._spatial import FloatArray
from ._collision import PlanningScene
from ._errors import PlanningError
from ._ik_layer import batch_ik

DEFAULT_RANKING_PATH = Path("~/.cache/bartop/seed_ranking.json")
MAX_RECORDS = 500  # per context: the newest are kept
SEED_NAMES = ("straight", "raised", "via_home", "swing_left", "swing_right")


def seed_via_points(
    scene: PlanningScene, q0: FloatArray, q1: FloatArray, q_home: FloatArray | None
) -> dict[str, Callable[[], FloatArray]]:
    """Each seed as a lazily built polyline of configurations from q0 to q1."""
    mid = (q0 + q1) / 2

    def raised() -> FloatArray:
        # The tool halfway between the ends, 0.25 m higher, solved by IK from the C-space mid.
        T = scene.chain.ee_pose(np.vstack([q0, q1]))
        T_mid = T[1].copy()
        T_mid[:3, 3] = (T[0, :3, 3] + T[1, :3, 3]) / 2 + [0.0, 0.0, 0.25]
        Q, ok = batch_ik(scene, T_mid, mid[None], pos_tol_m=5e-3, rot_tol_rad=0.1)
        via = Q[0] if ok[0] else mid * np.array([1, 0.5, 1, 0.6, 1, 1, 1])
        return np.vstack([q0, via, q1])

    def swing(sign: float) -> Callable[[], FloatArray]:
        def f() -> FloatArray:
            via = mid.copy()
            via[0] += sign * 0.6
            via[1] *= 0.6  # lift the shoulder on the way round
            return np.vstack([q0, np.clip(via, scene.q_lower, scene.q_upper), q1])

        return f

    seeds: dict[str, Callable[[], FloatArray]] = {
        "straight": lambda: np.vstack([q0, q1]),
        "raised": raised,
        "swing_left": swing(1.0),
        "swing_right": swing(-1.0),
    }
    if q_home is not None:
        seeds["via_home"] = lambda: np.vstack([q0, q_home, q1])
    return seeds


def _score(live: list[dict[str, bool]], seed: str, names: Sequence[str]) -> tuple[float, int]:
    """Laplace-smoothed success rate of `seed` in the live records; ties keep the given order."""
    tried = [r[seed] for r in live if seed in r]
    return (sum(tried) + 1.0) / (len(tried) + 2.0), -list(names).index(seed)


class SeedRanking:
    """Recorded seed outcomes per context, persisted as JSON, and the greedy order they imply."""

    def __init__(self, path: str | os.PathLike[str] | None = None, persist: bool = True) -> None:
        self.path = (
            Path(path).expanduser() if path is not None else DEFAULT_RANKING_PATH.expanduser()
        )
        self.persist = persist
        self.records: dict[str, list[dict[str, bool]]] = {}
        self._load()

    def _load(self) -> None:
        if not self.path.exists():
            return
        try:
            raw = json.loads(self.path.read_text())
            recs = raw["records"]
            if not isinstance(recs, dict):
                raise TypeError("records must be an object")
            self.records = {
                str(k): [{str(s): bool(v) for s, v in r.items()} for r in rs]
                for k, rs in recs.items()
            }
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
            # A damaged cache must not stop the robot planning: start over, say why.
            self.records = {}
            self.load_error = f"ignored unreadable seed ranking {self.path}: {exc}"

    def save(self) -> None:
        if not self.persist:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump({"version": 1, "records": self.records}, f)
        os.replace(tmp, self.path)

    def record(self, context: str, outcomes: dict[str, bool]) -> None:
        """One query's outcome: the seeds tried in order and whether each succeeded."""
        if not outcomes:
            return
        recs = self.records.setdefault(context, [])
        recs.append(dict(outcomes))
        del recs[:-MAX_RECORDS]
        self.save()

    def order(self, context: str, names: Sequence[str]) -> list[str]:
        """Greedy submodular order: each next seed has the highest estimated success rate in
        the recorded queries where every seed chosen before it was tried and failed."""
        if len(set(names)) != len(names):
            raise PlanningError(f"seed names must be unique, got {list(names)}")
        recs = self.records.get(context, [])
        remaining = list(names)
        chosen: list[str] = []
        live = list(recs)
        while remaining:
            scores = {s: _score(live, s, names) for s in remaining}
            best = max(remaining, key=scores.__getitem__)
            chosen.append(best)
            remaining.remove(best)
            live = [r for r in live if r.get(best) is False]
        return chosen
