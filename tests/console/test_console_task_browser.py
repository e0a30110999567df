"""A real task in the console: grasp_and_place of the hammer, in headless chromium at 1280x800.

One browser session (first WebGL frames are slow here) checks, in order: the tree panel at a
breakpoint (the running node inside the panel, no horizontal overflow, one row per node of the
engine's flattened snapshot), the trajectory layer (a line: on vs off differs in < 5 % of the
3-D view's pixels), a reload while the job runs, the running screenshot (also docs/console.png),
then the finished job and a reload after it.
"""

from __future__ import annotations

import io
import shutil
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Page

TOKEN = "task-browser-token"
ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "artifacts" / "console"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
LOAD_S = 240  # a loaded 2-core machine renders viser's first frames through SwiftShader
VIEW_DIFF_MAX = 0.05

pytestmark = pytest.mark.slow

# The deepest running row's name, and whether it lies inside the tree panel's box.
RUNNING_ROW_JS = """() => {
  const box = document.querySelector('#tree').getBoundingClientRect();
  let best = null, depth = -1;
  for (const chip of document.querySelectorAll('#tree .tr > .chip.running')) {
    const row = chip.parentElement;
    if (row.offsetParent === null) continue;
    let d = 0;
    for (let e = row; e; e = e.parentElement) if (e.classList && e.classList.contains('tn')) d++;
    if (d > depth) { depth = d; best = row; }
  }
  if (!best) return null;
  const r = best.querySelector('.nm').getBoundingClientRect();
  return { id: Number(best.dataset.id), name: best.querySelector('.nm').textContent,
    inside: r.width > 0 && r.left >= box.left - 0.5 && r.right <= box.right + 0.5
      && r.top >= box.top - 0.5 && r.bottom <= box.bottom + 0.5 };
}"""

OVERFLOW_JS = """() => {
  const tree = document.querySelector('#tree'), panel = document.querySelector('#tree-panel');
  const right = tree.getBoundingClientRect().right + 0.5;
  const out = [...tree.querySelectorAll('.tr')].filter((r) => r.offsetParent !== null
    && r.getBoundingClientRect().right > right).length;
  return { tree: tree.scrollWidth - tree.clientWidth, panel: panel.scrollWidth - panel.clientWidth,
    rowsOutside: out,
    page: document.documentElement.scrollWidth - document.documentElement.clientWidth };
}"""

# Click a layer's checkbox in viser's GUI (its label is a sibling, not a <label for>).
LAYER_JS = """(name) => {
  const leaf = [...document.querySelectorAll('body *')].find(
    (e) => e.children.length === 0 && e.textContent.trim() === name);
  if (!leaf) return null;
  for (let e = leaf; e; e = e.parentElement) {
    const box = e.querySelector('input[type=checkbox]');
    if (box) { box.click(); return box.checked; }
  }
  return null;
}"""


@pytest.fixture(scope="module")
def served(start_server: Callable[..., Any]) -> Any:
    # Half real time: the last 15 s of the task then take 30 s, time for a slow screenshot.
    return start_server(TOKEN, rtf=0.5)


@pytest.fixture(scope="module")
def page(served: Any, new_page: Callable[..., Page]) -> Iterator[Page]:
    pg = new_page(1280, 800)
    pg.set_default_timeout(180_000)  # every step waits on a page that SwiftShader starves
    yield pg


def _walk(node: dict[str, Any]) -> Iterator[dict[str, Any]]:
    yield node
    for c in node["children"]:
        yield from _walk(c)


def _flat(url: str, job_id: int) -> dict[str, Any]:
    r = httpx.get(f"{url}/api/jobs/{job_id}/tree", params={"flatten": True}, headers=AUTH)
    r.raise_for_status()
    return dict(r.json())


def _view(page: Page, name: str) -> np.ndarray:
    """The 3-D view's pixels: a viewport screenshot cropped to the iframe, measured before and
    after (an element screenshot waits for the canvas to be "stable" over animation frames,
    which a SwiftShader-bound page may not give it)."""
    for _ in range(5):
        page.evaluate("window.scrollTo(0, 0)")
        before = page.locator("#viser").bounding_box()
        shot = page.screenshot(timeout=120_000)
        if before is not None and page.locator("#viser").bounding_box() == before:
            break
    assert before is not None
    x, y, w, h = (round(before[k]) for k in ("x", "y", "width", "height"))
    img = Image.open(io.BytesIO(shot)).convert("RGB").crop((x, y, x + w, y + h))
    img.save(ARTIFACTS / f"{name}.png")
    return np.asarray(img, dtype=np.int16)


