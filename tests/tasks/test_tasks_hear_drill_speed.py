"""The hear_drill_speed task in the bench World, the drill sounding on the table."""

from __future__ import annotations

import numpy as np
import pytest

from robot import World
from tasks import CATALOG, execute_in_world

DRILL_ON_TABLE_M = np.array([0.55, 0.25, 0.80])


@pytest.mark.parametrize("band", ["low", "medium", "high"])
def test_the_task_hears_each_band(band: str) -> None:
    w = World("bench", seed=3, objects=["rock"], use_gl=False)
    assert w.audio is not None
    w.audio.place_drill(DRILL_ON_TABLE_M).set_band(band)
    w.run_for(0.6)  # spin up before listening
    out = execute_in_world(w, "hear_drill_speed", {"window_s": 0.5}, max_sim_s=5.0)
    assert out.success, (out.failure_reason, out.result)
    assert out.result["heard_band"] == band and out.result["heard_margin"] > 0


def test_expecting_high_while_it_runs_medium_fails_by_name() -> None:
    w = World("bench", seed=3, objects=["rock"], use_gl=False)
    assert w.audio is not None
    w.audio.place_drill(DRILL_ON_TABLE_M).set_band("medium")
    w.run_for(0.6)
    out = execute_in_world(w, "hear_drill_speed", {"expect": "high"}, max_sim_s=5.0)
    assert not out.success and out.failure_reason == "wrong_band"
    assert out.result["heard_band"] == "medium"


def test_bad_params_are_refused() -> None:
    task = CATALOG.get("hear_drill_speed")
    for bad in ({"window_s": 0.1}, {"expect": "turbo"}, {"window": 1.0}):
        with pytest.raises(ValueError):
            task.parse(bad)
