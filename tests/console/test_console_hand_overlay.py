"""The hand-track overlay in a real browser: after a track_hand job, the stereo camera tile's
overlay canvas draws the FK hand (dashed) and the tracked hand (solid) in their two colours,
with the legend. Realistic preset, so forward kinematics is millimetres off and the outlines
differ. The screenshot lands in artifacts/console/hand_overlay.png."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import httpx
import pytest
from playwright.sync_api import Page

TOKEN = "hand-overlay-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts" / "console"
HAND_M = [0.45, 0.1, 0.95]
TERMINAL = {"succeeded", "failed", "cancelled", "interrupted"}
LOAD_S = 240  # software-rendered chromium on a loaded 2-core machine: the page can lag minutes

pytestmark = pytest.mark.slow

# Pixels of the overlay canvas near each outline colour (static/cameras.js HAND_FK/HAND_SEEN).
COLOURS_JS = """() => {
  const c = document.querySelector('#cams figure.rgb canvas.overlay');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const near = (i, r, g, b) =>
    Math.abs(d[i] - r) + Math.abs(d[i + 1] - g) + Math.abs(d[i + 2] - b) < 60 && d[i + 3] > 200;
  let fk = 0, seen = 0;
  for (let i = 0; i < d.length; i += 4) {
    if (near(i, 255, 90, 54)) fk++;
    if (near(i, 54, 224, 255)) seen++;
  }
  return { fk, seen, w: c.width, h: c.height };
}"""


@pytest.fixture(scope="module")
def server(start_server: Callable[..., Any]) -> str:
    """`bartop serve` with the realistic preset (the hand's calibration error to track)."""
    return str(start_server(TOKEN, rtf=1.0, realism="realistic").url)


def _run(url: str, task: str, params: dict[str, Any], wait_until: Callable[..., Any]) -> dict:
    r = httpx.post(f"{url}/api/jobs", json={"task": task, "params": params}, headers=AUTH)
    assert r.status_code == 201, r.text
    job_id = r.json()["id"]

    def finished() -> dict | None:
        job = httpx.get(f"{url}/api/jobs/{job_id}", headers=AUTH).json()
        return job if job["state"] in TERMINAL else None

    job = wait_until(finished, timeout_s=120, poll_s=0.25, what=f"{task} to finish")
    assert job["state"] == "succeeded", job
    return dict(job)


def test_the_stereo_tile_draws_the_fk_and_the_tracked_hand(
    server: str, new_page: Callable[..., Page], wait_until: Callable[..., Any]
) -> None:
    _run(server, "move_to_pose", {"position": HAND_M}, wait_until)
    _run(server, "look_at", {"point": HAND_M, "camera": "stereo_left"}, wait_until)
    job = _run(server, "track_hand", {}, wait_until)
    assert job["result"]["fk_offset_mm"] > 1.0, job["result"]

    page = new_page(1400, 950)
    page.goto(f"{server}/?token={TOKEN}")
    page.wait_for_selector('#conn[data-state="open"]', timeout=LOAD_S * 1000)
    page.wait_for_selector("#cams figure.rgb select option[value=stereo_left]", state="attached")
    page.select_option("#cams figure.rgb select", "stereo_left", timeout=LOAD_S * 1000)
    overlay = "#cams figure.rgb canvas.overlay"
    page.wait_for_function(
        f"() => Number(document.querySelector('{overlay}').dataset.handTracked || 0) > 0",
        timeout=LOAD_S * 1000,
    )
    page.wait_for_timeout(1500)  # the image behind it (polled each second)
    counts = page.evaluate(COLOURS_JS)
    ds = page.eval_on_selector(overlay, "(c) => ({ ...c.dataset })")
    legend = page.locator("#cams figure.rgb .hand-legend")
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.locator("#cams figure.rgb").screenshot(
        path=str(ARTIFACTS / "hand_overlay.png"), timeout=LOAD_S * 1000
    )
    assert int(ds["handFk"]) >= 5 and int(ds["handTracked"]) == int(ds["handFk"]), ds
    # Both outlines are on the canvas in their own colours (the tracked one drawn last, on top,
    # yet the FK one millimetres away still shows).
    assert counts["fk"] > 50 and counts["seen"] > 50, counts
    assert legend.is_visible()
    text = legend.inner_text()
    assert "FK hand" in text and "tracked hand" in text and "tracked at t" in text, text
    assert not page.errors, page.errors  # type: ignore[attr-defined]
