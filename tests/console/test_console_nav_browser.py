"""The map panel in headless chromium at 1280x800: `navigate_to` across the warehouse (from the
loading zone round the rack island towards the pickup zone) draws the planned path, the base's
true trace and its estimate on the map, the tracking-error plot gets points, the panel sits in
its own grid cell (overlapping no other panel), and a layer added through `mapPanel.addLayer`
is drawn. The 3-D view is stubbed out (its WebGL frames through SwiftShader are slow, and it is
not under test here). Leaves artifacts/console/nav-map.png to look at.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import httpx
import pytest

ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts" / "console"
TOKEN = "nav-browser-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
GOAL = [-7.5, -1.4, 0.0]

pytestmark = pytest.mark.slow

# Pixels of the map canvas near a colour (the path's cyan, the trace's white, ...), counted
# in the canvas's own pixels.
COUNT_JS = """([rgb, tol]) => {
  const c = document.querySelector('#map-canvas');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4)
    if (Math.abs(d[i] - rgb[0]) <= tol && Math.abs(d[i + 1] - rgb[1]) <= tol
        && Math.abs(d[i + 2] - rgb[2]) <= tol) n++;
  return n;
}"""

# Reddish pixels (the first series' stroke, hsl(0, 70%, 60%)) on the tracking plot's canvas.
PLOT_JS = """() => {
  const c = document.querySelector('#plot-track canvas');
  if (!c || document.querySelector('#plot-track').hidden) return -1;
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i] > 180 && d[i + 1] < 120 && d[i + 2] < 120) n++;
  return n;
}"""

BOXES_JS = """() => Object.fromEntries(['#view', '#tree-panel', '#jobs-panel', '#camera-panel',
  '#plots-panel', '#feed-panel', '#map-panel', '#map-canvas'].map((s) => {
    const r = document.querySelector(s).getBoundingClientRect();
    return [s, [r.left, r.top, r.right, r.bottom]];
  }))"""

LAYER_JS = """async ([x, y]) => {
  const { mapPanel } = await import('/static/main.js');
  mapPanel.addLayer((ctx, view) => {
    const [u, v] = view.toPx([x, y]);
    ctx.fillStyle = 'rgb(255, 0, 255)';
    ctx.fillRect(u - 4, v - 4, 8, 8);
  });
  return true;
}"""


def _overlap(a: list[float], b: list[float]) -> bool:
    return min(a[2], b[2]) - max(a[0], b[0]) > 1 and min(a[3], b[3]) - max(a[1], b[1]) > 1


@pytest.fixture(scope="module")
def served(start_server: Callable[..., Any]) -> Any:
    # The conftest's server takes no scene flag; `bartop serve` reads BARTOP_SCENE.
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("BARTOP_SCENE", "warehouse")
        return start_server(TOKEN, rtf=2.0)


def test_map_panel_draws_path_trace_and_tracking_error(
    served: Any, new_page: Callable[..., Any], wait_until: Any
) -> None:
    page = new_page(1280, 800)
    page.route("**/viser/**", lambda route: route.abort())
    page.goto(f"{served.url}/?token={TOKEN}")
    wait_until(lambda: page.is_visible("#map-panel"), 60.0, 0.2, "the map panel to appear")
    view = wait_until(
        lambda: page.evaluate("() => document.querySelector('#map-canvas').width > 0"),
        30.0,
        0.2,
        "the map to load",
    )
    assert view
    r = httpx.post(
        f"{served.url}/api/jobs",
        json={"task": "navigate_to", "params": {"pose": GOAL}},
        headers=AUTH,
    )
    assert r.status_code == 201, r.text
    job_id = r.json()["id"]

    def finished() -> dict | None:
        job = httpx.get(f"{served.url}/api/jobs/{job_id}", headers=AUTH).json()
        return job if job["state"] in ("succeeded", "failed", "cancelled") else None

    job = wait_until(finished, 240.0, 0.5, "navigate_to to finish")
    assert job["state"] == "succeeded", job
    page.wait_for_timeout(500)  # the last events drawn
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "nav-map.png"), full_page=True)

    path = page.evaluate(COUNT_JS, [[0x4F, 0xD1, 0xFF], 30])
    truth = page.evaluate(COUNT_JS, [[0xF5, 0xF7, 0xFA], 40])
    estimate = page.evaluate(COUNT_JS, [[0xFF, 0x9F, 0x43], 50])
    # A ~9 m route at ~25 px/m: the path's 6 px band, the true trace (2 px) on it and the
    # dashed estimate over that.
    assert path > 500, path
    assert truth > 150, truth
    assert estimate > 50, estimate
    status = page.text_content("#map-status") or ""
    assert "arrived" in status, status
    assert page.evaluate(PLOT_JS) > 50

    # The map has its own grid cell: no other panel under it, the canvas inside it.
    boxes = page.evaluate(BOXES_JS)
    panel = boxes["#map-panel"]
    for name, box in boxes.items():
        if name not in ("#map-panel", "#map-canvas"):
            assert not _overlap(panel, box), (name, box, panel)
    c = boxes["#map-canvas"]
    assert panel[0] <= c[0] and c[2] <= panel[2] and panel[1] <= c[1] and c[3] <= panel[3]
    assert c[2] - c[0] > 400  # legible: the 16 m hall at >= 25 px/m

    # The drawing hook: a layer is drawn on the next redraw, at the world point it was given.
    before = page.evaluate(COUNT_JS, [[255, 0, 255], 0])
    assert page.evaluate(LAYER_JS, [-3.0, 3.0])
    wait_until(
        lambda: page.evaluate(COUNT_JS, [[255, 0, 255], 0]) >= before + 30,
        10.0,
        0.2,
        "the added layer to be drawn",
    )
    page.locator("#map-panel").screenshot(path=str(ARTIFACTS / "nav-map-panel.png"))
    assert page.errors == []  # type: ignore[attr-defined]
