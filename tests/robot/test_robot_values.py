"""Robots are values: two different RobotSpecs in one process, each built, stepped and planned."""

from __future__ import annotations

import numpy as np
import pytest

from robot import (
    ARMS,
    BENCH,
    ConfigurationError,
    ParallelGripper,
    RobotError,
    RobotSpec,
    SceneSpec,
    UnknownNameError,
    World,
)
from robot.planning import Planner, RRTConnect


def test_two_robots_in_one_process(mini_scene: SceneSpec) -> None:
    arms = World(BENCH, seed=1, objects=["rock"], use_gl=False)
    mini = World(mini_scene, seed=1, use_gl=False)
    assert arms.robot_spec is ARMS and mini.robot_spec is mini_scene.robot
    assert arms.robot.nv == 19 and mini.robot.nv == 8
    s = mini.state()
    assert s.robot == "mini_arm" and s.q_arm_rad.shape == (3,) and s.q_base.shape == (3,)
    assert s.q_neck.shape == (0,) and s.tactile_N == {}
    assert s.to_dict()["base"]["names"] == ["base_x", "base_y", "base_yaw"]
    # Both step; each arm tracks a joint goal with its own controller.
    goal = np.array([0.4, -0.3, 0.6])  # arm up and over: clear of the table
    mini.move_joints(goal)
    arms.move_joints(arms.home_configuration() + 0.05)
    for w in (arms, mini):
        w.run_for(3.0)
    assert np.allclose(mini.true_joint_positions()[:3], goal, atol=2e-3)
    assert np.allclose(arms.true_joint_positions()[:7], arms.home_configuration() + 0.05, atol=2e-3)
    # The planar base holds its pose while the arm moves.
    assert np.abs(mini.true_joint_positions()[5:]).max() < 2e-3


def test_fk_matches_the_simulated_site(mini_scene: SceneSpec) -> None:
    w = World(mini_scene, seed=3, use_gl=False)
    w.move_joints(np.array([-0.5, -0.4, 0.5]))
    w.run_for(2.0)
    w.hold()
    w.run_for(1.0)  # at rest: MuJoCo's site pose (from before the last step) equals FK's
    T_fk = w.robot.frame_pose(w.true_joint_positions())
    assert np.allclose(T_fk, w.true_ee_pose(), atol=1e-6)


def test_parallel_gripper_closes_and_opens(mini_scene: SceneSpec) -> None:
    w = World(mini_scene, seed=0, use_gl=False)
    assert isinstance(w.gripper, ParallelGripper)
    w.gripper.close()
    w.run_for(1.0)
    assert w.gripper.state().closure > 0.95
    w.gripper.open()
    w.run_for(1.0)
    assert w.gripper.state().closure < 0.05
    with pytest.raises(RobotError, match="no BarrettHand"):
        w.set_hand([1.0, 1.0, 1.0])


def test_planner_plans_for_the_small_arm(mini_scene: SceneSpec) -> None:
    """The three-layer planner's scene and RRT-Connect work on any hinge arm of the spec."""
    w = World(mini_scene, seed=0, use_gl=False)
    planner = Planner.from_world(w)
    assert planner.scene.chain.n == 3
    q0 = np.array([-1.0, -0.5, 0.8])  # arm raised to one side; the goal on the other
    goal = np.array([1.2, -0.3, 0.6])
    assert not planner.scene.checker.in_collision(w.state().q_arm_rad)  # home is free
    assert planner.scene.checker.in_collision(np.array([0.0, 0.6, 0.3]))  # hand in the table
    out = RRTConnect(planner.scene, rng=np.random.default_rng(0)).plan(q0, [goal])
    assert out.success, out.reason
    assert np.allclose(out.path[0], q0) and np.allclose(out.path[-1], goal)
    edges = zip(out.path[:-1], out.path[1:], strict=True)
    dense = np.vstack([np.linspace(a, b, 10) for a, b in edges])
    assert not any(planner.scene.checker.in_collision(q) for q in dense)


def test_a_scene_for_another_robot_is_refused(mini_scene: SceneSpec) -> None:
    w = World(BENCH, seed=0, objects=["rock"], use_gl=False)
    before = w.objects
    with pytest.raises(ConfigurationError, match="hosts robot 'mini_arm'"):
        w.reset(scene=mini_scene)
    assert w.objects == before and w.robot_spec is ARMS
    with pytest.raises(UnknownNameError, match="known: bench"):
        w.reset(scene="benchh")


def test_a_spec_naming_a_missing_joint_fails_loudly(mini_robot: RobotSpec) -> None:
    from dataclasses import replace

    from robot import JointGroup, RobotModel

    bad = replace(mini_robot, arm=JointGroup(("mini_j1", "mini_j9", "mini_j3"), (1,) * 3, (1,) * 3))
    with pytest.raises(UnknownNameError, match=r"mini_j9.*known:.*mini_j2"):
        RobotModel(bad)
