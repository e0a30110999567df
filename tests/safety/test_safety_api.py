"""The safety layer on the API: `GET /api/robot` carries the status, and the `safety` event
stream publishes its current status to a new client and every change after it."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server import Settings, create_app

TOKEN = "safety-test-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    settings = Settings(
        scene="warehouse",
        realism="ideal",
        pacing="fast",
        console=False,
        data_dir=tmp_path / "data",
        token=TOKEN,
        allowed_hosts=["testserver", "127.0.0.1"],
        record_frames=False,
    )
    with TestClient(create_app(settings)) as c:
        yield c


def test_safety_status_and_events_reach_clients(client: TestClient) -> None:
    robot = client.get("/api/robot", headers=AUTH).json()
    assert robot["safety"]["state"] in ("clear", "warning", "protective_stop")
    assert set(robot["safety"]["fields"]) == {"protective", "warning"}
    world = client.app.state.runtime.world  # type: ignore[attr-defined]
    deadline = time.monotonic() + 60.0
    with client.websocket_connect("/api/events", headers=AUTH) as ws:
        first = None
        while first is None and time.monotonic() < deadline:
            ev = ws.receive_json()
            if ev["type"] == "safety":
                first = ev["data"]
        assert first is not None, "no safety status on connect"
        assert first["arm"]["limited"] is False
        # A camera track 1 m from the arm: the arm's limit comes on, an event says so.
        with world.lock:
            x, y, _ = world.true_base_pose()
            world.set_person_tracks([[x + 1.5, y + 0.5]])
        limited = None
        while limited is None and time.monotonic() < deadline:
            ev = ws.receive_json()
            if ev["type"] == "safety" and ev["data"]["arm"]["limited"]:
                limited = ev
        assert limited is not None, "no safety event for the arm's limit within 60 s"
        d = limited["data"]
        assert d["seq"] > first["seq"]
        assert any("person" in r for r in d["reasons"])
        assert d["arm"]["tcp_speed_max_m_s"] == pytest.approx(0.25)
        # The track is not refreshed: it expires, the limit lifts after the clear time.
        lifted = None
        while lifted is None and time.monotonic() < deadline:
            ev = ws.receive_json()
            if ev["type"] == "safety" and not ev["data"]["arm"]["limited"]:
                lifted = ev
        assert lifted is not None and lifted["t"] >= limited["t"] + 1.0