def _wait_rendered(page: Page) -> None:
    canvas = page.frame_locator("#viser").locator("canvas").first
    canvas.wait_for(timeout=LOAD_S * 1000)
    deadline = time.monotonic() + LOAD_S
    while True:
        pixels = _view(page, "task-00-3d").mean(axis=2)
        if pixels.std() > 8.0 and len(np.unique(pixels.round(-1))) > 5:
            return
        assert time.monotonic() < deadline, "the 3-D view never rendered the scene"
        page.wait_for_timeout(2000)


def _check_tree_panel(page: Page, url: str, job_id: int) -> None:
    """The running node is named and visible in the panel; no overflow; one row per node."""
    flat = _flat(url, job_id)
    size = len(list(_walk(flat["root"])))
    page.wait_for_function(
        f"() => document.querySelectorAll('#tree .tr').length === {size}", timeout=120_000
    )
    running = page.wait_for_function(
        f"() => {{ const r = ({RUNNING_ROW_JS})(); return r && r.inside && r; }}", timeout=120_000
    )
    row = running.json_value()
    names = {n["id"]: n for n in _walk(_flat(url, job_id)["root"])}
    assert row["id"] in names and not names[row["id"]]["children"], row  # a leaf, by its skill
    assert row["name"] == names[row["id"]]["name"], row
    overflow = page.evaluate(OVERFLOW_JS)
    assert overflow == {"tree": 0, "panel": 0, "rowsOutside": 0, "page": 0}, overflow


