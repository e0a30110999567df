"""The safety layer's geometry and configuration: stopping distance, fields that grow with
speed and bend with steering, and clear errors on bad configuration (no simulation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import LimitError, World
from robot.safety import Contour, SafetyConfig, SafetyConfigError, points_in_polygon, swept_field

CONTOUR = Contour(-1.4, 0.82, 0.42)


def test_stopping_distance_is_reaction_travel_plus_braking() -> None:
    cfg = SafetyConfig()
    assert cfg.reaction_s == pytest.approx(1.0 / 25.0 + 0.06)
    v = 1.0
    assert cfg.stopping_distance_m(v) == pytest.approx(v * cfg.reaction_s + v * v / (2 * 1.5))
    assert cfg.stopping_distance_m(-0.6) == cfg.stopping_distance_m(0.6)  # reverse: the same
    assert cfg.stopping_distance_m(0.0) == 0.0
    # The protective field reaches a margin past it; the warning field a second of travel more.
    assert cfg.protective_length_m(v) == pytest.approx(cfg.stopping_distance_m(v) + 0.06)
    assert cfg.warning_length_m(v) == pytest.approx(cfg.protective_length_m(v) + 1.0 + 0.3)


def test_fields_lead_in_the_direction_of_travel_and_grow_with_speed() -> None:
    cfg = SafetyConfig()
    slow = swept_field(CONTOUR, cfg.protective_length_m(0.2), 0.1, +1, 0.0)
    fast = swept_field(CONTOUR, cfg.protective_length_m(1.0), 0.1, +1, 0.0)
    assert slow[:, 0].max() == pytest.approx(0.82 + cfg.protective_length_m(0.2))
    assert fast[:, 0].max() > slow[:, 0].max() + 0.3
    assert slow[:, 0].min() == pytest.approx(0.82)  # starts at the chassis front
    assert np.abs(fast[:, 1]).max() == pytest.approx(0.52)  # the contour plus the lateral margin
    rev = swept_field(CONTOUR, 0.5, 0.1, -1, 0.0)  # reverse: behind the fork tips
    assert rev[:, 0].max() == pytest.approx(-1.4) and rev[:, 0].min() == pytest.approx(-1.9)
    assert swept_field(CONTOUR, 0.5, 0.1, 0, 0.0).shape == (0, 2)  # standing: no field
    ahead = np.array([[1.0, 0.0], [1.25, 0.0], [1.0, 0.6], [0.5, 0.0]])
    assert points_in_polygon(ahead, fast).tolist() == [True, True, False, False]


def test_a_turning_vehicles_field_bends_into_the_turn() -> None:
    left = swept_field(CONTOUR, 1.5, 0.1, +1, 1.0 / 1.5)  # turning left, radius 1.5 m
    straight = swept_field(CONTOUR, 1.5, 0.1, +1, 0.0)
    assert left[:, 1].mean() > straight[:, 1].mean() + 0.3
    # A point straight ahead at the end of the straight field is not where a left turn goes.
    assert not points_in_polygon(np.array([[0.82 + 1.4, -0.3]]), left)[0]
    assert points_in_polygon(np.array([[0.82 + 1.4, -0.3]]), straight)[0]


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"brake_decel_m_s2": 0.0}, r"brake_decel_m_s2 must be in \[0.1, 10.0\], got 0.0"),
        ({"clear_time_s": math.nan}, "clear_time_s must be in"),
        ({"scanner_rays": 10.5}, "scanner_rays must be an integer"),
        ({"arm_speed_scale": 1.5}, r"arm_speed_scale must be in \[0.01, 1.0\]"),
        ({"margin_m": "0.1"}, "margin_m must be a number"),
        ({"warning_lateral_m": 0.05}, "warning_lateral_m must be >= lateral_margin_m"),
    ],
)
def test_bad_config_is_refused_naming_the_field(kw: dict, match: str) -> None:
    with pytest.raises(SafetyConfigError, match=match):
        SafetyConfig(**kw)


def test_a_world_refuses_a_bad_safety_argument_and_tracks() -> None:
    with pytest.raises(SafetyConfigError, match=r"safety must be a SafetyConfig, None .* got dict"):
        World("warehouse", realism="ideal", use_gl=False, safety={"margin_m": 0.1})  # type: ignore[arg-type]
    bench = World("bench", realism="ideal", use_gl=False)
    assert bench.safety_status() is None  # no drive: no safety layer
    with pytest.raises(LimitError, match="has no safety layer"):
        bench.set_person_tracks([[0.0, 0.0]])
    w = World("warehouse", realism="ideal", use_gl=False)
    with pytest.raises(SafetyConfigError, match=r"N×2 array of finite world \(x, y\)"):
        w.set_person_tracks([[0.0, math.inf]])
    with pytest.raises(SafetyConfigError, match="N×2"):
        w.set_person_tracks([1.0, 2.0, 3.0])
    assert w.safety_status().state == "clear"  # unchanged


def test_resume_reference_continues_the_route_from_rest_under_the_cap() -> None:
    from robot.navigation import straight_reference
    from robot.safety import resume_reference

    ref = straight_reference(np.array([0.0, 0.0, 0.0]), np.array([4.0, 0.0, 0.0]), 1.0)
    # Stopped 1.5 m along, about when the reference got there.
    t_there = float(np.interp(1.5, ref.poses[:, 0], ref.t_s))
    new = resume_reference(ref, t_there, np.array([1.5, 0.02, 0.0]), 0.0, speed_cap_m_s=0.3)
    assert new.poses[0, 0] == pytest.approx(1.5, abs=0.03)  # from where it stands
    np.testing.assert_allclose(new.poses[-1], ref.poses[-1])  # to the same end
    assert new.speed_m_s[0] == 0.0 and np.max(np.abs(new.speed_m_s)) <= 0.3 + 1e-9
    assert np.all(np.diff(new.t_s) >= 0.0) and new.t_s[0] == 0.0
    # Accelerating from rest at no more than the reference's own rate.
    v, s = np.abs(new.speed_m_s), new.poses[:, 0] - new.poses[0, 0]
    assert np.all(v**2 <= 2 * 0.64 * s + 1e-6)
    assert new.duration_s >= (4.0 - 1.5) / 0.3  # slower than the cap allows is impossible


def test_safety_false_builds_no_layer_for_bare_physics_tests() -> None:
    w = World("warehouse", realism="ideal", use_gl=False, safety=False)
    assert w.safety is None and w.safety_status() is None
    assert w.state().safety is None
    with pytest.raises(SafetyConfigError, match="got bool"):
        World("warehouse", realism="ideal", use_gl=False, safety=True)
