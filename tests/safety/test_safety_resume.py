"""A protective stop in the middle of a turning route (a walker steps in front of the forklift
as it swings out of its start towards the lower aisle, stands, then walks off): the drive holds,
resumes on the rest of its route and still arrives within the navigation tolerances, never
`lost` (a stop brakes harder than the reference decelerates, mid-turn; the resume re-times the
rest of the route, and a base that fell off it re-plans)."""

from __future__ import annotations

import numpy as np

from robot import World
from robot.fixtures import Walkers
from robot.scenes import warehouse_with_walkers
from tasks import execute_in_world

SCENE = warehouse_with_walkers(1)


def test_a_stop_mid_turn_resumes_and_arrives() -> None:
    w = World(SCENE, seed=0, realism="ideal", use_gl=False)
    wk = w.fixtures["walkers"]
    assert isinstance(wk, Walkers)
    # Beside the route where the forklift leaves its turn at full speed; steps onto it as it
    # comes, stands in the way, then walks off to the south-east (away from the route).
    wk.place("walker_0", (-2.6, -2.6), yaw_rad=np.pi / 2)
    wk.script("walker_0", [(-2.6, -2.6), (-2.5, -1.45)], 1.2, start_s=5.5)
    wk.script("walker_0", [(-2.5, -1.45), (-2.5, -1.45), (-1.6, -3.2)], 1.2, start_s=10.0)
    states: list[str] = []
    step = w.step

    def watched(n: int = 1) -> None:
        step(n)
        states.append(w.safety_status().state)

    w.step = watched  # type: ignore[method-assign]
    out = execute_in_world(
        w,
        "navigate_to",
        {"pose": [-5.5, -2.5, 180.0], "tolerance_m": 0.1, "tolerance_deg": 5.0},
        max_sim_s=60.0,
    )
    assert "protective_stop" in states  # it was stopped on the way ...
    assert out.result["safety_holds"] >= 1
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))  # ... and arrived
    assert out.result["end_pos_err_m"] <= 0.1 and out.result["end_yaw_err_deg"] <= 5.0
