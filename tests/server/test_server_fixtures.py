"""The robot's published state carries each scene fixture's ground truth (`fixtures`), on
GET /api/robot and in the 30 Hz `state` event; a scene without fixtures publishes none."""

from __future__ import annotations

from collections.abc import Callable

from .conftest import Api

STAPLER_KEYS = {"staples_driven", "armed", "arm_angle_rad", "at_bottom", "closing_force_N"}
FLASHLIGHT_KEYS = {"on", "toggles", "button_travel_m"}
PHONE_KEYS = {"hook_pressed", "handset_in_cradle", "hook_travel_m", "presses"}
DOOR_KEYS = {"door_angle_deg", "lever_deg", "latch_released", "cylinder_deg", "locked"}


def test_manip_state_has_the_four_fixtures(api_factory: Callable[..., Api]) -> None:
    api = api_factory(scene="manip")
    r = api.client.get("/api/robot", headers=api.viewer)
    assert r.status_code == 200, r.text
    fixtures = r.json()["fixtures"]
    assert set(fixtures) == {"stapler", "flashlight", "phone", "door"}
    assert set(fixtures["stapler"]) >= STAPLER_KEYS
    assert set(fixtures["flashlight"]) >= FLASHLIGHT_KEYS
    assert set(fixtures["phone"]) >= PHONE_KEYS
    assert set(fixtures["door"]) >= DOOR_KEYS
    assert fixtures["flashlight"]["on"] is False and fixtures["stapler"]["staples_driven"] == 0
    # The ground truth the judges read, not a copy made up for the console.
    world = api.client.app.state.runtime.world  # type: ignore[attr-defined]
    assert fixtures["phone"]["hook_pressed"] == world.fixture_state("phone")["hook_pressed"]

    with api.client.websocket_connect("/api/events", headers=api.viewer) as ws:
        for _ in range(50):
            msg = ws.receive_json()
            if msg["type"] == "state":
                break
        assert msg["type"] == "state"
        assert set(msg["data"]["fixtures"]) == {"stapler", "flashlight", "phone", "door"}
        assert set(msg["data"]["fixtures"]["flashlight"]) >= FLASHLIGHT_KEYS


def test_a_scene_without_fixtures_publishes_none(api: Api) -> None:
    r = api.client.get("/api/robot", headers=api.viewer)
    assert r.status_code == 200, r.text
    assert r.json()["fixtures"] == {}
