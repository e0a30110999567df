"""Task `open_door` on the manip scene: an ideal trial opens the door end to end (perception
check included), a realistic one runs to a judged outcome, a locked door fails `locked` with
the lever turned (the deadbolt, not the latch, holds it); bad input."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from robot import World
from robot.fixtures import DOOR_HANDLE_GRIP_DOOR_M, LATCH_RELEASE_DEG
from tasks import CATALOG, TaskError, TaskOutcome, execute_in_world
from tasks.open_door import PALM_TO_BAR_M, SUCCESS_DEG, OpenDoorParams, lever_grasp_pose

# The documented failure reasons (tasks/open_door.py) a realistic trial may end with.
DOOR_FAILURES = {
    "not_found",
    "unreachable",
    "planning_failed",
    "no_grasp",
    "latch_held",
    "locked",
    "door_stuck",
    "slipped",
    "not_released",
    "not_opened",
    "timeout",
    # the planner's own reasons, passed on (tasks/open_door.py): seed 3's layout puts the
    # drill in the arm's way to the lever
    "goal_in_collision",
    "start_in_collision",
    "collision",
}


def _run(seed: int, realism: str, params: dict | None = None) -> tuple[World, TaskOutcome]:
    world = World("manip", seed=seed, realism=realism, use_gl=False)
    return world, execute_in_world(world, "open_door", params or {}, max_sim_s=60.0)


def test_open_door_ideal_succeeds_end_to_end() -> None:
    world, out = _run(0, "ideal")
    assert out.error is None, out.error
    assert out.success, out.result.get("failure_detail")
    s = world.fixture_state("door")
    assert s["latch_releases"] >= 1 and s["max_door_angle_deg"] >= SUCCESS_DEG
    # The task's own sensing (the hand) agrees with the door's ground truth.
    assert out.result["lever_deg_sensed"] > LATCH_RELEASE_DEG
    assert abs(out.result["door_deg_sensed"] - s["max_door_angle_deg"]) < 3.0
    assert out.result["door_points"] > 0 and abs(out.result["door_face_offset_mm"]) < 5.0
    # Let go: the closer shut the door again and the hand is off the handle.
    assert s["door_angle_deg"] < 1.0 and out.result["hand_to_handle_mm"] > 100.0
    for phase in ("perception", "planning", "motion", "grasp"):
        assert out.timings[phase]["sim_s"] > 0.0 or out.timings[phase]["wall_s"] > 0.0, phase


def test_open_door_realistic_trial_is_judged() -> None:
    _, out = _run(3, "realistic")
    assert out.error is None, out.error
    assert out.success or out.failure_reason in DOOR_FAILURES, (out.failure_reason, out.result)
    assert "max_door_angle_deg" in out.result or out.failure_reason in DOOR_FAILURES


def test_a_locked_door_fails_locked_with_the_latch_released() -> None:
    world, out = _run(0, "ideal", {"locked": True})
    assert out.error is None, out.error
    assert not out.success and out.failure_reason == "locked", out.result.get("failure_detail")
    s = world.fixture_state("door")
    assert s["locked"] and s["latch_releases"] >= 1 and s["max_door_angle_deg"] < 1.0


def test_grasp_pose_faces_the_leaf_with_the_bar_between_the_fingers() -> None:
    world = World("manip", seed=0, realism="ideal", use_gl=False)
    T_door = world.body_pose("door")
    T = lever_grasp_pose(T_door)
    grip = world.site_pose("door_handle_grip")[:3, 3]
    np.testing.assert_allclose(
        T_door[:3, :3] @ np.array(DOOR_HANDLE_GRIP_DOOR_M) + T_door[:3, 3], grip, atol=1e-9
    )
    # the palm toward the leaf (tool z into the door), the bar on the palm axis
    assert np.dot(T[:3, 2], T_door[:3, 1]) == pytest.approx(-1.0)
    np.testing.assert_allclose(T[:3, 3] + PALM_TO_BAR_M * T[:3, 2], grip, atol=1e-9)


def test_bad_input() -> None:
    with pytest.raises(TaskError, match="manip"):
        CATALOG.check_scene("open_door", World("bench", use_gl=False).scene_spec)
    with pytest.raises(ValidationError):
        OpenDoorParams.model_validate({"open_deg": 20.0})  # below what the judge needs
    with pytest.raises(ValidationError):
        OpenDoorParams.model_validate({"grip_torque_scale": 0.0})
    with pytest.raises(ValidationError):
        OpenDoorParams.model_validate({"locked": "maybe"})
