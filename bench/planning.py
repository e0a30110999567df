"""Planning benchmark: a fixed suite of seeded table-top queries through the three-layer hierarchy.

Queries per world seed: free-space moves above the table, low moves between objects (around
obstacles) and constrained upright carries (tool z within 10° of straight down). One JSON
object per query, then a summary line with solved_rate, median_ms, p95_ms, ik_ms_median (per
IK solution) and each layer's share of solves. When `import ompl` works, OMPL's RRTConnect
runs the same queries (start and goal configurations, same MuJoCo collision checker, the
constraint folded into its validity check) in the same run: ompl_ratio = OMPL median / ours.

    .venv/bin/python bench/planning.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from robot import World, make_transform
from robot.planning import AxisConstraint, Planner, SeedRanking, ik_solutions

R_DOWN = np.diag([1.0, -1.0, -1.0])


def _down(p: np.ndarray, yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    return make_transform(Rz @ R_DOWN, p)


def _queries(
    world: World, rng: np.random.Generator, n_free: int, n_obst: int, n_con: int
) -> list[dict[str, Any]]:
    """Start configurations (from home via the planner) and goal poses for one world."""
    helper = Planner.from_world(world, seed_ranking=SeedRanking(persist=False), rng=1)
    home = world.home_configuration()
    objs = world.objects_info()

    def config_at(p: np.ndarray, yaw: float) -> np.ndarray | None:
        res = helper.plan(home, _down(p, yaw))
        return res.path[-1] if res.success else None

    def feasible(T: np.ndarray) -> bool:
        # The suite holds solvable queries only: some IK solution of the goal is collision-free
        # (a random pose can put the open fingers into a tall object).
        sols, _ = ik_solutions(helper.scene, T, home, np.random.default_rng(7), n_seeds=48)
        return bool(sols)

    out: list[dict[str, Any]] = []
    tries = 0
    while sum(q["kind"] == "free" for q in out) < n_free and tries < 50:
        tries += 1
        p = np.array([rng.uniform(0.4, 0.75), rng.uniform(-0.35, 0.35), rng.uniform(0.95, 1.1)])
        goal = _down(p, rng.uniform(-1, 1))
        if feasible(goal):
            out.append({"kind": "free", "start": home, "goal": goal})
    tries = 0
    while sum(q["kind"] == "obstacles" for q in out) < n_obst and tries < 50:
        tries += 1
        a, b = rng.choice(len(objs), 2, replace=False)
        za = objs[a].pos_m[2] + objs[a].size_m[2] / 2 + 0.15
        zb = objs[b].pos_m[2] + objs[b].size_m[2] / 2 + 0.15
        q0 = config_at(np.array([*objs[a].pos_m[:2], za]), 0.0)
        if q0 is None:
            continue
        goal = _down(np.array([*objs[b].pos_m[:2], zb]), rng.uniform(-1, 1))
        if feasible(goal):  # the same rule as the free queries: a collision-free goal exists
            out.append({"kind": "obstacles", "start": q0, "goal": goal})
    tries = 0
    while sum(q["kind"] == "carry" for q in out) < n_con and tries < 50:
        tries += 1
        pa = np.array([rng.uniform(0.4, 0.7), rng.uniform(-0.3, 0.0), rng.uniform(0.95, 1.05)])
        pb = np.array([rng.uniform(0.4, 0.7), rng.uniform(0.05, 0.3), rng.uniform(0.95, 1.05)])
        q0 = config_at(pa, 0.0)
        if q0 is None:
            continue
        if feasible(_down(pb, 0.0)):
            out.append({"kind": "carry", "start": q0, "goal": _down(pb, 0.0), "constrained": True})
    return out


def _ompl_solve(
    planner: Planner, q0: np.ndarray, q1: np.ndarray, con: AxisConstraint | None
) -> tuple[bool, float]:
    from ompl import base as ob
    from ompl import geometric as og

    sc = planner.scene
    space = ob.RealVectorStateSpace(7)
    bounds = ob.RealVectorBounds(7)
    for i in range(7):
        bounds.setLow(i, float(sc.q_lower[i]))
        bounds.setHigh(i, float(sc.q_upper[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def valid(s: Any) -> bool:
        q = np.array([s[i] for i in range(7)])
        if con is not None and con.error_rad(sc, q)[0] > con.tol_rad:
            return False
        return not sc.checker.in_collision(q)

    ss.setStateValidityChecker(valid)
    # Same edge resolution as ours: 0.03 rad of the largest joint ≈ this fraction of the extent.
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.03 / space.getMaximumExtent())
    start, goal = space.allocState(), space.allocState()
    # copyFromReals segfaults in OMPL 2.0.1's bindings (FACTS): assign the slice.
    start[0:7] = [float(v) for v in q0]
    goal[0:7] = [float(v) for v in q1]
    ss.setStartAndGoalStates(start, goal)
    ss.setPlanner(og.RRTConnect(si))
    t = time.perf_counter()
    solved = ss.solve(2.0)
    ms = (time.perf_counter() - t) * 1e3
    return bool(solved) and ss.haveExactSolutionPath(), ms


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="one world, a handful of queries")
    args = ap.parse_args()
    worlds = [0] if args.quick else [0, 1, 2, 3, 4, 5]
    per = (2, 2, 1) if args.quick else (4, 4, 2)
    try:
        import ompl  # noqa: F401

        have_ompl = True
    except ImportError:
        have_ompl = False
    if have_ompl:
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_WARN)
    ranking_file = Path(tempfile.mkdtemp()) / "seed_ranking.json"
    ranking = SeedRanking(ranking_file)  # learned over the run, as a robot would
    rows: list[dict[str, Any]] = []
    for ws in worlds:
        world = World(seed=ws, realism="realistic", use_gl=False)
        rng = np.random.default_rng(100 + ws)
        queries = _queries(world, rng, *per)
        for qi, q in enumerate(queries):
            planner = Planner.from_world(world, seed_ranking=ranking, rng=qi)
            con = AxisConstraint(tol_rad=np.deg2rad(10.0)) if q.get("constrained") else None
            t = time.perf_counter()
            res = planner.plan(q["start"], q["goal"], con)
            ms = (time.perf_counter() - t) * 1e3
            row: dict[str, Any] = {
                "world_seed": ws,
                "query": qi,
                "kind": q["kind"],
                "solved": res.success,
                "layer": res.layer,
                "ms": round(ms, 3),
                "layer_ms": {k: round(v, 3) for k, v in res.time_ms.items()},
                "ik_solutions": res.ik_solutions,
                "ik_ms_per_solution": round(res.ik_ms / max(res.ik_solutions, 1), 4),
                "reason": res.reason,
            }
            if have_ompl and res.success:
                ok, oms = _ompl_solve(planner, q["start"], res.path[-1], con)
                row["ompl_solved"], row["ompl_ms"] = ok, round(oms, 3)
            rows.append(row)
            print(json.dumps(row))
    ms_all = np.array([r["ms"] for r in rows])
    solved = [r for r in rows if r["solved"]]
    summary: dict[str, Any] = {
        "summary": True,
        "queries": len(rows),
        "solved_rate": len(solved) / len(rows),
        "median_ms": float(np.median(ms_all)),
        "p95_ms": float(np.percentile(ms_all, 95)),
        "ik_ms_median": float(
            np.median([r["ik_ms_per_solution"] for r in rows if r["ik_solutions"]])
        ),
    }
    for layer in ("ik", "chomp", "rrt"):
        summary[f"share_{layer}"] = sum(r["layer"] == layer for r in solved) / max(len(solved), 1)
    for kind in ("free", "obstacles", "carry"):
        k = [r for r in rows if r["kind"] == kind]
        summary[f"solved_{kind}"] = f"{sum(r['solved'] for r in k)}/{len(k)}"
    if have_ompl:
        om = [r for r in rows if "ompl_ms" in r]
        summary["ompl_solved_rate"] = sum(r["ompl_solved"] for r in om) / max(len(om), 1)
        summary["ompl_median_ms"] = float(np.median([r["ompl_ms"] for r in om])) if om else None
        ours = float(np.median([r["ms"] for r in om])) if om else None
        summary["ompl_ratio"] = summary["ompl_median_ms"] / ours if om and ours else None
        # OMPL is handed our goal configuration; with the goal IK it would also need:
        with_ik = [r["ompl_ms"] + r["layer_ms"].get("ik", 0.0) for r in om if r["layer"] != "ik"]
        with_ik += [
            r["ompl_ms"] + r["ik_ms_per_solution"] * r["ik_solutions"]
            for r in om
            if r["layer"] == "ik"
        ]
        summary["ompl_plus_goal_ik_ratio"] = (
            float(np.median(with_ik)) / ours if om and ours else None
        )
    else:
        summary["ompl_ratio"] = None
        summary["ompl_note"] = "ompl not importable: pip install ompl"
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
