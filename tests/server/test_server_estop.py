"""E-stop: the arm stops within 50 ms of simulated time, the job pauses, the latch survives a
restart until released."""

from __future__ import annotations

import numpy as np

from .conftest import Api

FAR = [1.2, 0.9, 0.8, 2.2, 0.9, 1.2, 1.5]
STOP_WITHIN_S = 0.05
STOPPED_RAD_S = 0.02


def test_estop_stops_a_moving_arm_and_pauses_the_job(api_factory, wait_until) -> None:
    # Realtime at rtf 0.25: 30 Hz state events are ~8 ms of simulated time apart, fine enough
    # to see the arm's speed 50 ms after the latch.
    api: Api = api_factory(pacing="realtime", rtf=0.25)
    job = api.submit("move_joints", {"q": FAR})
    with api.client.websocket_connect("/api/events", headers=api.op) as ws:

        def moving() -> bool:
            ev = ws.receive_json()
            return ev["type"] == "state" and np.abs(ev["data"]["arm"]["dq"]).max() > 0.3

        wait_until(moving, 30.0, poll_s=0.0, what="the arm to move fast")
        r = api.post("/api/robot/estop")
        assert r.status_code == 200 and r.json()["estop"] is True
        t_stop = r.json()["t"]
        seen_estop, speed_after = False, None
        while speed_after is None:
            ev = ws.receive_json()
            if ev["type"] == "estop":
                seen_estop = ev["data"]["estop"] is True
            if ev["type"] == "state" and ev["t"] >= t_stop + STOP_WITHIN_S:
                assert ev["t"] < t_stop + STOP_WITHIN_S + 0.02, "state events too sparse"
                speed_after = float(np.abs(ev["data"]["arm"]["dq"]).max())
                assert ev["data"]["estop"] is True
    assert seen_estop
    assert speed_after < STOPPED_RAD_S, f"arm still moving at {speed_after:.3f} rad/s"
    wait_until(lambda: api.job(job["id"])["state"] == "paused", what="the job to pause")
    r = api.post(f"/api/jobs/{job['id']}/resume")
    assert r.status_code == 409 and "e-stop" in r.json()["detail"]
    assert api.post("/api/robot/release").json()["estop"] is False
    assert api.post(f"/api/jobs/{job['id']}/resume").status_code == 200


def test_estop_latch_survives_a_restart_until_released(api_factory) -> None:
    api: Api = api_factory()
    api.post("/api/robot/estop")
    api.client.__exit__(None, None, None)  # clean stop
    again: Api = api_factory()
    assert again.client.get("/api/health").json()["estop"] is True
    job = again.submit("home")
    assert again.job(job["id"])["state"] == "queued"  # nothing starts while latched
    again.post("/api/robot/release")
    assert again.client.get("/api/health").json()["estop"] is False
