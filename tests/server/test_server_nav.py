"""The mobile base on the wire: `base` events while `navigate_to` drives (the reference path,
tracking errors, the localised estimate) and GET /api/map (the navigator's own static map)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from robot import World
from robot.navigation import Navigator, NavStatus
from server.base_feed import run_lengths

from .conftest import Api

GOAL = [-7.5, -1.4, 0.0]  # across the hall, round the rack island, towards the pickup zone


def _decode(m: dict) -> np.ndarray:
    runs = np.asarray(m["runs"])
    values = np.arange(len(runs)) % 2 == 1  # free first
    return np.repeat(values, runs).reshape(m["height"], m["width"])


def test_base_events_carry_the_path_and_tracking_errors_and_the_map_matches(api_factory) -> None:
    api: Api = api_factory(scene="warehouse")
    job = api.submit("navigate_to", {"pose": GOAL})
    base: list[dict] = []
    done = None
    deadline = time.monotonic() + 120.0
    with api.client.websocket_connect("/api/events", headers=api.viewer) as ws:
        while done is None and time.monotonic() < deadline:
            ev = ws.receive_json()
            if ev["type"] == "base":
                base.append(ev)
            elif (
                ev["type"] == "job"
                and ev["data"]["id"] == job["id"]
                and ev["data"]["state"]
                in (
                    "succeeded",
                    "failed",
                    "cancelled",
                )
            ):
                done = ev["data"]
    assert done is not None, "navigate_to did not finish within 120 s"
    assert done["state"] == "succeeded", done
    tracking = [e["data"] for e in base if e["data"]["mode"] == "tracking"]
    assert len(tracking) >= 5, [e["data"]["mode"] for e in base]
    d = tracking[-1]
    assert d["job_id"] == job["id"] and d["scene"] == "warehouse"
    # The reference runs from the start to the goal, thinned to a few hundred points.
    path = np.asarray(d["path"])
    assert 10 <= len(path) <= 200 and d["path_rev"] >= 1
    assert np.hypot(*(path[0] - [0.0, 0.0])) < 0.2 and np.hypot(*(path[-1] - GOAL[:2])) < 0.05
    assert d["goal"] == pytest.approx(GOAL, abs=1e-6)
    # Tracking errors: MPC steps in simulated time, small on the ideal preset, and moving on.
    samples = [e["tracking"] for e in tracking if e["tracking"] is not None]
    assert len({s["t_s"] for s in samples}) >= 5
    assert all(abs(s["cross_m"]) < 0.5 and abs(s["heading_rad"]) < 0.5 for s in samples)
    # The true pose moved along the route; the estimate stays beside it.
    poses = np.array([e["pose"] for e in tracking])
    assert np.ptp(poses[:, 0]) > 2.0
    est = np.array([e["estimate"] for e in tracking])
    assert np.max(np.hypot(*(est[:, :2] - poses[:, :2]).T)) < 0.2
    assert all(math.isfinite(e["speed_m_s"]) and math.isfinite(e["steer_rad"]) for e in tracking)

    # After the job: the path stays on the map (the last navigating job's), mode arrived.
    after = api.client.get("/api/base", headers=api.viewer).json()
    assert after["mode"] == "arrived" and after["job_id"] == job["id"]
    assert np.hypot(*(np.asarray(after["pose"][:2]) - GOAL[:2])) < 0.05

    m = api.client.get("/api/map", headers=api.viewer).json()
    assert m["encoding"] == "rle" and m["resolution_m"] == pytest.approx(0.05)
    assert sum(m["runs"]) == m["width"] * m["height"]
    nav = Navigator(World("warehouse", seed=0, realism="ideal", use_gl=False))
    assert m["extent_m"] == pytest.approx(list(nav.map.extent_m))
    assert np.array_equal(_decode(m), nav.map.occupied)  # the map the navigator plans on
    x0, x1, y0, y1 = m["extent_m"]
    assert x1 - x0 > 15.0 and y1 - y0 > 10.0  # the 20 m hall, not a crop of it
    assert {z["name"] for z in m["zones"]} == {"loading", "pickup", "target"}


def test_no_base_no_map(api: Api) -> None:
    for path in ("/api/map", "/api/base"):
        r = api.client.get(path, headers=api.viewer)
        assert r.status_code == 404 and "no mobile base" in r.json()["detail"], r.text


def test_run_lengths_round_trip_and_status_modes() -> None:
    rng = np.random.default_rng(0)
    for first in (False, True):
        occ = rng.random((7, 11)) < 0.3
        occ.flat[0] = first
        m = {"runs": run_lengths(occ), "width": 11, "height": 7}
        assert np.array_equal(_decode(m), occ)
    with pytest.raises(ValueError, match="unknown navigation mode 'driving'; known: idle"):
        NavStatus(mode="driving")
