"""The catalog: tasks registered explicitly, each declaring the robot capabilities it needs;
queuing one on a scene whose robot lacks them is refused (a 422 naming the scene it needs)."""

from __future__ import annotations

from pathlib import Path

import pytest

from robot import ARMS, BENCH, SceneSpec, World
from server.jobs import JobError, JobManager
from server.store import Store
from tasks import CATALOG, TaskError, execute_in_world, robot_capabilities
from tasks.catalog import CATALOG as LISTED
from tasks.skills import move_joints_skill


def test_every_task_is_listed_once_in_the_catalog_module() -> None:
    assert CATALOG is LISTED
    assert CATALOG.names() == [
        "home",
        "move_joints",
        "move_to_pose",
        "look_at",
        "detect_objects",
        "reach_envelope",
        "grasp",
        "grasp_and_place",
        "hear_drill_speed",
        "track_hand",
        "staple",
        "flashlight_on",
        "drill_hole",
        "hang_up_phone",
        "open_door",
        "unlock_door",
        "cluster_grasp",
        "navigate_to",
        "dock_pallet",
        "pick_and_palletize",
    ]
    assert callable(move_joints_skill)  # skills are public: no private import needed


def test_capabilities_of_the_two_robots(mini_scene: SceneSpec) -> None:
    assert robot_capabilities(ARMS) >= {"arm", "hand", "neck", "depth_camera", "camera"}
    mini = robot_capabilities(mini_scene.robot)
    assert "gripper" in mini and "hand" not in mini and "neck" not in mini
    apple_only = {"cluster_grasp", "navigate_to", "dock_pallet", "pick_and_palletize"}
    assert all(t.runs_on(ARMS) for t in CATALOG if t.name not in apple_only)
    assert not CATALOG.get("dock_pallet").runs_on(ARMS)  # APPLE's forklift only
    assert not CATALOG.get("cluster_grasp").runs_on(ARMS)  # APPLE's belt gripper only
    assert not CATALOG.get("grasp").runs_on(mini_scene.robot)
    assert CATALOG.get("move_joints").runs_on(mini_scene.robot)


def test_grasp_on_a_robot_without_a_hand_is_refused(mini_scene: SceneSpec) -> None:
    with pytest.raises(TaskError, match=r"needs a robot with .*hand.*run it on scene 'bench'"):
        CATALOG.check_scene("grasp", mini_scene, [BENCH, mini_scene])
    CATALOG.check_scene("grasp", BENCH)  # no error
    world = World(scene=mini_scene, use_gl=False)
    with pytest.raises(TaskError, match="'mini'"):
        execute_in_world(world, "grasp", {"object": "rock"})


def test_queuing_grasp_on_a_robot_without_a_hand_is_a_422(
    mini_scene: SceneSpec, tmp_path: Path
) -> None:
    world = World(scene=mini_scene, use_gl=False)
    store = Store(tmp_path)
    jobs = JobManager(store, world, lambda *_: None)
    with pytest.raises(JobError) as exc:
        jobs.submit("grasp", {"object": "rock"}, "fail", "operator")
    assert exc.value.status == 422
    assert "scene 'bench'" in exc.value.message and "hand" in exc.value.message
    assert store.list_jobs(None, 10) == []  # nothing was queued
