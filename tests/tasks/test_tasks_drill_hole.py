"""`drill_hole` end to end: the Fig. 8 capture, the trigger squeezed until it sounds high, the
hole at the red dot, the drill put back; and a drill that never sounds high is never pressed.

GL-free worlds: the drill is localised by depth perception; the red dot (an RGB cue) is given
by its site (`find_dot="ground_truth"`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robot import World
from robot.audio import band_rpm_range
from robot.fixtures import TOUCH_N
from robot.perception import PerceptionError
from tasks import CATALOG, execute_in_world
from tasks.drill_hole import LUMBER_HALF_HEIGHT_M, block_top_centre

FAILURES = {
    "not_found",
    "unreachable",
    "planning_failed",
    "goal_in_collision",
    "start_in_collision",
    "collision",
    "capture_failed",
    "dropped",
    "no_high_speed",
    "no_contact",
    "stalled",
    "off_dot",
    "shallow",
    "timeout",
    "estop",
    "invalid_target",
}
PARAMS = {"find_dot": "ground_truth"}
SEED = 1  # a layout whose drill the arm reaches from behind its grip
IDEAL_SEED = 0  # any seed: ideal seeds 0-14 all succeed (branch drillfix2; 5 of 15 before)
LATERAL_ERROR_M = 0.006  # perception's drill put this far off across the approach


def _drill_put_aside(ex: object, ctx: object) -> None:
    """An observer that moves the drill's localisation `LATERAL_ERROR_M` along the drill's
    own y (across the capture's approach) once, before the capture is planned."""
    bb = ctx.blackboard  # type: ignore[attr-defined]
    if "localizations" not in bb or "drill_pose" in bb or bb.get("moved_aside", False):
        return
    if "drill" not in bb["localizations"]:
        return
    loc = bb["localizations"]["drill"]
    T = np.array(loc.T_world_object, dtype=float)
    T[:3, 3] += LATERAL_ERROR_M * T[:3, 1]
    bb["localizations"] = {
        **bb["localizations"],
        "drill": dataclasses.replace(loc, T_world_object=T),
    }
    bb["moved_aside"] = True


def test_ideal_trial_drills_the_hole_at_the_dot() -> None:
    world = World("manip", seed=IDEAL_SEED, realism="ideal", use_gl=False)
    out = execute_in_world(world, "drill_hole", PARAMS, max_sim_s=90.0)
    assert out.error is None
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    st = world.fixture_state("drill")
    assert st["hole_depth_m"] >= 0.02 and not st["stalled"]
    assert out.result["heard_band"] == "high" and out.result["squeezes"] >= 2  # stepwise
    assert out.result["entry_to_dot_mm"] < 10.0
    assert st["band"] == "off"  # the trigger was let go
    assert set(out.timings) >= {"perception", "planning", "motion", "grasp"}


def test_realistic_trial_is_judged() -> None:
    world = World("manip", seed=SEED, realism="realistic", use_gl=False)
    out = execute_in_world(world, "drill_hole", PARAMS, max_sim_s=90.0)
    assert out.error is None
    assert out.success or out.failure_reason in FAILURES, out.failure_reason


def test_drill_that_only_reaches_medium_is_never_pressed() -> None:
    # Also: the drill is localised 6 mm off across the approach; the capture's sideways
    # touches measure it and centre the hand on the grip (side_shift_mm).
    world = World("manip", seed=SEED, realism="ideal", use_gl=False)
    assert world.audio is not None and world.audio.drill is not None
    src = world.audio.drill
    # This drill's full trigger gives a medium speed: the classifier will never hear "high".
    top_of_medium = band_rpm_range("medium")[1] - 100.0
    src.params = dataclasses.replace(src.params, max_rpm=top_of_medium)
    out = execute_in_world(world, "drill_hole", PARAMS, max_sim_s=90.0, on_tick=_drill_put_aside)
    assert out.error is None
    assert abs(out.result["side_shift_mm"] + LATERAL_ERROR_M * 1e3) < 1.5, out.result
    assert out.failure_reason == "no_high_speed", out.result.get("failure_detail")
    assert out.result["heard_band"] == "medium"
    st = world.fixture_state("drill")
    assert st["max_bit_force_N"] < TOUCH_N and st["hole_depth_m"] == 0.0  # never pressed


def test_bad_params_are_rejected() -> None:
    with pytest.raises(Exception, match="press_force_N"):
        CATALOG.get("drill_hole").parse({"press_force_N": 500.0})
    with pytest.raises(Exception, match="find_dot"):
        CATALOG.get("drill_hole").parse({"find_dot": "guess"})


def test_the_block_top_is_measured_in_the_cameras_own_frame() -> None:
    # The dot is placed relative to the block's top as the head camera sees both: the centre
    # found in the depth image is where the top is, and a camera believed 1 cm off sees it
    # 1 cm off alike (so the error cancels in the dot's offset from it).
    world = World("manip", seed=IDEAL_SEED, realism="ideal", use_gl=False)
    assert world.cameras is not None
    depth = world.depth_image("head_rgb")
    K, T_cam = world.cameras.intrinsics("head_rgb"), world.T_world_camera("head_rgb")
    T_block = world.body_pose("lumber")
    top = T_block[:3, 3] + T_block[:3, :3] @ np.array([0.0, 0.0, LUMBER_HALF_HEIGHT_M])
    seen = block_top_centre(depth, K, T_cam, T_block)
    assert np.linalg.norm(seen[:2] - top[:2]) < 0.002
    shift = np.array([0.008, -0.006, 0.0])
    T_off = T_cam.copy()
    T_off[:3, 3] += shift
    seen_off = block_top_centre(depth, K, T_off, T_block)
    assert np.allclose(seen_off[:2] - seen[:2], shift[:2], atol=0.001)
    with pytest.raises(PerceptionError):  # nothing of the block in view: a clear error
        block_top_centre(np.full_like(depth, np.inf), K, T_cam, T_block)
