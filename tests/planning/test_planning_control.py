"""Operational-space control: eq. 5 tracks a tool velocity, the null space avoids limits, and a
guarded move stops on contact."""

from __future__ import annotations

import numpy as np
import pytest

from robot import JointTrajectory, World, make_transform
from robot.planning import (
    GuardedMove,
    Planner,
    PlanningError,
    PoseServo,
    ResolvedRate,
    SeedRanking,
    arm_chain,
    joint_limit_utility,
)

R_DOWN = np.diag([1.0, -1.0, -1.0])


def test_eq5_tracks_a_cartesian_velocity_and_the_null_space_avoids_limits() -> None:
    world = World(seed=0, use_gl=False, objects=[])
    chain = arm_chain(world)
    xd = np.array([0.0, 0.05, 0.0, 0.0, 0.0, 0.0])  # 5 cm/s sideways, orientation fixed
    q_start = np.array([0.3, 0.8, -2.3, 1.6, 0.4, 0.9, 2.2])  # j3 and j7 near their limits
    dt, steps = 0.01, 200
    margins, utility = {}, {}
    for lam in (0.0, 10.0):
        rr = ResolvedRate(chain, null_gain=lam)
        q = q_start.copy()
        for _ in range(steps):
            qd = rr.joint_velocity(q, xd)
            _T0, J = chain.ee_jacobian(q)
            # The achieved tool twist is the commanded one: the null-space term does not leak.
            assert np.allclose(J[0] @ qd, xd, atol=2e-3)
            q = q + qd * dt
        T1 = chain.ee_pose(q)[0]
        T_s = chain.ee_pose(q_start)[0]
        assert np.allclose(T1[:3, 3] - T_s[:3, 3], xd[:3] * dt * steps, atol=3e-3)
        half = (chain.q_upper - chain.q_lower) / 2
        mid = (chain.q_upper + chain.q_lower) / 2
        margins[lam] = float(np.min(1 - np.abs(q - mid) / half))
        utility[lam] = joint_limit_utility(q, chain.q_lower, chain.q_upper)[0]
    # Same tool motion, but the joints end farther from their limits with the null-space term.
    assert margins[10.0] > margins[0.0] + 0.03
    assert utility[10.0] > utility[0.0]  # one self-motion DOF (7 joints, 6-D task): modest


def test_guarded_move_stops_within_5_mm_of_contact() -> None:
    world = World(seed=0, use_gl=False, objects=[], realism="ideal")
    pl = Planner.from_world(world, seed_ranking=SeedRanking(persist=False))
    res = pl.plan(world.state().q_arm_rad, make_transform(R_DOWN, np.array([0.6, 0.0, 0.95])))
    assert res.success
    traj = JointTrajectory(res.path, world.limits.v_max[:7], world.limits.a_max[:7])
    world.execute_trajectory(traj)
    world.run_for(traj.duration_s + 0.5)
    gm = GuardedMove(ResolvedRate(arm_chain(world)), np.array([0.0, 0.0, -1.0]), max_force_N=3.0)
    fingers = [f"hand_f{i}_{p}" for i in (1, 2, 3) for p in ("prox", "dist")] + ["hand_palm"]
    z_contact = None
    for _ in range(1000):
        world.run_for(0.02)  # the behavior tree's 50 Hz tick
        s = world.state()
        touching = sum(world.contact_force_between("table", b) for b in fingers) > 0
        if z_contact is None and touching:
            z_contact = world.true_ee_pose()[2, 3]
        qd = gm.step(s)
        if gm.stopped:
            world.hold()
            break
        world.controller.set_arm_velocity(qd, s.q_arm_rad)
    world.run_for(0.5)
    assert gm.contact and z_contact is not None
    assert abs(world.true_ee_pose()[2, 3] - z_contact) < 5e-3


def test_pose_servo_converges() -> None:
    world = World(seed=0, use_gl=False, objects=[])
    T0 = world.true_ee_pose()
    goal = T0.copy()
    goal[:3, 3] += [0.05, -0.05, 0.03]
    servo = PoseServo(ResolvedRate(arm_chain(world)), goal)
    for _ in range(400):
        world.run_for(0.02)
        s = world.state()
        qd = servo.step(s)
        if servo.done:
            break
        world.controller.set_arm_velocity(qd, s.q_arm_rad)
    assert servo.done
    assert np.linalg.norm(world.true_ee_pose()[:3, 3] - goal[:3, 3]) < 5e-3


def test_controllers_reject_bad_input() -> None:
    world = World(seed=0, use_gl=False, objects=[])
    rr = ResolvedRate(arm_chain(world))
    with pytest.raises(PlanningError, match="direction"):
        GuardedMove(rr, np.zeros(3), 5.0)
    with pytest.raises(PlanningError, match="max_force_N"):
        GuardedMove(rr, np.array([0, 0, -1.0]), float("nan"))
    with pytest.raises(PlanningError, match="4×4"):
        PoseServo(rr, np.eye(3))
    with pytest.raises(PlanningError):
        rr.joint_velocity(np.full(7, np.nan), np.zeros(6))
