"""The arm's ISO/TS 15066-style limits in the controller's lowest layer: while a person is
within the configured radius of the arm's base its joint speeds stay under the scaled limits
and the tool under 0.25 m/s, whatever the trajectory asks; the limits lift after the clear
time. People come from the safety scanners (returns the static map does not explain:
`person_b` standing at (1.6, -2.8)) or from another sensor's tracks."""

from __future__ import annotations

import numpy as np
import pytest

from robot import World
from robot.safety import SafetyConfig

NEAR = [-0.1, -2.8, 0.0]  # the arm's base ~1.3 m from person_b, its tool 0.7 m
FAR = [-2.2, -2.8, 0.0]  # ~3 m from anyone
ARM_MOUNT_X_M = 0.15  # the arm's base ahead of the AGV's origin (apple_robot.xml)


def swing(world: World, delta_rad: float) -> tuple[np.ndarray, float]:
    """Move joint 1 by delta and back; the largest |dq| per joint [rad/s] and tool speed."""
    q0 = world.home_configuration()
    goal = q0.copy()
    goal[0] += delta_rad
    dq_max = np.zeros(7)
    v_tool = 0.0
    p_prev = world.true_ee_pose()[:3, 3]
    for target in (goal, q0):
        world.move_joints(target)
        t0 = world.now()
        while not world.trajectory_done() and world.now() - t0 < 20.0:
            world.step(5)
            dq_max = np.maximum(dq_max, np.abs(world.state().dq_arm_rad_s))
            p = world.true_ee_pose()[:3, 3]
            v_tool = max(v_tool, float(np.linalg.norm(p - p_prev)) / (5 * world.control_period_s))
            p_prev = p
        assert world.trajectory_done()
        world.run_for(0.3)  # settle
        p_prev = world.true_ee_pose()[:3, 3]
    return dq_max, v_tool


@pytest.fixture(scope="module")
def world() -> World:
    return World("warehouse", seed=0, realism="ideal", use_gl=False)


def test_a_person_near_limits_joint_and_tool_speed_and_it_lifts_after(world: World) -> None:
    cfg = world.safety.config
    v_max = world.limits.v_max[world.robot_spec.arm_slice]
    world.teleport_base(FAR)
    world.run_for(cfg.clear_time_s + 0.6)
    assert not world.safety_status().arm.active
    free, _ = swing(world, 0.6)
    assert free[0] > 2.0 * cfg.arm_speed_scale * v_max[0]  # unlimited, it is fast

    world.teleport_base(NEAR)
    world.run_for(0.6)  # a scan, the latency, the ramp down
    s = world.safety_status()
    assert s.arm.active and s.arm.tcp_speed_max_m_s == cfg.tcp_speed_max_m_s
    assert s.nearest_person_m is not None and s.nearest_person_m < cfg.person_radius_m
    assert any("person" in r for r in s.reasons)
    assert world.state().safety["arm"]["limited"] is True  # and it is published
    limited, v_tool = swing(world, 0.6)
    assert np.all(limited <= cfg.arm_speed_scale * v_max * 1.05 + 0.01), limited
    assert v_tool <= cfg.tcp_speed_max_m_s * 1.1 + 0.01
    assert limited[0] < 0.5 * free[0]

    world.teleport_base(FAR)
    world.run_for(0.3)
    assert world.safety_status().arm.active  # held for the clear time ...
    world.run_for(cfg.clear_time_s + 0.5)
    assert not world.safety_status().arm.active  # ... then lifted
    again, _ = swing(world, 0.6)
    assert again[0] == pytest.approx(free[0], rel=0.05)


def test_camera_tracks_limit_the_arm_until_they_expire(world: World) -> None:
    cfg = world.safety.config
    world.teleport_base(FAR)
    world.run_for(cfg.clear_time_s + 0.6)
    assert not world.safety_status().arm.active
    arm_xy = FAR[0] + ARM_MOUNT_X_M, FAR[1]
    world.set_person_tracks([[arm_xy[0] + 1.0, arm_xy[1] + 0.5]])  # 1.1 m from the arm
    world.run_for(0.2)
    assert world.safety_status().arm.active
    assert world.safety_status().nearest_person_m == pytest.approx(np.hypot(1.0, 0.5), abs=0.02)
    world.run_for(2.0)  # the track was not refreshed: expired, then clear for clear_time_s
    assert not world.safety_status().arm.active


def test_velocity_commands_are_scaled_too(world: World) -> None:
    """Resolved-rate control (VELOCITY mode) under the limit: the command is scaled."""
    cfg = world.safety.config
    v_max = world.limits.v_max[world.robot_spec.arm_slice]
    world.teleport_base(FAR)
    world.hold()
    world.run_for(cfg.clear_time_s + 0.6)
    qd = np.zeros(7)
    qd[0] = 0.8 * v_max[0]
    arm_xy = FAR[0] + ARM_MOUNT_X_M, FAR[1]
    peak = 0.0
    for k in range(70):  # the track refreshed each tick as a camera would
        world.set_person_tracks([[arm_xy[0] + 1.0, arm_xy[1]]])
        if k >= 30:  # once the limit holds (a scan, the latency, the ramp: 0.6 s)
            world.set_arm_velocity(qd)
        world.run_for(0.02)
        peak = max(peak, abs(float(world.state().dq_arm_rad_s[0])))
    world.hold()
    assert world.safety_status().arm.active
    assert 0.5 * cfg.arm_speed_scale * v_max[0] < peak <= cfg.arm_speed_scale * v_max[0] * 1.05


def _push_into_person(cfg: SafetyConfig) -> tuple[float, float]:
    """The arm, 0.13 m from person_b's chest, commanded to lean 0.7 rad into them: the peak
    and the final (quasi-static) contact force between arm and person [N]."""
    w = World("warehouse", seed=0, realism="ideal", use_gl=False, safety=cfg)
    w.teleport_base([0.55 - ARM_MOUNT_X_M, -2.8, 0.0])
    w.run_for(0.6)
    assert w.safety_status().arm.active
    goal = w.home_configuration()
    goal[1] += 0.7
    goal[3] += 0.5
    w.move_joints(goal)
    arm = [n for n in w.body_names() if n.startswith(("iiwa", "belt"))]
    peak = last = 0.0
    for _ in range(140):
        w.step(10)
        last = sum(w.contact_force_between(b, "person_b") for b in arm)
        peak = max(peak, last)
    return peak, last


def test_the_arm_pushes_a_person_with_at_most_the_force_limit() -> None:
    peak, steady = _push_into_person(SafetyConfig())
    assert steady > 5.0  # it is in contact, pushing
    assert steady <= 140.0 * 1.05  # ISO/TS 15066 quasi-static (hand/fingers)
    assert peak <= 2 * 140.0  # the transient limit: twice the quasi-static
    # Without the force cap (and at full speed) the same command pushes far harder.
    free = SafetyConfig(tcp_force_max_N=1000.0, arm_speed_scale=1.0, tcp_speed_max_m_s=5.0)
    _, steady_free = _push_into_person(free)
    assert steady_free > 3 * 140.0
