"""The server really runs the simulation: health and robot state over HTTP."""

from __future__ import annotations

from fastapi.testclient import TestClient

from server import Settings, create_app


def test_health_and_robot_state_from_a_running_simulation(tmp_path, wait_until) -> None:
    app = create_app(Settings(realism="ideal", pacing="realtime", rtf=5.0, data_dir=tmp_path))
    with TestClient(app) as client:
        first = client.get("/api/health").json()
        assert first["status"] == "ok" and first["estop"] is False
        wait_until(
            lambda: client.get("/api/health").json()["sim_time"] > first["sim_time"] + 0.2,
            what="simulated time to advance",
        )
        robot = client.get("/api/robot").json()
        assert len(robot["arm"]["q"]) == 7 and robot["arm"]["names"][0] == "wam_j1"
        assert len(robot["tactile"]["palm"]) == 24