def test_grasp_and_place_in_the_console(
    page: Page, served: Any, wait_until: Callable[..., Any]
) -> None:
    url = served.url
    page.goto(f"{url}/?token={TOKEN}")
    page.wait_for_selector('#conn[data-state="open"]', timeout=LOAD_S * 1000)
    _wait_rendered(page)

    # Queue it from the generated form; stop it where the planned path is on the blackboard.
    page.select_option("#task-select", "grasp_and_place")
    page.select_option('#params select[name="object"]', "hammer")
    page.click("#submit-job", no_wait_after=True)
    job_id = wait_until(
        lambda: next(
            (j["id"] for j in httpx.get(f"{url}/api/jobs", headers=AUTH).json()
             if j["task"] == "grasp_and_place" and j["state"] == "running"),
            None,
        ),
        timeout_s=LOAD_S, poll_s=0.2, what="the job to run",
    )  # fmt: skip
    approach = next(n["id"] for n in _walk(_flat(url, job_id)["root"]) if n["name"] == "approach")
    r = httpx.post(
        f"{url}/api/jobs/{job_id}/nodes/{approach}/breakpoint", json={"on": True}, headers=AUTH
    )
    assert r.status_code == 200, r.text
    wait_until(
        lambda: httpx.get(f"{url}/api/jobs/{job_id}", headers=AUTH).json()["state"] == "paused",
        timeout_s=LOAD_S,
        poll_s=0.2,
        what="the breakpoint on approach",
    )
    page.wait_for_function(
        "(id) => document.querySelector('#current-job').textContent.includes(`job ${id}`)"
        " && document.querySelector('#current-job').textContent.includes('paused')",
        arg=job_id,
        timeout=120_000,
    )
    _check_tree_panel(page, url, job_id)
    page.wait_for_selector(f'#tree .tr.has-bp[data-id="{approach}"]', timeout=120_000)
    # The details follow the paused-on node once the tree's snapshot names it; until then they
    # show the running leaf, which has a skip button too.
    page.wait_for_function(
        "() => document.querySelector('#tree-details').textContent.includes('approach')"
        " && document.querySelector('#tree-details [data-node-action=skip]') !== null",
        timeout=120_000,
    )
    page.screenshot(path=str(ARTIFACTS / "task-01-breakpoint.png"))

    # The trajectory layer is a line: with the robot holding still, on vs off differs little.
    frame = next(f for f in page.frames if "/viser/" in f.url)
    assert frame.evaluate(LAYER_JS, "point cloud") is False  # its resampling would flicker
    page.wait_for_timeout(3000)
    on = _view(page, "task-02-trajectory-on")
    assert frame.evaluate(LAYER_JS, "trajectory") is False
    page.wait_for_timeout(3000)
    off = _view(page, "task-03-trajectory-off")
    assert frame.evaluate(LAYER_JS, "trajectory") is True
    assert frame.evaluate(LAYER_JS, "point cloud") is True
    changed = float((np.abs(on - off).max(axis=2) > 24).mean())
    assert 0.0 < changed < VIEW_DIFF_MAX, f"trajectory layer changes {changed:.1%} of the view"

    # Reload while it runs: header, tree and the announcements made before come back.
    page.reload()
    page.wait_for_selector('#conn[data-state="open"]', timeout=LOAD_S * 1000)
    page.wait_for_function(
        "(h) => document.querySelector('#current-job').textContent === h",
        arg=f"job {job_id} grasp_and_place: paused",
        timeout=120_000,
    )
    page.wait_for_function(
        "() => document.querySelector('#feed').textContent.includes('Search for hammer')",
        timeout=120_000,
    )
    _check_tree_panel(page, url, job_id)

    # Resume from the job table and watch it run: the running screenshot is the docs one.
    page.click(f'#jobs tr[data-job="{job_id}"] button[data-action=resume]', no_wait_after=True)
    page.wait_for_function(
        "() => document.querySelector('#current-job').textContent.endsWith(': running')",
        timeout=120_000,
    )
    page.wait_for_function(
        f"() => {{ const r = ({RUNNING_ROW_JS})(); return r && r.inside && r.id !== {approach}; }}",
        timeout=120_000,
    )
    running_png = ARTIFACTS / "grasp_and_place-running.png"
    page.screenshot(path=str(running_png))
    state = httpx.get(f"{url}/api/jobs/{job_id}", headers=AUTH).json()["state"]
    assert state == "running", f"the job was {state} by the time the screenshot was taken"
    shutil.copyfile(running_png, ROOT / "docs" / "console.png")

    final = wait_until(
        lambda: (
            (j := httpx.get(f"{url}/api/jobs/{job_id}", headers=AUTH).json())["state"]
            in ("succeeded", "failed")
            and j
        ),
        timeout_s=600,
        poll_s=0.2,
        what="the job to finish",
    )
    header = f"job {job_id} grasp_and_place: {final['state']}"
    page.wait_for_function(
        "(h) => document.querySelector('#current-job').textContent === h",
        arg=header,
        timeout=120_000,
    )
    page.wait_for_timeout(1500)
    page.screenshot(path=str(ARTIFACTS / "grasp_and_place-finished.png"))
    page.screenshot(path=str(ARTIFACTS / "grasp_and_place-finished-full.png"), full_page=True)

    # Reload after it ended: the same job, its state, its announcements, its final tree.
    page.reload()
    page.wait_for_selector('#conn[data-state="open"]', timeout=LOAD_S * 1000)
    page.wait_for_function(
        "(h) => document.querySelector('#current-job').textContent === h",
        arg=header,
        timeout=120_000,
    )
    events = httpx.get(f"{url}/api/jobs/{job_id}/events", headers=AUTH).json()
    announced = sorted({e["data"]["message"] for e in events if e["type"] == "announce"})
    assert "Search for hammer" in announced, announced
    page.wait_for_function(
        "(ms) => ms.every((m) => document.querySelector('#feed').textContent.includes(m))",
        arg=announced,
        timeout=120_000,
    )
    size = len(list(_walk(_flat(url, job_id)["root"])))
    page.wait_for_function(
        f"() => document.querySelectorAll('#tree .tr').length === {size}", timeout=120_000
    )
    root_chip = page.locator("#tree > .tn > .tr > .chip").first
    assert root_chip.get_attribute("class") == (
        "chip success" if final["state"] == "succeeded" else "chip failure"
    )
    assert not page.errors, page.errors  # type: ignore[attr-defined]


