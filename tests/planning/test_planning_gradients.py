"""Every cost gradient and Jacobian of the planning package against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from robot import World, make_transform
from robot.planning import (
    ChompParams,
    ChompProblem,
    PlanningScene,
    WorkspaceBound,
    joint_limit_utility,
    obstacle_cost,
    resample,
    sdf_box,
    sdf_capsule,
    sdf_cylinder,
    sdf_halfspace,
    sdf_sphere,
)

H = 1e-6


@pytest.fixture(scope="module")
def world() -> World:
    return World(seed=0, use_gl=False)


@pytest.fixture(scope="module")
def scene(world: World) -> PlanningScene:
    return PlanningScene.build(
        world.mj_model,
        world.clone_data(),
        world.robot_qpos_addresses[:7],
        arm_joints=world.robot_spec.arm.joints,
        ee_site=world.robot_spec.ee_site,
    )


def _fd(f, x: np.ndarray, h: float = H) -> np.ndarray:
    g = np.zeros_like(x)
    for i in np.ndindex(x.shape):
        e = np.zeros_like(x)
        e[i] = h
        g[i] = (f(x + e) - f(x - e)) / (2 * h)
    return g


SDFS = {
    "box": lambda p: sdf_box(p, np.array([0.1, 0.2, 0.05])),
    "sphere": lambda p: sdf_sphere(p, np.array(0.1)),
    "capsule": lambda p: sdf_capsule(p, np.array(0.05), np.array(0.1)),
    "cylinder": lambda p: sdf_cylinder(p, np.array(0.05), np.array(0.1)),
    "plane": sdf_halfspace,
}


@pytest.mark.parametrize("kind", sorted(SDFS))
def test_sdf_gradients_match_finite_differences(kind: str) -> None:
    rng = np.random.default_rng(1)
    f = SDFS[kind]
    for p in rng.uniform(-0.3, 0.3, (40, 3)):
        _d, g = f(p[None])
        fd = _fd(lambda x: float(f(x[None])[0][0]), p)
        assert np.allclose(g[0], fd, atol=1e-5), (kind, p)


def test_sdf_signs_and_values() -> None:
    assert sdf_box(np.array([[0.0, 0.0, 0.0]]), np.array([0.1, 0.1, 0.1]))[0][0] == pytest.approx(
        -0.1
    )
    assert sdf_box(np.array([[0.2, 0.0, 0.0]]), np.array([0.1, 0.1, 0.1]))[0][0] == pytest.approx(
        0.1
    )
    assert sdf_cylinder(np.array([[0.0, 0.0, 0.3]]), 0.05, 0.1)[0][0] == pytest.approx(0.2)
    assert sdf_capsule(np.array([[0.1, 0.0, 0.3]]), 0.05, 0.1)[0][0] == pytest.approx(
        np.hypot(0.1, 0.2) - 0.05
    )


def test_obstacle_cost_derivative_and_facts_formula() -> None:
    eps = 0.04
    d = np.linspace(-0.1, 0.1, 101) + 1e-4
    _c, dc = obstacle_cost(d, eps)
    fd = (obstacle_cost(d + H, eps)[0] - obstacle_cost(d - H, eps)[0]) / (2 * H)
    assert np.allclose(dc, fd, atol=1e-5)
    assert obstacle_cost(np.array([-0.01]), eps)[0][0] == pytest.approx(0.01 + eps / 2)
    assert obstacle_cost(np.array([0.05]), eps)[0][0] == 0.0


def test_chain_matches_pinocchio_and_its_jacobians_finite_differences(
    world: World, scene: PlanningScene
) -> None:
    rng = np.random.default_rng(2)
    Q = rng.uniform(scene.q_lower, scene.q_upper, (5, 7))
    full = world.true_joint_positions()
    T, J = scene.chain.ee_jacobian(Q)
    for b, q in enumerate(Q):
        full[:7] = q
        assert np.allclose(T[b], world.robot.frame_pose(full, "ee_site"), atol=1e-12)
        assert np.allclose(J[b], world.robot.frame_jacobian(full, "ee_site")[:, :7], atol=1e-12)
    # Sphere centre Jacobians against differences of the centres themselves.
    sph = scene.spheres
    q = Q[0]
    c, fr = sph.centers_world(scene.chain, q)
    Jp = scene.chain.point_jacobian(fr, c, sph.link)[0]  # (S, 3, 7)
    for j in range(7):
        e = np.zeros(7)
        e[j] = H
        fd = sph.centers_world(scene.chain, q + e)[0] - sph.centers_world(scene.chain, q - e)[0]
        assert np.allclose(Jp[:, :, j], fd[0] / (2 * H), atol=1e-6)


def test_spheres_cover_the_robot_geoms(world: World, scene: PlanningScene) -> None:
    """Wherever MuJoCo reports a robot-environment contact, some sphere overlaps too."""
    rng = np.random.default_rng(3)
    hits = 0
    for q in rng.uniform(scene.q_lower, scene.q_upper, (150, 7)):
        if scene.checker.in_collision(q):
            hits += 1
            assert scene.sphere_distances(q).min() < 0
    assert hits > 5


def _problem(scene: PlanningScene, n: int = 12) -> tuple[ChompProblem, np.ndarray]:
    # A low sweep across the table: spheres near the table top and objects, so all terms act.
    q0 = np.array([-0.6, 1.1, 0.0, 1.5, 0.0, 0.4, 0.0])
    q1 = np.array([0.6, 1.2, 0.0, 1.4, 0.0, 0.5, 0.0])
    prob = ChompProblem(
        scene,
        q0,
        q1,
        ChompParams(n_waypoints=n, epsilon_m=0.1),
        workspace=[WorkspaceBound(2, lower=1.2), WorkspaceBound(0, upper=0.3)],
    )
    xi = resample(np.vstack([q0, q1]), n) + np.random.default_rng(4).normal(0, 0.05, (n, 7))
    return prob, xi


def test_smoothness_workspace_and_static_obstacle_gradients(scene: PlanningScene) -> None:
    prob, xi = _problem(scene)
    for term in (prob.smoothness, prob.workspace_cost, prob.obstacle_static):
        _f0, g = term(xi)
        fd = _fd(lambda x, t=term: t(x)[0], xi, 1e-6)
        assert np.abs(g).max() > 1e-6, term.__name__  # the query exercises every term
        assert np.allclose(g, fd, atol=1e-5 * max(1.0, np.abs(fd).max())), term.__name__
    # eq. 3: the quadratic form equals eq. 2's sum of squares.
    fs, _ = prob.smoothness(xi)
    A, b = prob.A, prob.b
    c = 0.5 * (prob.p.n_waypoints + 1) * float(np.sum(prob.e**2))
    assert fs == pytest.approx(0.5 * np.sum(xi * (A @ xi)) + np.sum(xi * b) + c)


def test_functional_obstacle_gradient_approaches_the_discrete_gradient(
    scene: PlanningScene,
) -> None:
    """Ratliff's velocity-weighted, curvature-corrected gradient is the continuum limit of the
    exact gradient of Σ c ‖ẋ‖ Δt: on a finely sampled path the two agree closely. (The waypoints
    next to the fixed ends differ: the discrete sum has no term for the ends themselves.)"""
    prob, xi = _problem(scene, n=60)
    xi = resample(prob.full(xi)[[0, 61]], 60)  # the straight line, finely sampled
    _, g = prob.obstacle(xi)
    fd = _fd(lambda x: prob.obstacle(x)[0], xi, 1e-6)
    g, fd = g[1:-1], fd[1:-1]
    assert np.abs(fd).max() > 1e-4
    cos = float(np.sum(g * fd) / (np.linalg.norm(g) * np.linalg.norm(fd)))
    assert cos > 0.99
    assert np.linalg.norm(g) == pytest.approx(np.linalg.norm(fd), rel=0.05)


def test_joint_limit_utility_gradient() -> None:
    lo, hi = -np.ones(7), np.array([1, 2, 3, 1, 1, 1, 1.0])
    q = np.random.default_rng(5).uniform(lo, hi)
    _, g = joint_limit_utility(q, lo, hi)
    assert np.allclose(g, _fd(lambda x: joint_limit_utility(x, lo, hi)[0], q), atol=1e-7)


def test_pose_target_helpers_are_consistent(scene: PlanningScene) -> None:
    T = make_transform(np.diag([1.0, -1.0, -1.0]), np.array([0.6, 0.0, 0.95]))
    assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3))
