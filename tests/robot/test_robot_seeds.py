"""Seeds: any integer in [0, 2**63), narrowed per library by hashing, never truncation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot import SEED_LIMIT, ConfigurationError, check_seed, derive_seed
from robot.perception import fit_table_plane

SEEDS = st.integers(min_value=0, max_value=SEED_LIMIT - 1)


@settings(max_examples=300, deadline=None)
@given(SEEDS, st.text(max_size=12), st.integers(1, 64))
def test_derived_seeds_are_in_range_and_repeatable(seed: int, label: str, bits: int) -> None:
    s = derive_seed(seed, label, bits=bits)
    assert 0 <= s < 2**bits
    assert s == derive_seed(seed, label, bits=bits)
    assert check_seed(seed) == seed


@settings(max_examples=200, deadline=None)
@given(SEEDS)
def test_hashing_not_truncation(seed: int) -> None:
    """Seeds equal in their low 32 bits get unrelated 32-bit seeds (truncation would tie them)."""
    other = (seed + 2**32) % SEED_LIMIT
    assert derive_seed(seed, "x") != derive_seed(other, "x")
    assert derive_seed(seed, "table_plane") != derive_seed(seed, "view", 0)
    assert derive_seed(seed, "ab", "c") != derive_seed(seed, "a", "bc")


@pytest.mark.parametrize("bad", [-1, SEED_LIMIT, 2**64, True, 1.0, "3", None])
def test_bad_seeds_are_refused_naming_the_range(bad: object) -> None:
    with pytest.raises(ConfigurationError, match=r"\[0, 2\*\*63\)"):
        check_seed(bad)


def _table_cloud() -> np.ndarray:
    """A noisy table with half its points lifted (objects): RANSAC has real choices to make."""
    rng = np.random.default_rng(0)
    n = 20000
    p = np.c_[rng.uniform(0, 1, n), rng.uniform(0, 1, n), 0.75 + rng.normal(0, 0.003, n)]
    p[: n // 2, 2] += rng.uniform(0.0, 0.04, n // 2)
    return p


@settings(max_examples=10, deadline=None)
@given(SEEDS)
def test_table_plane_takes_any_seed_and_repeats_bit_for_bit(seed: int) -> None:
    """open3d's segment_plane, seeded alike, gave different planes in 3-4 calls out of 40 on
    this cloud; a trial's perception must repeat exactly."""
    p = _table_cloud()
    first = fit_table_plane(p, 0.75, 0.003, seed=seed)
    for _ in range(5):
        again = fit_table_plane(p, 0.75, 0.003, seed=seed)
        assert np.array_equal(again.normal, first.normal) and again.d == first.d
        assert np.array_equal(again.inliers, first.inliers)
    assert abs(first.d + 0.75) < 2e-3 and first.normal[2] > 0.9999
