"""The server really runs the simulation: health and robot state over HTTP."""

from __future__ import annotations

from .conftest import Api


def test_health_and_robot_state_from_a_running_simulation(api_factory, wait_until) -> None:
    api: Api = api_factory(pacing="realtime", rtf=5.0)
    first = api.client.get("/api/health").json()
    assert first["status"] == "ok" and first["estop"] is False and first["mode"] == "realtime"
    wait_until(
        lambda: api.client.get("/api/health").json()["sim_time"] > first["sim_time"] + 0.2,
        what="simulated time to advance",
    )
    robot = api.client.get("/api/robot", headers=api.viewer).json()
    assert len(robot["arm"]["q"]) == 7 and robot["arm"]["names"][0] == "wam_j1"
    assert len(robot["tactile"]["palm"]) == 24
    assert robot["t"] > first["sim_time"]
