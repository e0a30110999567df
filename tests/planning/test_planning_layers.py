"""The three layers and the hierarchy: CHOMP removes collisions, RRT keeps constraints, order."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from robot import RobotError, World, make_transform
from robot.planning import (
    AxisConstraint,
    ChompParams,
    ChompProblem,
    Planner,
    PlannerConfig,
    PlanningError,
    RRTConnect,
    SeedRanking,
    WorkspaceBound,
    resample,
)

R_DOWN = np.diag([1.0, -1.0, -1.0])  # palm down, tool x along world x


def T_down(p: list[float]) -> np.ndarray:
    return make_transform(R_DOWN, np.array(p, dtype=float))


@pytest.fixture(scope="module")
def world() -> World:
    # Seed 3: FREE is reachable on a straight joint path, BLOCKED sweeps the hand through
    # objects (the layouts depend on the seed and on the objects' footprints).
    return World(seed=3, use_gl=False)


@pytest.fixture
def planner_factory(world: World, tmp_path: Path):
    def make(**kw: object) -> Planner:
        kw.setdefault("seed_ranking", SeedRanking(tmp_path / "ranking.json"))
        return Planner.from_world(world, **kw)

    return make


# A query whose straight C-space line sweeps the hand through objects on the table.
BLOCKED = [0.5, -0.4, 0.9]
FREE = [0.6, 0.0, 0.95]


def test_ik_layer_solves_free_space(world: World, planner_factory) -> None:
    res = planner_factory().plan(world.home_configuration(), T_down(FREE))
    assert res.success and res.layer == "ik" and res.attempts == []
    assert res.ik_solutions >= 2  # several IK solutions per pose, ranked
    T = Planner.from_world(world).scene.chain.ee_pose(res.path[-1])[0]
    assert np.linalg.norm(T[:3, 3] - FREE) < 1e-3


def test_chomp_decreases_its_objective_and_removes_the_collision(
    world: World, planner_factory
) -> None:
    pl = planner_factory()
    sc = pl.scene
    q0 = world.home_configuration()
    res = pl.plan(q0, T_down(BLOCKED))
    assert res.layer == "chomp" and res.attempts[0] == ("ik", "straight path collides")
    q1 = res.path[-1]
    assert not sc.checker.segment_free(q0, q1)  # the straight line collides
    prob = ChompProblem(
        sc, q0, q1, ChompParams(max_iterations=40), workspace=[WorkspaceBound(2, lower=0.8)]
    )
    xi0 = resample(np.vstack([q0, q1]), prob.p.n_waypoints)
    out = prob.optimise(xi0)
    assert out.success and sc.checker.path_free(out.path)
    assert out.costs[-1] < out.costs[0]
    assert prob.cost(out.path[1:-1]).obstacle < prob.cost(xi0).obstacle


def test_rrt_path_keeps_the_upright_constraint_everywhere(world: World, planner_factory) -> None:
    pl = planner_factory(config=PlannerConfig(layers=("rrt",)))
    sc = pl.scene
    con = AxisConstraint(tol_rad=np.deg2rad(6.0))
    q0 = pl.plan(world.home_configuration(), T_down([0.45, -0.25, 0.95])).path[-1]
    res = pl.plan(q0, T_down([0.55, 0.3, 1.0]), constraint=con)
    assert res.success and res.layer == "rrt", res.detail
    # Densely along every segment, not only at the nodes.
    P = res.path
    dense = np.vstack(
        [a + (b - a) * s for a, b in itertools.pairwise(P) for s in np.linspace(0, 1, 20)[:, None]]
    )
    assert np.max(con.error_rad(sc, dense)) <= con.tol_rad
    assert sc.checker.path_free(P)


def test_rrt_alone_connects_a_blocked_query(world: World, planner_factory) -> None:
    pl = planner_factory()
    q0 = world.home_configuration()
    q1 = pl.plan(q0, T_down(BLOCKED)).path[-1]
    out = RRTConnect(pl.scene, np.random.default_rng(0)).plan(q0, [q1])
    assert out.success and np.allclose(out.path[0], q0) and np.allclose(out.path[-1], q1)
    assert pl.scene.checker.path_free(out.path)


def test_hierarchy_falls_through_in_order(world: World, planner_factory) -> None:
    q0 = world.home_configuration()
    # CHOMP crippled (the straight seed, one tiny step): IK's line collides, CHOMP fails, RRT
    # solves.
    weak = ChompParams(max_iterations=1, step=1e-9)
    pl = planner_factory(config=PlannerConfig(chomp=weak, chomp_seeds=("straight",)))
    res = pl.plan(q0, T_down(BLOCKED))
    assert res.success and res.layer == "rrt"
    assert [a[0] for a in res.attempts] == ["ik", "chomp"]
    assert set(res.time_ms) == {"ik", "chomp", "rrt"}
    # Only the layers asked for run, in order.
    res = planner_factory(config=PlannerConfig(layers=("ik",))).plan(q0, T_down(BLOCKED))
    assert not res.success and res.reason == "no_path" and "ik:" in res.detail
    assert "chomp" not in res.time_ms and "rrt" not in res.time_ms


def test_seed_ranking_is_greedy_submodular_and_persisted(tmp_path: Path) -> None:
    path = tmp_path / "r.json"
    r = SeedRanking(path)
    names = ["straight", "raised", "via_home"]
    # straight succeeds often; when it fails, via_home is what rescues, never raised.
    for _ in range(8):
        r.record("free", {"straight": True})
    for _ in range(4):
        r.record("free", {"straight": False, "raised": False, "via_home": True})
    for _ in range(4):
        r.record("free", {"via_home": False, "straight": True})
    assert r.order("free", names) == ["straight", "via_home", "raised"]
    assert SeedRanking(path).order("free", names) == ["straight", "via_home", "raised"]
    assert json.loads(path.read_text())["version"] == 1
    assert SeedRanking(path).order("other", names) == names  # no data: default order
    path.write_text("{not json")
    broken = SeedRanking(path)
    assert broken.order("free", names) == names and "unreadable" in broken.load_error


def test_bad_input_is_a_clear_planning_failure(world: World, planner_factory) -> None:
    pl = planner_factory()
    q0 = world.home_configuration()
    cases = {
        "unreachable": T_down([1.8, 0.0, 0.9]),
        "goal_in_collision": T_down([0.6, 0.0, 0.70]),  # inside the table
        "zero_length": q0.copy(),
        "invalid_input": np.full(7, np.nan),
    }
    for reason, goal in cases.items():
        res = pl.plan(q0, goal)
        assert not res.success and res.reason == reason, (reason, res.reason, res.detail)
        assert res.detail
    assert pl.plan(np.zeros(3), q0).reason == "invalid_input"
    assert pl.plan(q0, np.eye(3)).reason == "invalid_input"
    with pytest.raises(PlanningError, match="known: ik, chomp, rrt"):
        planner_factory(config=PlannerConfig(layers=("magic",)))
    with pytest.raises(RobotError, match="known:"):
        planner_factory(ignore=["hamer"])
    with pytest.raises(PlanningError):
        AxisConstraint(axis_world=np.zeros(3))


def test_ignoring_the_grasp_target_lets_the_hand_reach_it(world: World, planner_factory) -> None:
    # Palm 3 cm above the case: the open fingers reach into it, but stay clear of the table.
    p, _ = world.object_pose("pelican_case")
    goal = T_down([p[0], p[1], p[2] + 0.055 + 0.03])
    q0 = world.home_configuration()
    blocked = planner_factory(config=PlannerConfig(layers=("ik",))).plan(q0, goal)
    assert blocked.reason == "goal_in_collision"
    ok = planner_factory(ignore=["pelican_case"]).plan(q0, goal)
    assert ok.success, ok.detail
