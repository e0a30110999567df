"""Mapped racks and walls don't stop the forklift on a normal route: `navigate_to` down the
lower aisle passes within centimetres of static structure (the planner's clearance is a few
centimetres) with no protective stop and no hold, its end pose as without a safety layer's
interference (the same tolerance the navigation tests use)."""

from __future__ import annotations

import numpy as np

from robot import World
from robot.navigation import FORKLIFT, Navigator
from tasks import execute_in_world


def test_a_normal_aisle_route_is_not_stopped_by_the_racks() -> None:
    w = World("warehouse", seed=0, realism="ideal", use_gl=False)
    grid = Navigator(w).map  # the static map, for measuring the clearance the route kept
    P = FORKLIFT
    xs = np.linspace(P.fork_x_m[0], P.body_x_m[1], 12)
    ys = np.linspace(-P.body_half_width_m, P.body_half_width_m, 6)
    outline = np.array(
        [[x, y] for x in xs for y in (ys[0], ys[-1])]
        + [[x, y] for y in ys for x in (xs[0], xs[-1])]
    )
    clearance: list[float] = []
    states: set[str] = set()
    step = w.step

    def watched(n: int = 1) -> None:
        step(n)
        pose = w.true_base_pose()
        c, s = np.cos(pose[2]), np.sin(pose[2])
        pts = pose[:2] + outline @ np.array([[c, s], [-s, c]])
        clearance.append(float(grid.distance(pts).min()))
        states.add(w.safety_status().state)

    w.step = watched  # type: ignore[method-assign]
    out = execute_in_world(
        w, "navigate_to", {"pose": [-5.5, -2.5, 180.0], "tolerance_m": 0.1, "tolerance_deg": 5.0}
    )
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    assert min(clearance) < 0.2  # it did pass close to static structure ...
    assert "protective_stop" not in states and out.result["safety_holds"] == 0  # ... unstopped
    assert w.safety_status().protective_stops == 0
