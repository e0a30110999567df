"""Low-level control in the ideal preset: holding under gravity, trajectory tracking, limits."""

from __future__ import annotations

import numpy as np
import pytest

from robot import ARMS, ConfigurationError, JointTrajectory, LimitError, World, limit_torques

ARM = ARMS.arm_slice


@pytest.fixture(scope="module")
def world() -> World:
    return World("bench", seed=0, realism="ideal", use_gl=False)


def test_arm_holds_pose_under_gravity(world: World) -> None:
    world.reset(seed=0)
    world.hold()
    world.run_for(0.5)  # let the hold settle from the initial state
    p0 = world.true_ee_pose()[:3, 3]
    drift = 0.0
    for _ in range(20):
        world.run_for(0.5)
        drift = max(drift, float(np.linalg.norm(world.true_ee_pose()[:3, 3] - p0)))
    assert drift < 1e-3, f"end-effector drifted {drift * 1e3:.3f} mm in 10 s"


def test_trajectory_tracking_error_below_half_degree(world: World) -> None:
    world.reset(seed=0)
    q0 = world.home_configuration()
    goal = q0 + np.array([0.4, -0.3, 0.3, 0.4, -0.5, 0.4, 0.6])
    traj = world.move_joints(goal)
    worst = 0.0
    while not world.trajectory_done():
        world.step()
        err = world.true_joint_positions()[ARM] - world.controller.q_des
        worst = max(worst, float(np.abs(err).max()))
    world.run_for(0.3)
    assert traj.duration_s > 0.3
    assert np.rad2deg(worst) < 0.5, f"tracking error {np.rad2deg(worst):.3f} deg"
    assert np.allclose(world.true_joint_positions()[ARM], goal, atol=np.deg2rad(0.1))


def test_trajectory_respects_velocity_and_acceleration_limits() -> None:
    v_max, a_max = np.full(7, 1.0), np.full(7, 2.0)
    wps = np.array([np.zeros(7), np.full(7, 0.5), np.linspace(-1, 1, 7)])
    traj = JointTrajectory(wps, v_max, a_max)
    ts = np.linspace(0, traj.duration_s, 400)
    vs = np.array([traj.sample(t).qd for t in ts])
    accs = np.array([traj.sample(t).qdd for t in ts])
    assert np.abs(vs).max() <= 1.0 + 1e-6 and np.abs(accs).max() <= 2.0 + 1e-6
    for wp in wps:  # passes through every waypoint
        assert min(np.abs(np.array([traj.sample(t).q for t in ts]) - wp).max(axis=1)) < 0.02
    assert np.allclose(traj.sample(traj.duration_s + 1).q, wps[-1])


def test_control_period_must_be_integer_multiple_of_physics_step() -> None:
    with pytest.raises(ConfigurationError, match="integer multiple"):
        World("bench", control_period_s=0.003, use_gl=False)
    with pytest.raises(ConfigurationError, match="integer multiple"):
        World("bench", control_period_s=0.0, use_gl=False)
    w = World("bench", control_period_s=0.004, use_gl=False)
    t0 = w.sim_time_s
    w.step()
    assert w.sim_time_s == pytest.approx(t0 + 0.004)


def test_joint_targets_outside_limits_are_refused_and_change_nothing(world: World) -> None:
    world.reset(seed=0)
    mode_before = world.controller.mode
    bad = world.home_configuration()
    bad[3] = 5.0
    with pytest.raises(LimitError, match=r"wam_j4=5\.0000 not in"):
        world.move_joints(bad)
    with pytest.raises(LimitError, match="finite"):
        world.move_joints([float("nan")] * 7)
    with pytest.raises(LimitError):
        world.move_joints([0.0] * 6)
    assert world.controller.mode is mode_before