def _big_tree() -> dict[str, Any]:
    """A real engine snapshot of a 200+-node tree, paused with one deep leaf running: ten
    announced stages of 19 skills, long names, and a chain of nested named groups."""
    from behaviors import Announce, Behavior, Executor, Node, Sequence

    def wait() -> Any:
        while True:
            yield

    stages: list[Node] = []
    for s in range(10):
        skills: list[Node] = [
            Behavior(
                lambda: True, name=f"stage_{s}_skill_{k}" + ("_with_a_long_name" * 4) * (k == 3)
            )
            for k in range(19)
        ]
        if s == 8:
            skills[12] = Behavior(wait, name="the_running_skill")
        seq = skills[0]
        for b in skills[1:]:
            seq = seq & b
        stages.append(Announce(seq, f"Stage {s}: a task-given message"))
    deep: Node = Behavior(lambda: True, name="innermost")
    for d in range(18):
        deep = Sequence(Behavior(lambda: True, name=f"level_{d}"), deep).named(f"group {d}")
    root = stages[0]
    for st in [*stages[1:9], deep, stages[9]]:
        root = root & st
    ex = Executor(root)
    for _ in range(3):
        ex.step()
    snap = ex.snapshot(flatten=True)
    ex.close()  # halts; the snapshot above keeps the running statuses
    return {**snap, "state": "running", "breakpoints": []}


def test_a_200_node_tree_at_1280x800_and_the_keyboard(
    served: Any, new_page: Callable[..., Page]
) -> None:
    """The tree panel with a big tree (served to the page in place of a job's): one row per
    node, the running skill scrolled into the panel, nothing overflows; panels, tree rows and
    the e-stop work from the keyboard."""
    url = served.url
    snap = _big_tree()
    size = len(list(_walk(snap["root"])))
    assert size >= 200
    job = {
        "id": 999999, "task": "big_tree", "params": {}, "on_failure": "fail", "state": "running",
        "attempt": 1, "created_at": 0.0, "updated_at": 1e12, "started_at": 0.0,
        "finished_at": None, "result": None, "error": None, "timings": None,
    }  # fmt: skip
    pg = new_page(1280, 800)
    pg.set_default_timeout(120_000)
    pg.route("**/viser/**", lambda route: route.abort())  # no WebGL: this is about the tree
    pg.route("**/api/jobs?limit=25", lambda route: route.fulfill(json=[job]))
    pg.route("**/api/jobs/999999", lambda route: route.fulfill(json=job))
    pg.route("**/api/jobs/999999/tree?flatten=true", lambda route: route.fulfill(json=snap))
    pg.route("**/api/jobs/999999/events?limit=200", lambda route: route.fulfill(json=[]))
    pg.goto(f"{url}/?token={TOKEN}")
    pg.wait_for_selector('#conn[data-state="open"]')
    pg.wait_for_function(f"() => document.querySelectorAll('#tree .tr').length === {size}")
    row = pg.wait_for_function(
        f"() => {{ const r = ({RUNNING_ROW_JS})(); return r && r.inside && r; }}"
    ).json_value()
    assert row["name"] == "the_running_skill", row
    overflow = pg.evaluate(OVERFLOW_JS)
    assert overflow == {"tree": 0, "panel": 0, "rowsOutside": 0, "page": 0}, overflow
    pg.screenshot(path=str(ARTIFACTS / "tree-200-nodes.png"))

    # Keyboard: Alt+2 reaches the tree, arrows walk its rows, Enter shows a node's details.
    pg.keyboard.press("Alt+2")
    assert pg.evaluate("() => document.activeElement.classList.contains('tr')")
    first = pg.evaluate("() => document.activeElement.dataset.id")
    pg.keyboard.press("ArrowDown")
    second = pg.evaluate("() => document.activeElement.dataset.id")
    assert second != first
    pg.keyboard.press("Enter")
    pg.wait_for_function(
        "(id) => document.querySelector('#tree-details').textContent.includes(`#${id}`)",
        arg=second,
    )
    for n, panel in enumerate(("view", "tree-panel", "jobs-panel", "camera-panel"), start=1):
        pg.keyboard.press(f"Alt+{n}")
        inside = f"() => document.querySelector('#{panel}').contains(document.activeElement)"
        assert pg.evaluate(inside), panel
    assert "Esc" in pg.inner_text("#estop")
    pg.keyboard.press("Escape")  # the e-stop, from wherever the focus is
    pg.wait_for_selector("#estop-banner:not([hidden])")
    assert httpx.get(f"{url}/api/health").json()["estop"] is True
    pg.click("#release", no_wait_after=True)
    pg.wait_for_selector("#estop-banner", state="hidden")
    assert httpx.get(f"{url}/api/health").json()["estop"] is False
    assert not pg.errors, pg.errors  # type: ignore[attr-defined]
