"""Jobs over HTTP: each first task really moves the robot; the job state machine; 404/409/422."""

from __future__ import annotations

import numpy as np
import pytest

from robot import quat_wxyz_to_matrix

from .conftest import Api

TERMINAL = {"succeeded", "failed", "cancelled", "interrupted"}


def wait_state(api: Api, job_id: int, states: set[str], wait_until, timeout_s: float = 60.0):
    wait_until(
        lambda: api.job(job_id)["state"] in states,
        timeout_s,
        what=f"job {job_id} to reach {sorted(states)}",
    )
    return api.job(job_id)


def test_move_to_pose_reaches_the_pose(api: Api, wait_until) -> None:
    target = [0.55, 0.05, 0.95]
    job = api.submit("move_to_pose", {"position": target})
    done = wait_state(api, job["id"], TERMINAL, wait_until)
    assert done["state"] == "succeeded", done
    ee = api.client.get("/api/robot", headers=api.op).json()["ee"]
    assert np.linalg.norm(np.array(ee["pos"]) - target) < 5e-3
    # Palm down: the tool z axis points along world -z.
    assert quat_wxyz_to_matrix(np.array(ee["quat_wxyz"]))[:, 2] @ [0, 0, -1] > np.cos(np.deg2rad(2))
    assert done["timings"]["motion"]["sim_s"] > 0.2 and done["timings"]["total"]["sim_s"] > 0
    tree = api.client.get(f"/api/jobs/{job['id']}/tree", headers=api.op).json()
    assert tree["root"]["status"] == "success"


def test_move_joints_home_and_look_at_move_the_robot(api: Api, wait_until) -> None:
    q = [0.3, 0.4, -0.2, 1.6, 0.2, 0.6, -0.4]
    job = api.submit("move_joints", {"q": q})
    assert wait_state(api, job["id"], TERMINAL, wait_until)["state"] == "succeeded"
    arm = api.client.get("/api/robot", headers=api.op).json()["arm"]
    assert np.allclose(arm["q"], q, atol=np.deg2rad(0.5))

    job = api.submit("home")
    assert wait_state(api, job["id"], TERMINAL, wait_until)["state"] == "succeeded"
    home_q = api.client.get("/api/robot", headers=api.op).json()["arm"]["q"]
    assert not np.allclose(home_q, q, atol=0.1)

    point = [0.75, 0.25, 0.75]
    job = api.submit("look_at", {"point": point})
    done = wait_state(api, job["id"], TERMINAL, wait_until)
    assert done["state"] == "succeeded", done
    neck = api.client.get("/api/robot", headers=api.op).json()["neck"]["q"]
    assert abs(neck[0]) > 0.05  # the neck panned toward the point


def test_pause_resume_cancel_retry_transitions(api: Api, wait_until) -> None:
    far = [1.2, 0.9, 0.8, 2.2, 0.9, 1.2, 1.5]
    job = api.submit("move_joints", {"q": far})
    jid = job["id"]
    assert api.post(f"/api/jobs/{jid}/resume").status_code == 409  # queued, not paused
    wait_state(api, jid, {"running"}, wait_until)
    r = api.post(f"/api/jobs/{jid}/pause")
    assert r.status_code == 200 and r.json()["state"] == "paused"
    assert api.post(f"/api/jobs/{jid}/pause").status_code == 409
    r = api.post(f"/api/jobs/{jid}/resume")
    assert r.status_code == 200 and r.json()["state"] == "running"
    r = api.post(f"/api/jobs/{jid}/cancel")
    assert r.status_code == 200 and r.json()["state"] == "cancelled"
    conflict = api.post(f"/api/jobs/{jid}/cancel")
    assert conflict.status_code == 409 and "cancelled" in conflict.json()["detail"]
    r = api.post(f"/api/jobs/{jid}/retry")
    assert r.status_code == 200 and r.json()["state"] == "queued" and r.json()["attempt"] == 2
    done = wait_state(api, jid, TERMINAL, wait_until)
    assert done["state"] == "succeeded" and done["attempt"] == 2
    assert api.post(f"/api/jobs/{jid}/retry").status_code == 409  # succeeded jobs stay done


