"""Crash recovery with a real `bartop serve` process killed by SIGKILL mid-job."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

TOKEN = "crash-test-token"
H = {"Authorization": f"Bearer {TOKEN}"}
POSES = ([1.0, 0.7, 0.6, 2.0, 0.6, 1.0, 1.2], [-1.0, 0.3, -0.6, 1.4, -0.6, 0.4, -1.2])


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Server:
    def __init__(self, data_dir: Path) -> None:
        self.data_dir = data_dir
        self.port = _free_port()
        self.proc: subprocess.Popen[bytes] | None = None

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def start(self, wait_until) -> None:
        env = {**os.environ, "BARTOP_TOKEN": TOKEN}
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "server.cli",
                "serve",
                "--port",
                str(self.port),
                "--data-dir",
                str(self.data_dir),
                "--realism",
                "ideal",
                "--rtf",
                "3",
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        wait_until(self._up, 60.0, poll_s=0.1, what="bartop serve to answer")

    def _up(self) -> bool:
        assert self.proc is not None and self.proc.poll() is None, "server exited"
        try:
            return httpx.get(f"{self.url}/api/health", timeout=1.0).status_code == 200
        except httpx.HTTPError:
            return False

    def kill(self) -> None:
        assert self.proc is not None
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(10)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(20)

    def get(self, path: str) -> httpx.Response:
        return httpx.get(self.url + path, headers=H, timeout=10.0)

    def post(self, path: str, **kw: object) -> httpx.Response:
        return httpx.post(
            self.url + path,
            headers={**H, **kw.pop("headers", {})},  # type: ignore[dict-item]
            timeout=10.0,
            **kw,
        )  # type: ignore[arg-type]


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    s = Server(tmp_path / "data")
    yield s
    s.stop()


def test_sigkill_mid_job_then_restart_recovers(server: Server, wait_until) -> None:
    server.start(wait_until)
    ids = []
    for i in range(4):
        r = server.post(
            "/api/jobs",
            json={"task": "move_joints", "params": {"q": POSES[i % 2]}},
            headers={"Idempotency-Key": f"job-{i}"},
        )
        assert r.status_code == 201
        ids.append(r.json()["id"])
    state = lambda j: server.get(f"/api/jobs/{j}").json()["state"]  # noqa: E731
    wait_until(lambda: state(ids[1]) == "running", 60.0, poll_s=0.05, what="job 2 to run")
    server.kill()

    server.start(wait_until)
    assert [state(j) for j in ids] == ["succeeded", "interrupted", "queued", "queued"]
    ex = server.get("/api/executor").json()
    assert ex["paused"] is True and "unclean" in ex["reason"]
    interrupted = server.get(f"/api/jobs/{ids[1]}").json()
    assert interrupted["started_at"] is not None and interrupted["error"]
    # The same Idempotency-Key and body after the restart return the original job.
    r = server.post(
        "/api/jobs",
        json={"task": "move_joints", "params": {"q": POSES[0]}},
        headers={"Idempotency-Key": "job-0"},
    )
    assert r.status_code == 200 and r.json()["id"] == ids[0]

    assert server.post(f"/api/jobs/{ids[1]}/retry").json()["attempt"] == 2
    assert server.post("/api/executor/resume").json()["paused"] is False
    wait_until(
        lambda: all(state(j) == "succeeded" for j in ids),
        90.0,
        poll_s=0.1,
        what="all four jobs to succeed",
    )
