"""Task `unlock_door`: an ideal trial unlocks the door end to end (deadbolt withdrawn, the key
left in the lock); a realistic one runs to a judged outcome; a door left unlocked is refused."""

from __future__ import annotations

from robot import World
from robot.fixtures import DEADBOLT_RELEASE_DEG, KEY_FULL_DEPTH_M
from tasks import execute_in_world

# The documented failure reasons (tasks/unlock_door.py) a realistic trial may end with.
UNLOCK_REASONS = {
    "not_found",
    "unreachable",
    "planning_failed",
    "no_grasp",
    "key_slipped",
    "no_face_contact",
    "not_inserted",
    "jammed",
    "force_limit",
    "not_turned",
    "bolt_held",
    "timeout",
}
ANNOUNCED = [
    "Search for the key",
    "Caution, moving arm",
    "Grasping the key",
    "Inserting the key",
    "Turning the key",
    "Releasing the key",
]


def test_ideal_unlock_door_succeeds_end_to_end() -> None:
    world = World("manip", seed=0, realism="ideal", use_gl=False)
    out = execute_in_world(world, "unlock_door", {"localize": "ground_truth"}, max_sim_s=90.0)
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    s = world.fixture_state("door")
    assert s["deadbolt_withdrawn"] and not s["locked"]
    assert s["cylinder_deg"] > DEADBOLT_RELEASE_DEG
    # Judged after the hand let go and backed off: the cylinder stays where the key left it,
    # so open_door can follow.
    r = out.result
    # One grasp: the hand that inserted the key turned it (no regrasp), at least as far as the
    # cylinder went (the key rolls a little in the pinch).
    assert r["deadbolt_withdrawn"] and r["turned_deg"] > DEADBOLT_RELEASE_DEG
    assert "seat_push_mm" not in r
    assert abs(r["face_depth_error_mm"]) < 5.0 and r["face_tilt_deg"] < 3.0
    assert r["insert_depth_mm"] > KEY_FULL_DEPTH_M * 1e3 - 2.0
    for phase in ("perception", "planning", "motion", "grasp"):
        assert out.timings[phase]["sim_s"] + out.timings[phase]["wall_s"] > 0.0, phase
    assert [m for m in ANNOUNCED if m in out.tree_text] == ANNOUNCED


def test_realistic_unlock_door_runs_to_a_judged_outcome() -> None:
    world = World("manip", seed=11, realism="realistic", use_gl=False)
    out = execute_in_world(world, "unlock_door", {}, max_sim_s=90.0)
    assert out.error is None, out.error
    if not out.success:
        assert out.failure_reason in UNLOCK_REASONS, out.failure_reason
        assert out.result["failure_detail"]
    else:
        assert world.fixture_state("door")["deadbolt_withdrawn"]


def test_a_door_left_unlocked_is_refused() -> None:
    world = World("manip", seed=0, realism="ideal", use_gl=False)
    out = execute_in_world(world, "unlock_door", {"lock_door": False}, max_sim_s=10.0)
    assert not out.success and out.failure_reason == "invalid_target"
    assert "not shut and locked" in out.result["failure_detail"]
