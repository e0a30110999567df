"""Transform and quaternion round trips (hypothesis)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robot import invert_transform, make_transform, matrix_to_quat_wxyz, quat_wxyz_to_matrix
from robot._spatial import rotation_about_axis, rotation_log, wxyz_to_xyzw, xyzw_to_wxyz

unit = st.floats(-1.0, 1.0, allow_nan=False)
quats = st.tuples(unit, unit, unit, unit).filter(lambda q: np.linalg.norm(q) > 0.1)


@settings(max_examples=200, deadline=None)
@given(quats)
def test_quaternion_matrix_round_trip(q: tuple[float, float, float, float]) -> None:
    q_wxyz = np.array(q) / np.linalg.norm(q)
    R = quat_wxyz_to_matrix(q_wxyz)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)
    q_back = matrix_to_quat_wxyz(R)
    # q and -q are the same rotation; the sign is only defined when w != 0.
    assert np.allclose(q_back, q_wxyz, atol=1e-9) or np.allclose(q_back, -q_wxyz, atol=1e-9)
    assert q_back[0] >= 0
    assert np.allclose(xyzw_to_wxyz(wxyz_to_xyzw(q_wxyz)), q_wxyz)


@settings(max_examples=200, deadline=None)
@given(quats, st.tuples(unit, unit, unit))
def test_transform_inverse(q: tuple[float, ...], p: tuple[float, float, float]) -> None:
    T = make_transform(quat_wxyz_to_matrix(np.array(q)), np.array(p))
    assert np.allclose(T @ invert_transform(T), np.eye(4), atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.tuples(unit, unit, unit).filter(lambda a: np.linalg.norm(a) > 0.1), st.floats(0.0, 3.1))
def test_rotation_log_inverts_axis_angle(axis: tuple[float, ...], angle: float) -> None:
    a = np.array(axis) / np.linalg.norm(axis)
    R = rotation_about_axis(a, angle)
    assert np.allclose(rotation_log(R), a * angle, atol=1e-6)