def test_lowest_layer_clamps_torque_and_speed() -> None:
    from robot import JointLimits

    lim = JointLimits(
        names=("a", "b"),
        q_lower=-np.ones(2),
        q_upper=np.ones(2),
        v_max=np.array([1.0, 1.0]),
        a_max=np.ones(2),
        tau_max=np.array([5.0, 5.0]),
    )
    tau = limit_torques(np.array([100.0, -100.0]), np.zeros(2), None, lim)
    assert np.allclose(tau, [5.0, -5.0])
    # Joint 0 is over its speed limit moving +: a + torque beyond the brake value is refused.
    tau = limit_torques(np.array([4.0, 4.0]), np.array([1.5, 0.0]), np.zeros(2), lim)
    assert tau[0] < 0 and tau[1] == 4.0


def test_estop_stops_arm_quickly_and_latches(world: World) -> None:
    world.reset(seed=0)
    world.move_joints(world.home_configuration() + np.array([0.8, -0.6, 0.8, 0.8, 0.8, 0.3, 0.8]))
    world.run_for(0.4)
    assert np.abs(world.joint_velocities()[ARM]).max() > 0.3
    world.estop()
    world.run_for(0.05)
    assert np.abs(world.joint_velocities()[ARM]).max() < 0.05
    from robot import RobotError

    with pytest.raises(RobotError, match="e-stop"):
        world.move_joints(world.home_configuration())
    world.release()
    world.move_joints(world.home_configuration())


def _velocity_steps(world: World, qd: np.ndarray, ticks: int) -> tuple[float, float]:
    """Send qd as a 50 Hz command for `ticks` ticks from rest: the peak arm torque as a fraction
    of the limits, and the arm's largest speed error to qd at the end [rad/s]."""
    world.reset(seed=0)
    world.hold()
    world.run_for(0.3)
    ctl = world.controller
    taus: list[np.ndarray] = []
    compute = ctl.compute

    def watched(t_s: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        tau = compute(t_s, q, v)
        taus.append(tau[ARM].copy())
        return tau

    ctl.compute = watched  # type: ignore[method-assign]
    try:
        for _ in range(ticks):
            ctl.set_arm_velocity(qd, world.state().q_arm_rad)
            world.run_for(0.02)
    finally:
        del ctl.compute
    peak = float((np.abs(np.array(taus)) / world.limits.tau_max[ARM]).max())
    return peak, float(np.abs(world.joint_velocities()[ARM] - qd).max())


def test_velocity_command_is_ramped_in_and_tracked(world: World) -> None:
    qd = np.array([0.3, -0.3, 0.3, 0.3, 0.4, 0.4, 0.4])
    _, v_err = _velocity_steps(world, qd, 10)
    assert v_err < 0.02, f"speed error {v_err:.3f} rad/s after 0.2 s"
    # The position reference is the ramped velocity reference's integral, whose acceleration
    # is fed forward: the arm tracks it closely.
    err = world.true_joint_positions()[ARM] - world.controller.q_des
    assert np.rad2deg(np.abs(err).max()) < 0.2


def test_velocity_step_beyond_the_arm_stays_within_the_torque_budget(world: World) -> None:
    qd = 0.9 * world.limits.v_max[ARM] * np.array([1, -1, 1, 1, -1, 1, -1])
    peak, _ = _velocity_steps(world, qd, 5)
    assert peak <= world.controller.gains.velocity_tau_frac + 0.05, f"peak torque {peak:.3f}"
    assert np.abs(world.joint_velocities()[ARM]).max() > 0.5  # and it does get going


def test_estop_stops_arm_from_velocity_mode(world: World) -> None:
    _velocity_steps(world, 0.5 * world.limits.v_max[ARM] * np.array([1, -1, 1, 1, -1, 1, -1]), 8)
    assert np.abs(world.joint_velocities()[ARM]).max() > 0.3
    world.estop()
    world.run_for(0.05)
    assert np.abs(world.joint_velocities()[ARM]).max() < 0.05
    world.release()
