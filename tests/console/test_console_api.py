"""The REST the console panels need: the flattened tree, a job's event history (for a reload),
breakpoints, detections projected into a camera, and the depth legend's range."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from behaviors import Announce, Behavior, Sequence, flatten_snapshot
from server import Settings, create_app

TOKEN = "console-api-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}


@pytest.fixture(scope="module")
def client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    settings = Settings(
        realism="ideal",
        pacing="fast",
        console=False,
        data_dir=tmp_path_factory.mktemp("console-api"),
        token=TOKEN,
        allowed_hosts=["testserver"],
    )
    with TestClient(create_app(settings), headers=AUTH) as c:
        yield c


def _walk(node: dict[str, Any]) -> Iterator[dict[str, Any]]:
    yield node
    for c in node["children"]:
        yield from _walk(c)


def test_flatten_snapshot_of_a_dict_matches_the_engines_flattening() -> None:
    a, b, c, d = (Behavior(lambda: True, name=n) for n in "abcd")
    named = (c & d).named("c then d")
    root = Announce(a & b & named, "go") & Behavior(lambda: False, name="e")
    for tree in (root, Sequence(a.copy(), b.copy())):
        assert flatten_snapshot(tree.snapshot()) == tree.snapshot(flatten=True)
    flat = root.snapshot(flatten=True)
    assert [n["name"] for n in _walk(flat)] == [
        "Sequence", "Announce", "Sequence", "a", "b", "c then d", "c", "d", "e"
    ]  # fmt: skip
    assert flatten_snapshot(flat) == flat  # already flat: unchanged


def test_breakpoint_pauses_when_its_node_starts_and_history_survives(
    client: TestClient, wait_until: Callable[..., Any]
) -> None:
    r = client.post(
        "/api/jobs", json={"task": "grasp_and_place", "params": {"object": "hammer"}}, headers=AUTH
    )
    assert r.status_code == 201, r.text
    job_id = r.json()["id"]
    wait_until(
        lambda: client.get(f"/api/jobs/{job_id}").json()["state"] == "running",
        timeout_s=120.0,
        poll_s=0.05,
        what="running",
    )
    assert client.post(f"/api/jobs/{job_id}/pause", headers=AUTH).status_code == 200
    flat = client.get(f"/api/jobs/{job_id}/tree", params={"flatten": True}).json()
    nodes = {n["name"]: n for n in _walk(flat["root"])}
    full = client.get(f"/api/jobs/{job_id}/tree").json()
    assert len(list(_walk(flat["root"]))) < len(list(_walk(full["root"])))
    target = nodes["plan_grasp"]["id"]
    assert nodes["plan_grasp"]["status"] == "idle"

    url = f"/api/jobs/{job_id}/nodes/{target}/breakpoint"
    assert client.post(url, json={"on": "yes"}, headers=AUTH).status_code == 422
    assert client.post(f"/api/jobs/{job_id}/nodes/99999/breakpoint", json={"on": True},
                       headers=AUTH).status_code == 404  # fmt: skip
    r = client.post(url, json={"on": True}, headers=AUTH)
    assert r.status_code == 200, r.text
    assert r.json() == {"job_id": job_id, "breakpoints": [target]}
    assert client.post(f"/api/jobs/{job_id}/resume", headers=AUTH).status_code == 200

    job = wait_until(
        lambda: (
            (j := client.get(f"/api/jobs/{job_id}").json())["state"] in ("paused", "failed") and j
        ),
        timeout_s=120.0,
        poll_s=0.05,
        what="the breakpoint",
    )
    assert job["state"] == "paused" and "breakpoint" in job["error"], job
    flat = client.get(f"/api/jobs/{job_id}/tree", params={"flatten": True}).json()
    node = next(n for n in _walk(flat["root"]) if n["id"] == target)
    assert node["status"] != "idle" and flat["breakpoints"] == [target]

    events = client.get(f"/api/jobs/{job_id}/events").json()
    announced = [e["data"]["message"] for e in events if e["type"] == "announce"]
    assert "Search for hammer" in announced
    assert any("breakpoint" in e["data"].get("message", "") for e in events if e["type"] == "log")
    assert all(e["data"]["job_id"] == job_id for e in events)
    assert client.get("/api/jobs/999999/events").status_code == 404

    # Detections of the localised hammer, projected into the head camera.
    dets = client.get("/api/cameras/head_rgb/detections").json()
    hammer = next(d for d in dets if d["name"] == "hammer")
    u0, v0, u1, v1 = hammer["box_px"]
    # Where the head looks now decides where it is; it overlaps the 640x480 image.
    assert u0 < u1 and v0 < v1 and u1 > 0 and v1 > 0 and u0 < 640 and v0 < 480
    assert len(hammer["outline_px"]) == 8
    assert len(hammer["edges"]) == 12 and 0.0 < hammer["score"] <= 1.0

    r = client.post(url, json={"on": False}, headers=AUTH)
    assert r.json()["breakpoints"] == []
    assert client.post(f"/api/jobs/{job_id}/cancel", headers=AUTH).status_code == 200
    # A finished job: the stored tree flattens too, and its history is still there.
    flat_done = client.get(f"/api/jobs/{job_id}/tree", params={"flatten": True}).json()
    assert [n["id"] for n in _walk(flat_done["root"])] == [n["id"] for n in _walk(flat["root"])]
    assert client.get(f"/api/jobs/{job_id}/events").json()[: len(events)] == events
    r = client.post(url, json={"on": True}, headers=AUTH)
    assert r.status_code == 409 and "cancelled" in r.json()["detail"]


def test_cameras_list_says_the_depth_range(client: TestClient) -> None:
    cams = {c["name"]: c for c in client.get("/api/cameras").json()}
    assert cams["tof"]["depth_range_m"] == [0.3, 2.0]
    assert cams["head_rgb"]["depth_range_m"] is None
    assert client.get("/api/cameras/nope/detections").status_code == 404


def test_static_is_es_modules_without_a_global_state_object() -> None:
    static = Path(__file__).resolve().parents[2] / "static"
    modules = sorted(p.name for p in static.glob("*.js"))
    assert len(modules) >= 6, modules
    html = (static / "index.html").read_text()
    assert '<script type="module" src="/static/main.js">' in html
    for p in static.glob("*.js"):
        text = p.read_text()
        assert "window." not in text.replace("window.addEventListener", ""), p.name
        assert "globalThis" not in text, p.name
