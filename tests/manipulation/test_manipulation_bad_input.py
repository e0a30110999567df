"""Bad input: unknown objects, unreachable or off-table targets, an object already held."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from robot import BENCH_OBJECTS, World
from server.campaign import CampaignError, parse_objects, run_campaign
from server.cli import main
from tasks import CATALOG, execute_in_world


def test_unknown_object_lists_the_nine() -> None:
    with pytest.raises(ValidationError) as exc:
        CATALOG.get("grasp_and_place").parse({"object": "teapot"})
    for name in BENCH_OBJECTS:
        assert name in str(exc.value)


def test_unknown_approach_and_extra_fields() -> None:
    with pytest.raises(ValidationError):
        CATALOG.get("grasp").parse({"object": "ball", "approach": "teleport"})
    with pytest.raises(ValidationError):
        CATALOG.get("grasp").parse({"object": "ball", "speed": 3})


@pytest.mark.parametrize(
    ("params", "reason"),
    [
        ({"target_xy": [1.6, 0.0]}, "invalid_target"),
        ({"target_xy": [0.6, 0.9]}, "invalid_target"),
        ({"target": "no_such_body"}, "invalid_target"),
    ],
)
def test_bad_target_fails_before_the_arm_moves(params: dict, reason: str) -> None:
    world = World(scene="bench", seed=0, realism="ideal", objects=["ball"])
    q0 = world.state().q_arm_rad.copy()
    out = execute_in_world(world, "grasp_and_place", {"object": "ball", **params})
    assert not out.success and out.failure_reason == reason
    assert abs(world.state().q_arm_rad - q0).max() < 1e-3


def test_object_not_in_scene() -> None:
    world = World(scene="bench", seed=0, realism="ideal", objects=["ball"])
    out = execute_in_world(world, "grasp", {"object": "hammer", "localize": "ground_truth"})
    assert out.failure_reason == "not_detected"


def test_object_already_grasped() -> None:
    world = World(scene="bench", seed=1, realism="ideal", objects=["radio"])
    first = execute_in_world(world, "grasp", {"object": "radio", "localize": "ground_truth"})
    assert first.success
    again = execute_in_world(world, "grasp", {"object": "radio", "localize": "ground_truth"})
    assert again.failure_reason == "already_grasped"


def test_campaign_bad_input(tmp_path) -> None:
    with pytest.raises(CampaignError, match="known: rock"):
        parse_objects("rock,teapot")
    with pytest.raises(CampaignError):
        run_campaign(["rock"], 0, 0, 1, "planned", tmp_path)
    assert main(["bench", "grasp", "--objects", "teapot", "--out", str(tmp_path)]) == 2
