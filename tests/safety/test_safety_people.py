"""A walker (robot.fixtures.Walkers) stepping into the forklift's path: the safety layer stops
the vehicle within its stopping distance; `navigate_to` holds through the stop and, once the
walker has left and the fields stayed clear, resumes and arrives."""

from __future__ import annotations

import numpy as np

from robot import World
from robot.fixtures import Walkers
from robot.safety import SafetyConfig
from robot.scenes import warehouse_with_walkers
from tasks import execute_in_world

SCENE = warehouse_with_walkers(1)
LEG_M = 0.1 + 0.07  # a walker's legs: capsules of 0.07 m, 0.1 m either side of its centre


def walkers(world: World) -> Walkers:
    wk = world.fixtures["walkers"]
    assert isinstance(wk, Walkers)
    return wk


def walker_gap_m(world: World) -> float:
    """Free floor between walker_0 (its legs, facing along x) and the vehicle's front."""
    (t,) = walkers(world).truth()
    front = world.true_base_pose()[0] + world.safety.contour_now.x_front_m
    return float(t.pos_xy_m[0] - LEG_M - front)


def test_a_person_stepping_into_the_protective_field_stops_the_agv_in_time() -> None:
    cfg = SafetyConfig(warning_speed_m_s=5.0)  # no slow-down: the protective stop alone
    w = World(SCENE, seed=0, realism="ideal", use_gl=False, safety=cfg)
    wk = walkers(w)
    wk.place("walker_0", (1.0, -1.9), yaw_rad=-np.pi / 2)  # beside the lane, facing it
    w.teleport_base([-2.2, -2.8, 0.0])
    w.drive_base(1.0, 0.0)  # full speed down the lane, never told to stop
    w.run_for(1.1)  # nearly up to speed
    assert w.base_drive.state.speed_m_s > 0.85 and w.safety_status().state != "protective_stop"
    # 1.6 m ahead of the vehicle's front it starts to step into the lane (and stays there):
    # it reaches the field's edge ~0.65 s later, the vehicle ~0.6 m from it.
    wk.script("walker_0", [(1.0, -2.8)], 1.6, place=False)
    log = []
    for _ in range(round(3.0 / w.control_period_s)):
        w.step()
        s = w.safety_status()
        log.append((w.now(), s.state, w.base_drive.state.speed_m_s, walker_gap_m(w), s.t_s))
    i_stop = next(i for i, e in enumerate(log) if e[1] == "protective_stop")
    t_scan = log[i_stop][4] - cfg.brake_latency_s  # the scan that saw the walker
    i_scan = next(i for i, e in enumerate(log) if e[0] >= t_scan - 1e-9)
    v0 = log[i_scan][2]
    assert v0 > 0.9
    end = log[-1]
    assert end[1] == "protective_stop" and end[2] == 0.0
    travelled = log[i_scan][3] - end[3]  # the walker stands: the gap shrinks by the travel
    assert 0.0 < travelled <= cfg.stopping_distance_m(v0) + 1e-3
    assert min(e[3] for e in log) > 0.0  # never touched


def test_navigate_to_holds_for_a_person_and_resumes_when_they_leave() -> None:
    w = World(SCENE, seed=0, realism="ideal", use_gl=False)
    wk = walkers(w)
    wk.place("walker_0", (-0.3, -0.9), yaw_rad=-np.pi / 2)
    w.teleport_base([-2.2, -2.8, 0.0])
    # It steps into the route as the vehicle sets off, stands there, then walks away.
    wk.script("walker_0", [(-0.3, -0.9), (-0.3, -2.8)], 1.2, start_s=0.6)
    wk.script("walker_0", [(-0.3, -2.8), (-0.3, -2.8), (-0.3, -0.6)], 1.2, start_s=6.0)
    out = execute_in_world(
        w,
        "navigate_to",
        {"pose": [-0.2, -2.8, 0.0], "tolerance_m": 0.1, "tolerance_deg": 5.0},
        max_sim_s=40.0,
    )
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    assert out.result["safety_holds"] >= 1  # it waited in a protective stop
    assert w.safety_status().protective_stops >= 1
    assert w.safety_status().state in ("clear", "warning")


def test_navigate_to_fails_with_safety_stop_when_a_person_stays_in_the_way() -> None:
    # person_b stands on the lane (the map does not know people: the route runs through them).
    w = World("warehouse", seed=0, realism="ideal", use_gl=False)
    w.teleport_base([-2.2, -2.8, 0.0])
    out = execute_in_world(
        w, "navigate_to", {"pose": [2.6, -2.8, 0.0], "safety_timeout_s": 3.0}, max_sim_s=40.0
    )
    assert not out.success and out.failure_reason == "safety_stop"
    assert "protective stop for 3 s" in out.result["failure_detail"]
    front = w.true_base_pose()[0] + w.safety.contour_now.x_front_m
    assert 0.0 < (1.6 - 0.22) - front < 0.3  # it stood just short of them
