"""Named zones are goals `navigate_to` can reach: each zone's pose is a valid goal the planner
finds a route to from the start, the route is drivable (no heading kinks the optimiser could
leave where a segment runs at the turning limit), and the drives arrive: to the pickup zone
across the hall, and to the loading zone where the forklift starts (no manoeuvre at all)."""

from __future__ import annotations

import math

import numpy as np

from robot import World
from robot.navigation import FORKLIFT, Navigator
from tasks import execute_in_world


def _max_turn_rate(poses: np.ndarray) -> float:
    """The largest heading change per metre between consecutive reference samples [1/m]."""
    ds = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    dyaw = np.abs(np.diff(np.unwrap(poses[:, 2])))
    moving = ds > 1e-4
    return float(np.max(dyaw[moving] / ds[moving]))


def test_every_zone_is_a_valid_goal_with_a_drivable_route_from_the_start() -> None:
    w = World("warehouse", seed=0, realism="ideal", use_gl=False)
    nav = Navigator(w)
    for _ in range(25):  # a first fix, as navigate_to's localise leaf takes it
        nav.localise()
        w.step(1)
    for zone in w.scene_spec.zones:
        goal = nav.zone_pose(zone.name)
        nav.check_goal(goal)  # raises NavigationError where the footprint would not fit
        if math.hypot(*(goal[:2] - nav.pose[:2])) < 0.05:
            continue  # the loading zone: the forklift stands there (see the drive below)
        ref = nav.plan(goal)
        # The turning limit with room for the sampling (the old optimiser left 19 /m kinks).
        assert _max_turn_rate(ref.poses) <= 2.0 * FORKLIFT.curvature_max_1_m, zone.name
        assert np.allclose(ref.poses[-1][:2], goal[:2], atol=1e-6)


def test_navigate_to_the_pickup_zone_arrives() -> None:
    w = World("warehouse", seed=0, realism="ideal", use_gl=False)
    out = execute_in_world(w, "navigate_to", {"zone": "pickup"}, max_sim_s=60.0)
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    assert out.result["end_pos_err_m"] <= 0.05 and out.result["end_yaw_err_deg"] <= 3.0


def test_navigate_to_the_loading_zone_from_the_start_needs_no_route() -> None:
    w = World("warehouse", seed=0, realism="ideal", use_gl=False)
    out = execute_in_world(w, "navigate_to", {"zone": "loading"}, max_sim_s=10.0)
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    assert out.result["end_yaw_err_deg"] <= 3.0
    assert out.result["lattice_ms"] is None  # it did not plan a manoeuvre to where it was
