"""The hierarchy is strict and matches the exact level-by-level cascade; infeasible levels leave
the least slack (eq. 3); bad rows are refused with a clear error."""

from __future__ import annotations

from typing import Literal

import numpy as np
import pytest

from robot import RobotError
from robot.grasping import GraspingError, Rows, level_violation, solve_hierarchy

N = 7
BACKEND_NAMES: tuple[Literal["daqp", "quadprog"], ...] = ("daqp", "quadprog")


def _random_levels(rng: np.random.Generator, sizes: tuple[int, ...] = (20, 20, 20)) -> list[Rows]:
    levels = []
    for m in sizes:
        A = rng.normal(size=(m, N))
        c = rng.normal(size=m) * 2
        w = np.abs(rng.normal(size=m))
        kind = rng.integers(0, 3, m)
        lo = np.where(kind == 0, -np.inf, c - w)
        hi = np.where(kind == 1, np.inf, c + w)
        eq = rng.random(m) < 0.15
        lo[eq] = hi[eq] = c[eq]
        levels.append(Rows(A, lo, hi))
    return levels


def _normed_slack(rows: Rows, qd: np.ndarray) -> float:
    # The quantity eq. 3 minimises: slack in row-normalised units.
    v = level_violation(rows, qd) / np.linalg.norm(rows.A, axis=1)
    return float(v @ v)


@pytest.mark.parametrize("sizes", [(20, 20, 20), (7, 6, 7), (3, 4, 7)])
def test_daqp_matches_quadprog_cascade_lexicographically(sizes: tuple[int, ...]) -> None:
    rng = np.random.default_rng(sum(sizes))
    for _ in range(40):
        levels = _random_levels(rng, sizes)
        a = solve_hierarchy(levels, N, "daqp")
        b = solve_hierarchy(levels, N, "quadprog")
        assert a.ok and b.ok
        for rows in levels:
            sa, sb = _normed_slack(rows, a.qd), _normed_slack(rows, b.qd)
            # Equal level by level (a lower level never bought at a higher one's expense).
            assert sa == pytest.approx(sb, rel=1e-4, abs=1e-6)


def test_lower_level_never_degrades_a_higher_one() -> None:
    rng = np.random.default_rng(42)
    for _ in range(30):
        levels = _random_levels(rng, (8, 10, 7))
        full = solve_hierarchy(levels, N)
        for p in range(1, len(levels)):
            prefix = solve_hierarchy(levels[:p], N, "quadprog")
            # Level p's optimum over the prefix is what the full stack must still achieve.
            assert _normed_slack(levels[p - 1], full.qd) <= _normed_slack(
                levels[p - 1], prefix.qd
            ) + 1e-5 * (1 + _normed_slack(levels[p - 1], prefix.qd))


def test_feasible_levels_are_met_exactly_and_the_last_one_regularises() -> None:
    # Level 1: qd0 <= -1 (one-sided); level 2: qd1 = 3 (equality); level 3: qd = 0.
    e = np.eye(N)
    levels = [
        Rows(e[:1], np.array([-np.inf]), np.array([-1.0])),
        Rows(e[1:2], np.array([3.0]), np.array([3.0])),
        Rows(e, np.zeros(N), np.zeros(N)),
    ]
    for backend in BACKEND_NAMES:
        r = solve_hierarchy(levels, N, backend)
        expected = np.zeros(N)
        expected[0], expected[1] = -1.0, 3.0
        np.testing.assert_allclose(r.qd, expected, atol=1e-6)
        # up to the freeze tolerance (>= the solvers' feasibility tolerance)
        assert np.all(r.slacks[0] < 1e-6) and np.all(r.slacks[1] < 1e-6)


@pytest.mark.parametrize("backend", BACKEND_NAMES)
def test_infeasible_top_level_leaves_least_squares_slack(
    backend: Literal["daqp", "quadprog"],
) -> None:
    """Eq. 3: qd0 <= -1 and qd0 >= 1 cannot both hold; min ||w|| splits it (qd0 = 0, w = 1, 1),
    and the next level is still solved in the freedom left (qd1 = 3)."""
    e = np.eye(N)
    levels = [
        Rows(np.vstack([e[0], e[0]]), np.array([-np.inf, 1.0]), np.array([-1.0, np.inf])),
        Rows(e[1:2], np.array([3.0]), np.array([3.0])),
        Rows(e, np.zeros(N), np.zeros(N)),
    ]
    r = solve_hierarchy(levels, N, backend)
    assert r.ok
    assert r.qd[0] == pytest.approx(0.0, abs=1e-6)
    assert r.qd[1] == pytest.approx(3.0, abs=1e-6)
    np.testing.assert_allclose(r.slacks[0], [1.0, 1.0], atol=1e-6)
    # Weighted rows: 2 qd0 <= -2 (normalised: qd0 <= -1) against qd0 >= 3: split at 1.
    levels[0] = Rows(
        np.vstack([2 * e[0], e[0]]), np.array([-np.inf, 3.0]), np.array([-2.0, np.inf])
    )
    r = solve_hierarchy(levels, N, backend)
    assert r.qd[0] == pytest.approx(1.0, abs=1e-6)
    np.testing.assert_allclose(r.slacks[0], [4.0, 2.0], atol=1e-5)  # in each row's own units


def test_infeasible_middle_level_keeps_the_top_level_exact() -> None:
    e = np.eye(N)
    levels = [
        Rows(e[:1], np.array([-0.5]), np.array([0.5])),  # hard box on qd0
        Rows(e[:1], np.array([2.0]), np.array([2.0])),  # wants qd0 = 2: best is 0.5
        Rows(e, np.zeros(N), np.zeros(N)),
    ]
    for backend in BACKEND_NAMES:
        r = solve_hierarchy(levels, N, backend)
        assert r.qd[0] == pytest.approx(0.5, abs=1e-6)
        assert r.slacks[0][0] < 1e-7
        assert r.slacks[1][0] == pytest.approx(1.5, abs=1e-6)


def test_zero_rows_and_empty_levels_are_harmless() -> None:
    e = np.eye(N)
    levels = [
        Rows(np.zeros((0, N)), np.zeros(0), np.zeros(0)),
        Rows(np.vstack([np.zeros(N), e[2]]), np.array([-1.0, 0.3]), np.array([1.0, 0.3])),
        Rows(e, np.zeros(N), np.zeros(N)),
    ]
    for backend in BACKEND_NAMES:
        r = solve_hierarchy(levels, N, backend)
        assert r.ok and r.qd[2] == pytest.approx(0.3, abs=1e-6)
        assert r.slacks[0].shape == (0,)


def test_bad_input_is_refused_clearly() -> None:
    e = np.eye(N)
    good = Rows(e, np.zeros(N), np.zeros(N))
    with pytest.raises(GraspingError, match="unknown HQP backend 'osqp'; known: daqp, quadprog"):
        solve_hierarchy([good], N, "osqp")  # type: ignore[arg-type]
    with pytest.raises(GraspingError, match=r"expected A \(m×7\)"):
        solve_hierarchy([Rows(np.eye(3), np.zeros(3), np.zeros(3))], N)
    with pytest.raises(GraspingError, match="NaN"):
        solve_hierarchy([Rows(e, np.full(N, np.nan), np.zeros(N))], N)
    with pytest.raises(GraspingError, match="inverted bounds"):
        solve_hierarchy([Rows(e, np.ones(N), np.zeros(N))], N)
    with pytest.raises(GraspingError, match="at least one level"):
        solve_hierarchy([], N)
    assert issubclass(GraspingError, RobotError)
