"""The time-optimal rest-to-rest bound: triangular and trapezoidal profiles, the max over joints,
that no limit-respecting trajectory beats it, and its errors on bad input."""

from __future__ import annotations

import numpy as np
import pytest

from robot import JointTrajectory, LimitError, rest_to_rest_time_s


def test_triangular_profile_never_reaches_the_speed_limit() -> None:
    # d = 0.5 rad, a = 2 rad/s^2, v = 2 rad/s: v^2/a = 2 > d, so 2 sqrt(d / a) = 2 * 0.5 = 1 s.
    t = rest_to_rest_time_s([0.0], [0.5], [2.0], [2.0])
    assert t == pytest.approx(1.0)


def test_trapezoidal_profile_cruises_at_the_speed_limit() -> None:
    # d = 3 rad, v = 1 rad/s, a = 2 rad/s^2: v^2/a = 0.5 < d, so d/v + v/a = 3 + 0.5 = 3.5 s.
    t = rest_to_rest_time_s([1.0], [-2.0], [1.0], [2.0])
    assert t == pytest.approx(3.5)


def test_the_two_profiles_meet_at_the_boundary() -> None:
    # d = v^2/a = 1 rad (v = 1, a = 1): triangular 2 sqrt(1) = 2 s, trapezoidal 1 + 1 = 2 s.
    assert rest_to_rest_time_s([0.0], [1.0], [1.0], [1.0]) == pytest.approx(2.0)
    assert rest_to_rest_time_s([0.0], [1.0 + 1e-9], [1.0], [1.0]) == pytest.approx(2.0)


def test_bound_is_the_slowest_joint() -> None:
    # Joint 0: 1 s (triangular, above); joint 1: 3.5 s (trapezoidal); joint 2 does not move.
    q0 = np.array([0.0, 1.0, 0.3])
    q1 = np.array([0.5, -2.0, 0.3])
    v = np.array([2.0, 1.0, 1.0])
    a = np.array([2.0, 2.0, 1.0])
    assert rest_to_rest_time_s(q0, q1, v, a) == pytest.approx(3.5)
    # Halving joint 1's move (1.5 rad: 1.5 + 0.5 = 2 s) still leaves it the slowest.
    assert rest_to_rest_time_s(q0, [0.5, -0.5, 0.3], v, a) == pytest.approx(2.0)
    # Making joint 0 the far mover moves the max to it: d = 4, v = 2, a = 2 -> 2 + 1 = 3 s.
    assert rest_to_rest_time_s(q0, [4.0, 1.0, 0.3], v, a) == pytest.approx(3.0)


def test_no_motion_takes_no_time() -> None:
    q = np.array([0.1, -0.2, 0.3])
    assert rest_to_rest_time_s(q, q, np.ones(3), np.ones(3)) == 0.0


def test_the_spline_trajectory_never_beats_the_bound() -> None:
    # A real limit-respecting trajectory (the planned pipeline's timing) cannot be faster.
    rng = np.random.default_rng(3)
    v = np.array([2.0, 2.0, 2.0, 2.0, 2.5, 2.5, 2.5])
    a = np.full(7, 8.0)
    for _ in range(10):
        q0, q1 = rng.uniform(-1.5, 1.5, (2, 7))
        traj = JointTrajectory(np.vstack([q0, q1]), v, a)
        assert traj.duration_s >= rest_to_rest_time_s(q0, q1, v, a)


@pytest.mark.parametrize(
    ("q0", "q1", "v", "a", "match"),
    [
        ([0.0, 0.0], [1.0], [1.0, 1.0], [1.0, 1.0], "one length"),
        ([0.0], [1.0], [1.0, 1.0], [1.0], "one length"),
        ([0.0], [1.0], [1.0], [1.0, 2.0], "one length"),
        ([[0.0]], [[1.0]], [[1.0]], [[1.0]], "1-D"),
        ([0.0], [1.0], [0.0], [1.0], "> 0"),
        ([0.0], [1.0], [1.0], [-1.0], "> 0"),
        ([0.0], [1.0], [np.inf], [1.0], "finite"),
        ([0.0], [np.nan], [1.0], [1.0], "finite"),
    ],
)
def test_bad_input_raises_value_error_naming_what_was_expected(
    q0: list, q1: list, v: list, a: list, match: str
) -> None:
    with pytest.raises(LimitError, match=match) as info:
        rest_to_rest_time_s(q0, q1, v, a)
    assert isinstance(info.value, ValueError)
