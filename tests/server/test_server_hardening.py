"""Hardening: viser only through the relay, the tick watchdog, slow event clients."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import viser
import websockets.sync.client as ws_client
from fastapi.testclient import TestClient
from pydantic import BaseModel, ConfigDict
from websockets.exceptions import InvalidStatus

from behaviors import Behavior, Node
from robot import ARMS
from server import create_app
from server.viser_guard import RELAY_HEADER
from tasks import CATALOG, Task, TaskCatalog, TaskContext

from .conftest import OPERATOR_TOKEN, Api, make_settings

PROTOCOL = [f"viser-v{viser.__version__}"]
STALL_S = 2.0
# Far from home on every joint, so a trajectory there is still moving when the tree stalls.
Q_FAR = np.array([1.2, 0.9, 0.8, 2.0, 0.8, 0.9, 1.4])


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


# -- viser's side door ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def console_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    settings = make_settings(
        tmp_path_factory.mktemp("guard"), console=True, viser_port=_free_port()
    )
    with TestClient(create_app(settings)) as c:
        yield c


def _direct(port: int, headers: dict[str, str]) -> Any:
    return ws_client.connect(
        f"ws://127.0.0.1:{port}/",
        subprotocols=PROTOCOL,  # type: ignore[arg-type]
        additional_headers=headers,
        open_timeout=5,
    )


@pytest.mark.parametrize(
    "headers",
    [
        {"Origin": "http://evil.example"},
        {},
        {"Origin": "http://127.0.0.1:8000", RELAY_HEADER: "a-guessed-secret"},
    ],
    ids=["foreign-origin", "no-origin", "wrong-secret"],
)
def test_viser_port_refuses_a_websocket_without_the_relay_secret(
    console_client: TestClient, headers: dict[str, str]
) -> None:
    rt = console_client.app.state.runtime  # type: ignore[attr-defined]
    with pytest.raises(InvalidStatus) as refused:
        _direct(rt.settings.viser_port, headers)
    assert refused.value.response.status_code == 403
    assert rt.console.clients == 0  # refused at the handshake: viser never saw a client


def test_viser_port_serves_its_files_only_to_the_relay(console_client: TestClient) -> None:
    import httpx

    rt = console_client.app.state.runtime  # type: ignore[attr-defined]
    url = f"http://127.0.0.1:{rt.settings.viser_port}/"
    assert httpx.get(url, timeout=5).status_code == 403
    ok = httpx.get(url, headers={RELAY_HEADER: rt.viser_secret}, timeout=5)
    assert ok.status_code == 200 and "<html" in ok.text.lower()


def test_the_console_3d_view_still_works_through_the_relay(console_client: TestClient) -> None:
    auth = {"Authorization": f"Bearer {OPERATOR_TOKEN}"}
    assert console_client.get("/viser/", headers=auth).status_code == 200
    with console_client.websocket_connect("/viser/", headers=auth, subprotocols=PROTOCOL) as ws:
        first = ws.receive_bytes()  # viser's first scene frame, relayed end to end
    assert len(first) > 0


# -- the tick watchdog ---------------------------------------------------------------------------


class NoParams(BaseModel):
    model_config = ConfigDict(extra="forbid")


def _stall_tree(_: NoParams, ctx: TaskContext) -> Node:
    """Start a long move, let it run 0.3 s, then a leaf that blocks the loop thread (the bug
    the watchdog is for), then wait forever (a job that would otherwise keep going)."""
    world = ctx.world
    blocked = threading.Event()

    def start_move() -> bool:
        world.move_joints(Q_FAR)
        return True

    def moving() -> Any:
        t_end = world.now() + 0.3
        while world.now() < t_end:
            yield
        return True

    def block() -> bool:
        if not blocked.is_set():
            blocked.set()
            time.sleep(STALL_S)
        return True

    def forever() -> Any:
        while True:
            yield

    return (
        Behavior(start_move, name="start_move")
        & Behavior(moving, name="moving")
        & Behavior(block, name="block")
        & Behavior(forever, name="forever")
    )


def _with_stall_task() -> TaskCatalog:
    catalog = TaskCatalog()
    for task in CATALOG:
        catalog.register(task)
    catalog.register(Task("stall", "Stall", "blocks the loop thread", NoParams, _stall_tree))
    return catalog


def _wait(cond: Callable[[], bool], timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.01)


def test_a_leaf_blocking_2s_trips_the_watchdog(api_factory: Callable[..., Api]) -> None:
    api = api_factory(pacing="realtime", rtf=1.0, watchdog_s=0.2)
    rt = api.client.app.state.runtime  # type: ignore[attr-defined]
    rt.jobs.catalog = _with_stall_task()
    v_max = rt.world.limits.v_max[rt.world.robot_spec.arm_slice]
    with api.client.websocket_connect("/api/events", headers=api.op) as events:
        job = api.submit("stall")
        _wait(lambda: _in_block(rt), 30, "the stall")
        health_s: list[float] = []
        speeds: list[float] = []
        t_stall_end = time.monotonic() + STALL_S - 0.3
        while time.monotonic() < t_stall_end:
            t0 = time.perf_counter()
            r = api.client.get("/api/health")
            health_s.append(time.perf_counter() - t0)
            assert r.status_code == 200
            dq = np.array(api.client.get("/api/robot", headers=api.op).json()["arm"]["dq"])
            speeds.append(float(np.max(np.abs(dq) / v_max)))
            time.sleep(0.02)
        # Stuck behind the 2 s tick, health would take seconds; it kept answering. The bounds
        # are loose for a shared machine (load ~10 on 2 cores gave single 0.6 s hiccups while
        # the median stayed ~10 ms); a quiet machine shows the 100 ms target.
        assert len(health_s) >= 10
        assert float(np.median(health_s)) < 0.1, f"median /api/health {np.median(health_s):.3f} s"
        assert max(health_s) < STALL_S / 2, f"/api/health took up to {max(health_s):.2f} s"
        assert max(speeds) <= 1.0 + 1e-6, "an arm joint exceeded its speed limit in the stall"
        assert rt.watchdog_trips == 1
        row = api.job(job["id"])
        assert row["state"] == "paused" and row["error"].startswith("watchdog:"), row
        notice = None
        for _ in range(5000):
            msg = events.receive_json()
            if msg["type"] == "executor" and msg["data"].get("reason") == "watchdog":
                notice = msg["data"]
                break
        assert notice is not None, "no executor event with reason watchdog reached the client"
        assert notice["state"] == "paused" and notice["job_id"] == job["id"]
    # After the stall the tree stays paused and the arm holds where it stopped: it does not
    # carry on to the move's goal, though the unblocked tree went on to its next leaf.
    t_sim = rt.world.now()
    _wait(lambda: rt.world.now() > t_sim + 1.0, 30, "a simulated second after the stall")
    state = api.client.get("/api/robot", headers=api.op).json()
    assert api.job(job["id"])["state"] == "paused"
    assert rt.jobs.active.executor.paused
    assert np.linalg.norm(np.array(state["arm"]["q"]) - Q_FAR) > 0.3
    assert np.max(np.abs(state["arm"]["dq"])) < 0.05
    audit = api.client.get("/api/audit", headers=api.op).json()
    assert any(a["action"] == "watchdog" and a["target"] == f"job:{job['id']}" for a in audit)
    # The operator resumes once the cause is gone; the job carries on.
    r = api.post(f"/api/jobs/{job['id']}/resume")
    assert r.status_code == 200 and r.json()["state"] == "running"


def _in_block(rt: Any) -> bool:
    a = rt.jobs.active
    if a is None:
        return False
    block = next(n for n in a.executor.root.walk() if n.name == "block")
    # The moving leaf has finished, so the tick in progress is the one stuck in `block`.
    moving = next(n for n in a.executor.root.walk() if n.name == "moving")
    return moving.successes == 1 and block.successes == 0


# -- slow event clients --------------------------------------------------------------------------


def test_a_slow_event_client_is_skipped_not_buffered(tmp_path: Path) -> None:
    """A real server (uvicorn, a real socket): a client that reads nothing for 10 s with a
    tiny receive buffer, while state flows at ~6 MB/s (the robot's own 30 Hz plus 64 KB state
    frames at 100 Hz, so the kernel's socket buffers fill within a second, as they would for a
    slow remote link). Its mailbox stays bounded (state is latest-wins), the server's memory
    stays flat (buffering 10 s of it would be 60 MB), and the robot keeps its real-time pace."""
    import uvicorn

    port = _free_port()
    settings = make_settings(
        tmp_path / "data", pacing="realtime", rtf=1.0, allowed_hosts=["127.0.0.1"]
    )
    app = create_app(settings)
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="error"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    _wait(lambda: server.started, 60, "uvicorn")
    try:
        rt = app.state.runtime
        sock = socket.socket()
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        sock.connect(("127.0.0.1", port))
        sock.sendall(
            (
                "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                "Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                f"Sec-WebSocket-Version: 13\r\nAuthorization: Bearer {OPERATOR_TOKEN}\r\n\r\n"
            ).encode()
        )
        _wait(lambda: rt.hub.clients == 1, 30, "the slow client's subscription")
        box = rt.hub._boxes[0]
        rss0 = _rss_mb()
        sim0, wall0 = rt.world.now(), time.monotonic()
        pending: list[int] = []
        t_end = wall0 + 10.0
        pad = "x" * 65536

        def flood() -> None:
            while time.monotonic() < t_end:
                rt.hub.publish("state", rt.world.now(), {"pad": pad, "wall_s": time.time()})
                time.sleep(0.01)

        flooder = threading.Thread(target=flood)
        flooder.start()
        while time.monotonic() < t_end:  # the client reads nothing meanwhile
            pending.append(box.pending())
            time.sleep(0.1)
        flooder.join()
        sim_rate = (rt.world.now() - sim0) / (time.monotonic() - wall0)
        rss1 = _rss_mb()
        assert box.dropped > 100, "the stalled client was sent everything: nothing was skipped"
        assert max(pending) <= 50  # latest-wins state + a few others, not 10 s of frames
        assert rss1 - rss0 < 50.0, f"server memory grew {rss1 - rss0:.1f} MB for one slow reader"
        # Loose on purpose (a shared machine): the robot was not held back by the client.
        assert sim_rate > 0.5, f"simulated time ran at {sim_rate:.2f}x wall time"
        sock.close()
    finally:
        server.should_exit = True
        thread.join(30)


def _rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return float(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status")


# -- the typed robot state -----------------------------------------------------------------------


def test_api_robot_is_a_typed_model(api: Api) -> None:
    spec = api.client.get("/openapi.json").json()
    ok = spec["paths"]["/api/robot"]["get"]["responses"]["200"]["content"]["application/json"]
    name = ok["schema"]["$ref"].rsplit("/", 1)[1]
    model = spec["components"]["schemas"][name]
    assert {"t", "arm", "hand", "neck", "ft", "tactile", "ee", "estop"} <= set(model["required"])
    arm = spec["components"]["schemas"]["ArmState"]
    assert {"q", "dq", "tau", "q_des", "mode"} <= set(arm["required"])
    body = api.client.get("/api/robot", headers=api.viewer).json()
    assert len(body["arm"]["dq"]) == len(ARMS.arm) and isinstance(body["estop"], bool)
