"""Walking people in the warehouse: seeded routes, smooth walking, scripting, seen by the lidar."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import World
from robot.fixtures import ROUTE_KINDS, Route, Walkers, draw_routes
from robot.perception.people import WalkerProximity
from robot.scenes import HALL_WALKER_AREA, WAREHOUSE, walker_names, warehouse_with_walkers

SCENE_4 = warehouse_with_walkers(4)


def _walkers(w: World) -> Walkers:
    wk = w.fixtures["walkers"]
    assert isinstance(wk, Walkers)
    return wk


def test_zero_walkers_is_the_plain_warehouse() -> None:
    assert warehouse_with_walkers(0) is WAREHOUSE
    assert "walkers" not in World(WAREHOUSE, seed=1, use_gl=False).fixtures
    with pytest.raises(KeyError, match="walker count"):
        warehouse_with_walkers(-1)


def test_routes_follow_the_seed_and_keep_clear() -> None:
    a = World(SCENE_4, seed=7, use_gl=False)
    b = World(SCENE_4, seed=7, use_gl=False)
    c = World(SCENE_4, seed=8, use_gl=False)
    for w in (a, b, c):
        w.run_for(3.0)
    ta, tb, tc = (_walkers(w).truth() for w in (a, b, c))
    assert ta == tb  # same seed: the same walk, bit for bit
    assert [t.pos_xy_m for t in ta] != [t.pos_xy_m for t in tc]
    b.reset(seed=8)  # a new episode draws the new seed's routes
    b.run_for(3.0)
    assert _walkers(b).truth() == tc
    # The mocap bodies are where the ground truth says.
    for t in ta:
        assert np.allclose(a.body_pose(t.name)[:2, 3], t.pos_xy_m, atol=0.02)
    for seed in range(20):
        routes = draw_routes(seed, 6, HALL_WALKER_AREA)
        assert {r.kind for r in routes[:3]} == set(ROUTE_KINDS)  # one of each kind at least
        for r in routes:
            assert HALL_WALKER_AREA.path_free(r.waypoints), (seed, r)
            assert r.speed_m_s == 0.0 or 0.5 <= r.speed_m_s <= 1.6


def test_walking_is_smooth_and_stays_on_free_floor() -> None:
    w = World(warehouse_with_walkers(6), seed=11, use_gl=False)
    wk = _walkers(w)
    prev = {t.name: t for t in wk.truth()}
    moved = set()
    for _ in range(100):  # 10 s
        w.run_for(0.1)
        for t in wk.truth():
            p = prev[t.name]
            speed = math.hypot(*t.vel_xy_m_s)
            assert speed <= 1.6 + 1e-9
            dv = math.hypot(t.vel_xy_m_s[0] - p.vel_xy_m_s[0], t.vel_xy_m_s[1] - p.vel_xy_m_s[1])
            assert dv <= 0.1 * 1.6 * 2.5 + 0.16, (t.name, dv)  # turn and accel limits per 0.1 s
            # Corners are cut a little: allow 10 cm of the 32 cm clearance.
            assert HALL_WALKER_AREA.free(np.array([t.pos_xy_m])) or _near_free(t.pos_xy_m)
            if speed > 0.3:
                moved.add(t.name)
            prev[t.name] = t
    assert len(moved) >= 3


def _near_free(xy: tuple[float, float]) -> bool:
    for dx in (-0.1, 0.0, 0.1):
        for dy in (-0.1, 0.0, 0.1):
            if HALL_WALKER_AREA.free(np.array([[xy[0] + dx, xy[1] + dy]])):
                return True
    return False


def test_a_scripted_walker_steps_out_at_its_time() -> None:
    w = World(SCENE_4, seed=2, use_gl=False)
    wk = _walkers(w)
    wk.script("walker_1", [(-2.0, -2.0), (2.0, -2.0)], 1.2, start_s=1.0)
    w.run_for(0.9)
    t = {t.name: t for t in wk.truth()}["walker_1"]
    assert np.allclose(t.pos_xy_m, (-2.0, -2.0)) and t.vel_xy_m_s == (0.0, 0.0)
    w.run_for(2.1)  # 2 s after the start: up to speed (1.5 m/s^2), heading +x
    t = {t.name: t for t in wk.truth()}["walker_1"]
    assert t.vel_xy_m_s[0] == pytest.approx(1.2, abs=1e-6) and abs(t.vel_xy_m_s[1]) < 1e-6
    w.run_for(3.0)
    t = {t.name: t for t in wk.truth()}["walker_1"]
    assert np.allclose(t.pos_xy_m, (2.0, -2.0), atol=0.03) and t.vel_xy_m_s == (0.0, 0.0)
    # Bad input is refused and changes nothing.
    before = wk.route("walker_1")
    with pytest.raises(KeyError, match="walker_9"):
        wk.script("walker_9", [(0.0, 0.0)], 1.0)
    with pytest.raises(ValueError, match="waypoints"):
        wk.script("walker_1", [(0.0, math.nan)], 1.0)
    with pytest.raises(ValueError, match="speed"):
        wk.script("walker_1", [(0.0, 0.0)], 9.0)
    assert wk.route("walker_1") is before


def test_the_lidar_sees_a_walker() -> None:
    w = World(SCENE_4, seed=2, use_gl=False)
    wk = _walkers(w)
    for k, n in enumerate(wk.names):
        wk.place(n, (3.0, -5.0 + 0.8 * k))  # out of the way
    w.run_for(0.2)  # the scanner samples at 10 Hz
    clear = w.read_sensor("lidar")
    ang = math.atan2(-1.5 - 0.0, -2.0 - 0.3)  # from the scanner (0.3 m ahead of the base)
    # Behind-left of the AGV in the open, sideways to the beam: one leg hides the other (a
    # beam at the body's centre would pass between the legs).
    wk.place("walker_0", (-2.0, -1.5), yaw_rad=ang + math.pi / 2)
    w.run_for(0.2)
    seen = w.read_sensor("lidar")
    i = int(np.argmin(np.abs((seen.angles_rad - ang + np.pi) % (2 * np.pi) - np.pi)))
    expect = math.hypot(-2.3, -1.5) - 0.1 - 0.07  # to the near leg's surface
    assert seen.ranges_m[i] == pytest.approx(expect, abs=0.15)
    assert not (clear.ranges_m[i] < expect + 0.5)
    m = w.mj_model
    assert all(m.body_mocapid[m.body(n).id] >= 0 for n in wk.names)


def test_the_agv_cannot_push_a_walker() -> None:
    w = World(warehouse_with_walkers(1), seed=0, use_gl=False, safety=False)
    wk = _walkers(w)
    wk.place("walker_0", (-2.0, 0.3))  # a leg in line with the left fork, 0.6 m behind its tip
    for _ in range(20):  # reverse into them for 2 s
        w.drive_base(-0.5, 0.0)
        w.run_for(0.1)
    assert np.allclose(w.body_pose("walker_0")[:2, 3], (-2.0, 0.3))
    assert w.contact_force_between("agv_forks", "walker_0") > 100.0  # the contact is there
    assert w.true_base_pose()[0] > -0.6  # and the AGV stopped at it (tip 1.4 m behind base)


def test_seeded_walkers_give_way_to_the_robot_and_step_aside() -> None:
    """A crossing walker whose route runs through the standing AGV stops short of it and
    turns back; a standing one beside it steps aside (scripted walkers do neither)."""
    w = World(warehouse_with_walkers(2, hall=False), seed=0, realism="ideal", use_gl=False)
    wk = w.fixtures["walkers"]
    wk.follow("walker_0", Route("cross", np.array([[4.0, -1.0], [-4.0, -1.0]]), 1.4))
    wk.follow("walker_1", Route("stand", np.array([[0.2, 1.0]]), 0.0, pingpong=False))
    prox = WalkerProximity(w, walker_names(2))
    xs, gaps = [], []
    for _ in range(60):
        w.run_for(0.2)
        gaps.append(prox.measure()[0])
        xs.append(wk.truth()[0].pos_xy_m[0])
    assert min(gaps) > 0.15, "never walked into the robot"
    assert min(xs) > -1.0 and xs[-1] > min(xs) + 0.5, "stopped short, then turned back"
    standing = wk.truth()[1]
    assert np.hypot(standing.pos_xy_m[0] - 0.2, standing.pos_xy_m[1] - 1.0) > 1.0
