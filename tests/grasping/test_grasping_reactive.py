"""The reactive controller, simulated kinematically (qd integrated on the model, no physics):
from 50 seeded starts the palm enters the envelope with no collision and within joint limits,
checked independently with MuJoCo's collision detection. Bad input holds position."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from robot import World
from robot.grasping import (
    GraspingError,
    ReactiveConfig,
    ReactiveController,
    cluster_envelope,
    object_envelope,
    rollout,
    top_envelope,
)
from robot.grasping import _reactive as reactive_mod

TARGETS = ("maglite", "ball", "radio", "floodlight", "hammer")


@pytest.fixture(scope="module")
def world() -> World:
    return World(use_gl=False)


@pytest.fixture(scope="module", params=[0, 2], ids=lambda s: f"layout{s}")
def layout_world(request: pytest.FixtureRequest) -> World:
    # The default layout (seed 0) and seed 2. Box obstacles are exact boxes in the collision
    # model: with inscribed capsules one start of layout 0 touched a floodlight corner by
    # 1.4 mm (issue 8).
    return World(seed=request.param, use_gl=False)


def _q0(world: World) -> np.ndarray:
    s = world.state()
    return np.concatenate([s.q_arm_rad, s.q_hand_rad, s.q_neck])


class MujocoCollisions:
    """Independent check: robot-vs-scene contacts in a private MjData (the hand may touch the
    grasp target; nothing else may be touched)."""

    def __init__(self, world: World) -> None:
        self.m = world.mj_model
        self.d = world.clone_data()
        self.qadr = world.robot_qpos_addresses
        m = self.m
        torso = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")
        self.robot_body = np.array([self._root_is(b, torso) for b in range(m.nbody)], dtype=bool)
        self.names = [m.body(b).name for b in range(m.nbody)]

    def _root_is(self, b: int, root: int) -> bool:
        while b > 0:
            if b == root:
                return True
            b = self.m.body_parentid[b]
        return False

    def contacts(self, q: np.ndarray, target: str) -> list[str]:
        self.d.qpos[self.qadr] = q
        mujoco.mj_forward(self.m, self.d)
        bad = []
        for i in range(self.d.ncon):
            c = self.d.contact[i]
            b1, b2 = self.m.geom_bodyid[c.geom1], self.m.geom_bodyid[c.geom2]
            r1, r2 = self.robot_body[b1], self.robot_body[b2]
            if r1 == r2:
                continue  # scene-scene (objects on the table) or robot self pairs
            rb, ob = (b1, b2) if r1 else (b2, b1)
            if self.names[ob] == target and self.names[rb].startswith("hand_"):
                continue
            bad.append(f"{self.names[rb]}-{self.names[ob]} ({c.dist * 1e3:.1f} mm)")
        return bad


def _random_start(world: World, rng: np.random.Generator, col: MujocoCollisions) -> np.ndarray:
    lo, hi = world.limits.q_lower[:7] + 0.05, world.limits.q_upper[:7] - 0.05
    while True:
        q = _q0(world)
        q[:7] = np.clip(q[:7] + rng.uniform(-0.5, 0.5, 7), lo, hi)
        T = world.robot.frame_pose(q)
        if T[2, 3] > world.table_height_m() + 0.2 and not col.contacts(q, ""):
            return q


def test_fifty_seeded_starts_enter_the_envelope_safely(layout_world: World) -> None:
    world = layout_world
    col = MujocoCollisions(world)
    lo, hi = world.limits.q_lower[:7], world.limits.q_upper[:7]
    reached = []
    for seed in range(50):
        rng = np.random.default_rng(seed)
        target = TARGETS[seed % len(TARGETS)]
        env = object_envelope(world, target)
        ctl = ReactiveController.for_world(world, env, target=target)
        q0 = _random_start(world, rng, col)
        ctl.reset(q_ref_arm=q0[:7])
        r = rollout(ctl, q0, duration_s=6.0)
        assert r.reached_s is not None, f"seed {seed} ({target}): {r.commands[-1]}"
        assert env.contains(world.robot.frame_pose(r.q[-1], env.frame))
        assert np.all(r.q[:, :7] >= lo - 1e-9) and np.all(r.q[:, :7] <= hi + 1e-9), seed
        for q in r.q[::2]:
            assert not col.contacts(q, target), (seed, target, col.contacts(q, target))
        assert min(c.min_distance_m for c in r.commands) > 0.0
        assert all(c.ok for c in r.commands)
        reached.append(r.reached_s)
    assert np.median(reached) < 3.0


def test_unreachable_envelope_is_bounded_and_reports_slack(world: World) -> None:
    far = top_envelope([2.5, 0.0, 0.8], 0.02)
    ctl = ReactiveController.for_world(world, far)
    r = rollout(ctl, _q0(world), duration_s=3.0)
    assert r.reached_s is None
    v_max = world.limits.v_max[:7]
    for c in r.commands:
        assert c.ok and np.all(np.abs(c.qd_arm) <= v_max * (1 + 1e-6))
    last = r.commands[-1]
    assert last.envelope_slack > 0  # the envelope level is left with slack
    assert last.hard_slack < 1e-6  # limits and collisions are not given up for it


def test_hold_on_nan_state_and_solver_failure(
    world: World, monkeypatch: pytest.MonkeyPatch
) -> None:
    ctl = ReactiveController.for_world(world, object_envelope(world, "ball"), target="ball")
    q = _q0(world)
    bad = q.copy()
    bad[3] = np.nan
    cmd = ctl.step(bad)
    assert not cmd.ok and "non-finite" in cmd.status
    np.testing.assert_array_equal(cmd.qd_arm, np.zeros(7))
    assert not ctl.step(q[:7]).ok  # misshapen

    def broken(*args: object, **kw: object) -> object:
        raise GraspingError("rows contain NaN")

    monkeypatch.setattr(reactive_mod, "solve_hierarchy", broken)
    cmd = ctl.step(q)
    assert cmd.status.startswith("hold: bad QP rows") and np.all(cmd.qd_arm == 0)


def test_compliance_softens_only_the_pull_direction(world: World) -> None:
    env = cluster_envelope([0.55, -0.3, 0.8], [1, 0, 0])
    ctl = ReactiveController.for_world(world, env, config=ReactiveConfig(pull_compliance=0.1))
    cmd = ctl.step(_q0(world))
    S = cmd.stiffness_scale
    assert S is not None
    ev = np.sort(np.linalg.eigvalsh(S))
    np.testing.assert_allclose(ev, [0.1] + [1.0] * 6, atol=1e-9)
    # And the World accepts it as a VELOCITY-mode stiffness scale.
    w = World(use_gl=False)
    ctl2 = ReactiveController.for_world(w, env, config=ReactiveConfig(pull_compliance=0.1))
    ctl2.apply(w, ctl2.step(_q0(w)))
    w.step(5)
    assert w.controller.mode.value == "velocity"
    with pytest.raises(GraspingError, match="pull_compliance"):
        ReactiveConfig(pull_compliance=0.0)


def test_task_joint_bounds_narrow_the_box_and_hold(world: World) -> None:
    """for_world's q_lower_arm keeps a joint inside a task bound through a whole reach, and
    bounds can only narrow the hardware limits."""
    q0 = _q0(world)
    env = object_envelope(world, "radio")
    free = rollout(ReactiveController.for_world(world, env, target="radio"), q0, 6.0)
    lo = world.limits.q_lower[:7].copy()
    # A bound the unconstrained reach crosses: halfway down the joint that dips the most below
    # where it starts (which one depends on where the layout put the radio).
    dip = q0[:7] - free.q[:, :7].min(axis=0)
    j = int(np.argmax(dip))
    assert dip[j] > 0.05, dip
    lo[j] = q0[j] - dip[j] / 2
    k = (j + 1) % 7
    lo[k] = -10.0  # wider than the hardware: ignored
    ctl = ReactiveController.for_world(world, env, target="radio", q_lower_arm=lo)
    assert ctl.limit_task.q_lower[j] >= lo[j]  # (plus the task's own small margin)
    assert ctl.limit_task.q_lower[k] >= world.limits.q_lower[k]
    r = rollout(ctl, q0, 6.0)
    assert r.reached_s is not None
    assert r.q[:, j].min() >= lo[j] - 1e-6


def test_task_joint_bounds_bad_input(world: World) -> None:
    env = object_envelope(world, "radio")
    with pytest.raises(GraspingError, match="q_lower_arm must be 7 finite"):
        ReactiveController.for_world(world, env, q_lower_arm=np.zeros(3))
    hi = world.limits.q_lower[:7] - 0.1
    with pytest.raises(GraspingError, match="no range"):
        ReactiveController.for_world(world, env, q_upper_arm=hi)
