"""The hand-track overlay over HTTP: after a track_hand job the stereo camera's overlay has the
FK hand and the tracked hand; before one, and for a camera the tracker does not use, none."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .conftest import Api

TERMINAL = {"succeeded", "failed", "cancelled", "interrupted"}
HAND_M = [0.45, 0.1, 0.95]


def _run(api: Api, task: str, params: dict[str, Any], wait_until: Callable[..., Any]) -> dict:
    job = api.submit(task, params)
    wait_until(lambda: api.job(job["id"])["state"] in TERMINAL, 90.0, what=f"{task} job to finish")
    done = api.job(job["id"])
    assert done["state"] == "succeeded", done
    return done


def test_after_track_hand_the_stereo_overlay_has_both_outlines(
    api_factory: Callable[..., Api], wait_until: Callable[..., Any]
) -> None:
    # Realistic: encoder offsets and the head camera's calibration error put FK millimetres
    # off, so the two outlines differ.
    api = api_factory(realism="realistic")
    url = "/api/cameras/stereo_left/hand_overlay"
    before = api.client.get(url, headers=api.viewer)
    assert before.status_code == 200 and before.json()["status"] == "none", before.text
    _run(api, "move_to_pose", {"position": HAND_M}, wait_until)
    _run(api, "look_at", {"point": HAND_M, "camera": "stereo_left"}, wait_until)
    job = _run(api, "track_hand", {}, wait_until)

    for cam in ("stereo_left", "stereo_right"):
        ov = api.client.get(f"/api/cameras/{cam}/hand_overlay", headers=api.viewer).json()
        assert ov["status"] == "tracked" and ov["camera"] == cam, ov
        assert len(ov["fk"]) >= 5 and len(ov["tracked"]) == len(ov["fk"])
        fk = np.concatenate([np.array(pl) for pl in ov["fk"]])
        seen = np.concatenate([np.array(pl) for pl in ov["tracked"]])
        assert fk.shape == seen.shape and fk.shape[1] == 2
        assert np.all((seen >= -1) & (seen <= [320, 240])), "outline outside the 320×240 image"
        shift_px = np.median(np.linalg.norm(fk - seen, axis=1))
        assert 0.2 < shift_px < 15.0, shift_px  # FK is millimetres off: pixels, not the image
        assert abs(ov["fk_offset_mm"] - job["result"]["fk_offset_mm"]) < 0.01
        assert ov["probability"] == job["result"]["hand_probability"]
    other = api.client.get("/api/cameras/head_rgb/hand_overlay", headers=api.viewer).json()
    assert other["status"] == "none" and other["fk"] == [] and other["tracked"] == []
    assert api.client.get("/api/cameras/nope/hand_overlay", headers=api.viewer).status_code == 404