def test_pause_on_failure_then_skip_and_node_retry(api: Api, wait_until) -> None:
    unreachable = {"position": [1.8, 0.0, 0.9]}
    job = api.submit("move_to_pose", unreachable, on_failure="pause")
    paused = wait_state(api, job["id"], {"paused", "failed"}, wait_until)
    assert paused["state"] == "paused", paused
    tree = api.client.get(f"/api/jobs/{job['id']}/tree", headers=api.op).json()
    failed = tree["paused_on"]
    assert failed is not None
    assert api.post(f"/api/jobs/{job['id']}/nodes/999/retry").status_code == 404
    r = api.post(f"/api/jobs/{job['id']}/nodes/{failed}/retry")  # fails again, pauses again
    assert r.status_code == 200
    wait_state(api, job["id"], {"paused"}, wait_until)
    r = api.post(f"/api/jobs/{job['id']}/resume")  # let the failure propagate
    assert r.status_code == 200
    done = wait_state(api, job["id"], TERMINAL, wait_until)
    assert done["state"] == "failed" and done["result"]["failure_reason"] == "unreachable"
    assert "no IK solution" in done["error"]


def test_not_found_and_validation_messages(api: Api) -> None:
    c, op = api.client, api.op
    r = c.get("/api/jobs/12345", headers=op)
    assert r.status_code == 404 and "12345" in r.json()["detail"]
    r = c.post("/api/jobs", json={"task": "fly"}, headers=op)
    assert r.status_code == 422 and "known: home, move_joints" in r.json()["detail"]
    r = c.post("/api/jobs", json={"task": "move_joints", "params": {"q": [False] * 7}}, headers=op)
    assert r.status_code == 422 and "valid number" in r.json()["detail"]
    r = c.post(
        "/api/jobs",
        json={"task": "move_joints", "params": {"q": [0, 0, 0, 5, 0, 0, 0]}},
        headers=op,
    )
    assert r.status_code == 422 and "wam_j4=5.0000 not in" in r.json()["detail"]
    r = c.post("/api/jobs", json={"task": "home", "params": {}, "colour": "red"}, headers=op)
    assert r.status_code == 422
    r = c.post(
        "/api/jobs", content=b"{not json", headers={**op, "content-type": "application/json"}
    )
    assert r.status_code == 422
    assert c.get("/api/jobs", headers=op).json() == []  # nothing half-done in the store


def test_idempotency_key_returns_the_original_job(api: Api) -> None:
    body = {"task": "home", "params": {}}
    h = {**api.op, "Idempotency-Key": "abc-1"}
    first = api.client.post("/api/jobs", json=body, headers=h)
    again = api.client.post("/api/jobs", json=body, headers=h)
    assert first.status_code == 201 and again.status_code == 200
    assert again.json()["id"] == first.json()["id"]
    other = api.client.post(
        "/api/jobs", json={"task": "home", "params": {"open_hand": False}}, headers=h
    )
    assert other.status_code == 422 and "another body" in other.json()["detail"]
    assert len(api.client.get("/api/jobs", headers=api.op).json()) == 1


def test_scene_reset_refused_during_a_job_and_validated(api: Api, wait_until) -> None:
    c = api.client
    job = api.submit("move_joints", {"q": [1.0, 0.8, 0.6, 2.0, 0.7, 1.0, 1.2]})
    wait_state(api, job["id"], {"running"}, wait_until)
    before = c.get("/api/scene", headers=api.op).json()
    r = api.post("/api/scene/reset", json={"scene": "bench", "seed": 4})
    assert r.status_code == 409
    after = c.get("/api/scene", headers=api.op).json()
    assert after["seed"] == before["seed"] == 0
    assert np.allclose(
        [o["pose"]["pos"] for o in after["objects"]],
        [o["pose"]["pos"] for o in before["objects"]],
        atol=1e-4,
    )
    api.post(f"/api/jobs/{job['id']}/cancel")
    r = api.post("/api/scene/reset", json={"scene": "kitchen", "seed": 4})
    assert r.status_code == 422 and "known: bench" in r.json()["detail"]
    assert api.post("/api/scene/reset", json={"scene": "bench", "seed": -1}).status_code == 422
    r = api.post("/api/scene/reset", json={"scene": "bench", "seed": 4})
    assert r.status_code == 200 and r.json()["seed"] == 4
    assert not np.allclose(
        [o["pose"]["pos"] for o in r.json()["objects"]],
        [o["pose"]["pos"] for o in before["objects"]],
        atol=1e-2,
    )


@pytest.mark.parametrize("name", ["tof", "head_rgb"])
def test_camera_images(api: Api, name: str) -> None:
    r = api.client.get(f"/api/cameras/{name}/image.jpg", headers=api.op)
    assert r.status_code == 200 and r.content[:2] == b"\xff\xd8"
    depth = api.client.get(f"/api/cameras/{name}/depth.png", headers=api.op)
    assert depth.status_code == (200 if name == "tof" else 404)
    cams = api.client.get("/api/cameras", headers=api.op).json()
    assert {c["name"] for c in cams} >= {"tof", "head_rgb"}
