"""The World's people monitor: the vest camera's tracks reach the safety layer's arm limit
with nothing but `World.step` running (no task, no navigation), and motion deadlines stretch
by the arm's safety scale without letting a stuck leaf wait forever."""

from __future__ import annotations

import math

import numpy as np
import pytest

from behaviors import Status
from robot import World
from robot.safety import SafetyConfig
from robot.scenes import warehouse_with_walkers
from tasks import TaskContext
from tasks.skills import MAX_STRETCH, ArmDeadline, move_joints_skill

NEAR = [-0.1, -2.8, 0.0]  # the plain warehouse: the arm's base ~1.3 m from person_b
ARM_MOUNT_X_M = 0.15  # the arm's base ahead of the AGV's origin (apple_robot.xml)


@pytest.fixture(scope="module")
def camera_world() -> World:
    # Scanners above the walker's head (1.75 m): only the camera can see the person, so a
    # limit proves the camera path. An open floor: nothing blocks the camera's view.
    cfg = SafetyConfig(camera_rate_hz=5.0, scanner_height_m=1.95)
    world = World(warehouse_with_walkers(1, hall=False), seed=3, realism="ideal", safety=cfg)
    world.teleport_base([0.0, 0.0, 0.0])
    return world


def test_camera_tracks_limit_the_arm_with_nothing_else_running(camera_world: World) -> None:
    world = camera_world
    walkers = world.fixtures["walkers"]
    cfg = world.safety.config
    arm_x = ARM_MOUNT_X_M
    # Ahead of the camera (the AGV's +x), 7 m out, walking in to 1.5 m of the arm's base.
    walkers.script("walker_0", [(arm_x + 7.0, 0.4), (arm_x + 1.5, 0.4)], 1.0, world.now() + 1.0)
    world.run_for(2.0)
    s = world.safety_status()
    assert world.people_monitor is not None and world.people_monitor.frames >= 9
    assert len(s.tracks) == 1, "the walker at ~7 m is tracked"
    assert not s.arm.active, "a person 6 m away does not limit the arm"
    d = s.to_dict()["tracks"][0]
    truth = walkers.truth()[0]
    assert np.hypot(*(np.array(d["pos_xy_m"]) - truth.pos_xy_m)) < 0.5
    assert d["vel_xy_m_s"][0] < -0.5, "walking towards the AGV (-x)"
    world.run_for(6.0)  # arrives at 1.5 m from the arm's base
    s = world.safety_status()
    assert s.arm.active and s.arm.joint_speed_scale == pytest.approx(cfg.arm_speed_scale)
    assert s.nearest_person_m is not None and s.nearest_person_m < cfg.person_radius_m
    assert any("person" in r for r in s.reasons)


def test_no_camera_no_tracks() -> None:
    cfg = SafetyConfig(camera_rate_hz=0.0, scanner_height_m=1.95)
    world = World(warehouse_with_walkers(1, hall=False), seed=3, realism="ideal", safety=cfg)
    world.teleport_base([0.0, 0.0, 0.0])
    world.fixtures["walkers"].place("walker_0", (ARM_MOUNT_X_M + 1.5, 0.4))
    world.run_for(1.5)
    assert world.people_monitor is None
    s = world.safety_status()
    assert len(s.tracks) == 0 and not s.arm.active  # the scanners pass over the head


@pytest.fixture(scope="module")
def near_world() -> World:
    world = World("warehouse", seed=0, realism="ideal", use_gl=False)
    world.teleport_base(NEAR)
    world.run_for(1.0)  # a scan, the latency, the ramp down to the scale
    assert world.safety_status().arm.active
    return world


def test_arm_deadline_stretches_by_the_safety_scale_and_is_bounded(near_world: World) -> None:
    world = near_world
    scale = world.safety.config.arm_speed_scale
    deadline = ArmDeadline(world, 1.0)
    while not deadline.expired():
        world.run_for(0.02)
    assert deadline.sim_elapsed_s == pytest.approx(1.0 / scale, abs=0.05)
    assert deadline.sim_elapsed_s <= MAX_STRETCH * 1.0 + 0.02
    assert "arm time" in deadline.describe()


def test_a_slowed_trajectory_finishes_instead_of_timing_out(near_world: World) -> None:
    """Joint 1 swung by 2 rad: nominally ~2 s (+3 s margin); at x0.3 it needs ~7 s."""
    world = near_world
    q0 = world.state().q_arm_rad.copy()
    goal = q0.copy()
    goal[0] += 2.0
    ctx = TaskContext(world)
    leaf = move_joints_skill(ctx, goal)
    t0 = world.now()
    status = leaf.tick()
    while status == Status.RUNNING and world.now() - t0 < 30.0:
        world.run_for(0.02)
        status = leaf.tick()
    assert status == Status.SUCCESS, ctx.failure_detail
    nominal = world.move_joints(q0).duration_s  # the same swing back, as planned unslowed
    assert world.now() - t0 > nominal + 3.0, "it took longer than the unstretched deadline"
    assert math.isfinite(world.now())
