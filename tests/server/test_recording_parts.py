"""The recorder's parts: the drop queue's priorities, the retention cap, a bad message,
a clean stop mid-job."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from robot import World
from server import Settings, create_app
from server.recording import (
    DropQueue,
    Drops,
    Recorder,
    enforce_cap,
    event_topic,
    read_recording,
    recording_path,
)
from server.recording._queue import Item


def test_frames_go_first_then_clouds_and_control_is_never_refused() -> None:
    q, drops = DropQueue(8), Drops()
    put = lambda kind: q.put(Item(kind, drops, kind))  # noqa: E731
    assert all(put("frame") for _ in range(4))
    assert not put("frame") and drops.frames == 1  # half full: no more frames
    assert put("cloud") and put("cloud") and not put("cloud")  # 3/4: no more clouds
    assert drops.messages == 1
    assert put("message") and put("message")  # full now
    assert put("message")  # evicts the oldest frame
    assert drops.frames == 2 and [i.kind for i in q._items].count("frame") == 3
    for _ in range(3):
        assert put("message")
    assert drops.frames == 5 and "frame" not in [i.kind for i in q._items]
    assert put("message") and put("message")  # then the clouds
    assert "cloud" not in [i.kind for i in q._items] and drops.messages == 3
    assert not put("message") and drops.messages == 4  # nothing left to evict
    assert q.put(Item("control", None, "close"))  # two per job: never refused
    assert len(q) == 9
    got = [q.get(0.0) for _ in range(9)]
    assert all(i is not None for i in got) and q.get(0.0) is None
    with pytest.raises(ValueError, match="max_items"):
        DropQueue(2)


def _file(d: Path, name: str, size: int, mtime: float) -> Path:
    p = d / name
    p.write_bytes(b"x" * size)
    os.utime(p, (mtime, mtime))
    return p


def test_the_cap_deletes_oldest_first_and_never_the_running_job(tmp_path: Path) -> None:
    a = _file(tmp_path, "1.mcap", 400, 1000.0)
    b = _file(tmp_path, "2.mcap", 400, 2000.0)
    c = _file(tmp_path, "3.mcap", 400, 3000.0)
    other = _file(tmp_path, "notes.txt", 10_000, 10.0)
    assert enforce_cap(tmp_path, 1200) == []
    # 1.mcap is the oldest but being written: 2 goes, then 3 is within the cap with 1.
    assert enforce_cap(tmp_path, 800, keep=[a]) == [b]
    assert a.exists() and not b.exists() and c.exists() and other.exists()
    assert enforce_cap(tmp_path, 0, keep=[a]) == [c]
    assert enforce_cap(tmp_path, 0) == [a]
    with pytest.raises(ValueError, match="cap_bytes"):
        enforce_cap(tmp_path, -1)


def test_the_server_applies_its_cap_when_a_recording_closes(  # type: ignore[no-untyped-def]
    tmp_path: Path, api_factory, wait_until
) -> None:
    jobs = tmp_path / "data" / "jobs"
    jobs.mkdir(parents=True)
    old = _file(jobs, "900.mcap", 600_000, 1000.0)
    newer = _file(jobs, "901.mcap", 600_000, 2000.0)
    api = api_factory(recordings_cap_mb=1)
    job = api.submit("home")
    mine = jobs / f"{job['id']}.mcap"
    wait_until(lambda: api.job(job["id"])["state"] == "succeeded", 60.0, what="the job")
    wait_until(lambda: not old.exists(), 30.0, what="the oldest recording to be deleted")
    assert newer.exists() and mine.exists()
    r = api.client.get("/api/jobs/900/recording.mcap", headers=api.op)
    assert r.status_code == 404


def test_a_bad_message_is_dropped_and_counted_the_file_goes_on(tmp_path: Path) -> None:
    world = World(scene="bench", seed=0, realism="ideal", use_gl=False)
    rec = Recorder(world, tmp_path)
    rec.start()
    rec.open(7, tmp_path / "7.mcap", {"task": "home"})
    rec.event("hand_track", 0.1, {"x": 1.0})  # newer than EVENT_TYPES: recorded all the same
    rec.event("log", 0.2, {"message": object()})  # not JSON
    rec.event("Not An Event", 0.3, {})  # not a topic name
    rec.event("log", 0.4, {"message": "after"})
    rec.close()
    assert rec.stop(10.0)
    got = read_recording(tmp_path / "7.mcap")
    assert got.complete and got.metadata is not None
    assert got.metadata["messages_dropped"] == "2" and got.metadata["job_id"] == "7"
    assert [m.json()["data"] for m in got.on(event_topic("log"))] == [{"message": "after"}]
    assert got.on("/bartop/event/hand_track")[0].json()["data"] == {"x": 1.0}
    assert got.schemas["/bartop/event/hand_track"].name == "bartop.event.hand_track"


def test_a_clean_stop_closes_the_running_jobs_file(tmp_path: Path, wait_until) -> None:  # type: ignore[no-untyped-def]
    settings = Settings(
        realism="ideal",
        pacing="fast",
        console=False,
        data_dir=tmp_path,
        token="t",
        allowed_hosts=["testserver"],
    )
    h = {"Authorization": "Bearer t"}
    client = TestClient(create_app(settings))
    with client:
        q = {"q": [1.0, 0.7, 0.6, 2.0, 0.6, 1.0, 1.2]}
        job = client.post("/api/jobs", json={"task": "move_joints", "params": q}, headers=h)
        job_id = job.json()["id"]
        get = lambda: client.get(f"/api/jobs/{job_id}", headers=h).json()["state"]  # noqa: E731
        wait_until(lambda: get() == "running", 30.0, what="the job to run")
        assert client.post(f"/api/jobs/{job_id}/pause", headers=h).status_code == 200
        # While it runs the route serves what is on disk so far (no summary yet).
        r = client.get(f"/api/jobs/{job_id}/recording.mcap", headers=h)
        assert r.status_code == 200 and r.content.startswith(b"\x89MCAP0\r\n")
    got = read_recording(recording_path(tmp_path, job_id))
    assert got.complete and got.metadata is not None
    assert got.metadata["state"] == "interrupted"
    assert json.loads(got.on(event_topic("job"))[-1].data)["data"]["state"] == "interrupted"


def test_recorded_state_carries_the_fixtures_as_the_console_gets_them(tmp_path: Path) -> None:
    world = World(scene="manip", seed=0, realism="ideal", use_gl=False)
    rec = Recorder(world, tmp_path)
    rec.start()
    rec.open(3, tmp_path / "3.mcap", {"task": "home"})
    rec.sample()
    rec.close()
    assert rec.stop(10.0)
    (state,) = read_recording(tmp_path / "3.mcap").on(event_topic("state"))
    fixtures = state.json()["data"]["fixtures"]
    assert sorted(fixtures) == ["door", "flashlight", "phone", "stapler"]
    assert fixtures["stapler"] == world.fixture_state("stapler")
