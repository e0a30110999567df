"""The safety layer brakes the forklift inside the World's control step, whatever it is told:
a drive commanded at full speed toward a person standing in the warehouse (`person_b`, a
capsule of radius 0.22 m at (1.6, -2.8)) slows in the warning field, stops in the protective
field within the stopping distance, and drives on only after the fields stayed clear."""

from __future__ import annotations

import math

import pytest

from robot import World
from robot.safety import SafetyConfig

PERSON_X_M = 1.6 - 0.22  # the near face of person_b along y = -2.8
START = [-2.2, -2.8, 0.0]  # 2.4 m of free floor between the vehicle and the person


def gap_m(world: World) -> float:
    """Free floor between the person and the vehicle's front: the chassis, or the arm where
    it reaches out farther (at home its tool is 0.81 m ahead of the base, the chassis 0.27)."""
    front = world.safety.contour_now.x_front_m
    assert front > 0.7  # the arm's reach counts
    return PERSON_X_M - (world.true_base_pose()[0] + front)


def drive_at_person(world: World, seconds: float) -> list[tuple[float, str, float, float]]:
    """Command full speed once (a navigator gone wrong) and log (t, state, speed, gap) every
    control period."""
    world.teleport_base(START)
    world.drive_base(1.0, 0.0)
    log = []
    for _ in range(round(seconds / world.control_period_s)):
        world.step()
        s = world.safety_status()
        assert s is not None
        log.append((world.now(), s.state, world.base_drive.state.speed_m_s, gap_m(world)))
    return log


def test_full_speed_at_a_person_stops_within_the_stopping_distance() -> None:
    # No warning slow-down (its cap above top speed): the protective field alone must do it.
    cfg = SafetyConfig(warning_speed_m_s=5.0)
    w = World("warehouse", seed=0, realism="ideal", use_gl=False, safety=cfg)
    log = drive_at_person(w, 5.0)
    first = next(i for i, e in enumerate(log) if e[1] == "protective_stop")
    # The stop took effect a brake latency after the scan that saw the intrusion; from that
    # scan to standstill the vehicle may cover at most the stopping distance (which also
    # allows the scan period before it).
    status_t = w.safety_status().t_s
    assert status_t > log[first][0] - 1.0
    i_scan = next(
        i for i, e in enumerate(log) if e[0] >= log[first][0] - cfg.brake_latency_s - 1e-9
    )
    v0, gap0 = log[i_scan][2], log[i_scan][3]
    assert v0 > 0.9  # it arrived at (nearly) full speed
    end = log[-1]
    assert end[1] == "protective_stop" and end[2] == 0.0  # stopped and held
    assert gap0 - end[3] <= cfg.stopping_distance_m(v0) + 1e-3
    assert end[3] > 0.02  # and it never reached the person
    assert w.safety_status().protective_stops == 1
    assert "protective field" in w.safety_status().reasons[0]


def test_warning_field_caps_the_speed_then_the_protective_field_stops() -> None:
    w = World("warehouse", seed=0, realism="ideal", use_gl=False)
    cfg = w.safety.config
    log = drive_at_person(w, 8.0)
    states = [e[1] for e in log]
    assert states.index("warning") < states.index("protective_stop")
    i_warn = states.index("warning")
    assert log[i_warn][2] > 0.8  # fast when the warning field reached the person
    # Within braking time of the cap taking effect the speed is at most the cap.
    settle = round((1.0 / cfg.brake_decel_m_s2 + 0.01) / w.control_period_s)
    capped = [e[2] for e in log[i_warn + settle : states.index("protective_stop")]]
    assert capped and max(capped) <= cfg.warning_speed_m_s + 1e-9
    assert log[-1][2] == 0.0 and log[-1][3] > 0.02
    # Stopped at the crawl, it stands closer than a full-speed stop would have left it.
    assert log[-1][3] < 0.3


def test_resumes_only_after_the_fields_stayed_clear() -> None:
    w = World("warehouse", seed=0, realism="ideal", use_gl=False)
    cfg = w.safety.config
    drive_at_person(w, 8.0)
    assert w.safety_status().state == "protective_stop"
    # The person is gone (the vehicle taken elsewhere): the stop holds clear_time_s more.
    w.teleport_base([-2.2, 2.5, 0.0])  # the upper aisle, nobody ahead
    w.drive_base(0.5, 0.0)
    t_clear = w.now()
    while w.safety_status().state != "clear" and w.now() < t_clear + 5.0:
        assert w.base_drive.state.speed_m_s == 0.0 or w.safety_status().state == "clear"
        w.step()
    held = w.now() - t_clear
    assert cfg.clear_time_s - 0.05 <= held <= cfg.clear_time_s + 0.2
    w.run_for(1.0)
    assert w.base_drive.state.speed_m_s == pytest.approx(0.5)  # driving again
    assert math.isclose(w.safety_status().field_speed_m_s, 0.5, abs_tol=1e-6)
