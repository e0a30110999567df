"""Shared by the browser tests: `bartop serve` in a subprocess and a headless Debian chromium."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import httpx
import pytest
from playwright.sync_api import ConsoleMessage, Page, sync_playwright

CHROMIUM = "/usr/bin/chromium"
ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts" / "console"
FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Server:
    """`bartop serve` in a subprocess, restartable on the same ports and data dir."""

    def __init__(
        self, data_dir: Path, token: str, rtf: float = 0.25, realism: str = "ideal"
    ) -> None:
        self.port, self.viser_port = _free_port(), _free_port()
        self.data_dir = data_dir
        self.token = token
        self.rtf = rtf
        self.realism = realism
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc: subprocess.Popen[bytes] | None = None
        self.stop_s = 0.0  # how long the last stop took, SIGTERM to exit

    def start(self) -> None:
        args = [
            "--port",
            str(self.port),
            "--viser-port",
            str(self.viser_port),
            "--data-dir",
            str(self.data_dir),
            "--realism",
            self.realism,
            "--rtf",
            str(self.rtf),
            # Software-rendered chromium takes a core of the two: a tick can run 200 ms late
            # (the realtime default budget) with nothing blocking it. These tests are about
            # the console; the watchdog has its own (tests/server/test_server_hardening.py).
            "--watchdog-s",
            "2.0",
        ]
        # The server's own log, kept with its data: a test that fails on it can be read after.
        self.log = open(self.data_dir / "serve.log", "ab")  # noqa: SIM115 (closed in stop)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "server.cli", "serve", *args],
            env={**os.environ, "BARTOP_TOKEN": self.token},
            stdout=self.log,
            stderr=subprocess.STDOUT,
        )
        deadline = time.monotonic() + 60
        while True:
            assert self.proc.poll() is None, "bartop serve exited"
            try:
                if httpx.get(f"{self.url}/api/health", timeout=1).status_code == 200:
                    return
            except httpx.HTTPError:
                pass
            assert time.monotonic() < deadline, "bartop serve did not start"
            time.sleep(0.2)

    def stop(self) -> None:
        """SIGTERM, as an operator's Ctrl-C or a service manager would; a server that takes
        over 20 s to go fails the test with every thread's stack from its log."""
        if self.proc is not None and self.proc.poll() is None:
            began = time.monotonic()
            self.proc.terminate()
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.send_signal(signal.SIGUSR1)  # faulthandler: dump the stacks
                time.sleep(1.0)
                self.proc.kill()
                self.proc.wait(10)
                self.log.close()
                tail = (self.data_dir / "serve.log").read_text(errors="replace")[-12_000:]
                pytest.fail(f"bartop serve ignored SIGTERM for 20 s; its log:\n{tail}")
            self.stop_s = time.monotonic() - began
        if self.proc is not None:
            self.log.close()


@pytest.fixture(scope="module")
def start_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Callable[..., Server]]:
    """`start_server(token, rtf=..., realism=...)`: a started server, stopped when the module
    is done."""
    started: list[Server] = []

    def start(token: str, rtf: float = 0.25, realism: str = "ideal") -> Server:
        s = Server(tmp_path_factory.mktemp("browser"), token, rtf, realism)
        started.append(s)
        s.start()
        return s

    yield start
    for s in started:
        s.stop()


@pytest.fixture(scope="module")
def new_page() -> Iterator[Callable[..., Page]]:
    """`new_page(width, height)`: a page in headless chromium; `page.errors` collects our page's
    console errors and uncaught exceptions."""
    assert Path(CHROMIUM).exists(), "Debian's chromium is missing: run scripts/setup-system.sh"
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=FLAGS)

        def make(width: int, height: int) -> Page:
            pg = browser.new_page(viewport={"width": width, "height": height})
            pg.errors = []  # type: ignore[attr-defined]

            def on_console(msg: ConsoleMessage) -> None:
                # Our page's errors only: viser's own client (in the iframe) logs WebGL chatter.
                if msg.type == "error" and "/viser/" not in (msg.location.get("url") or ""):
                    pg.errors.append(msg.text)  # type: ignore[attr-defined]

            pg.on("console", on_console)
            pg.on("pageerror", lambda exc: pg.errors.append(str(exc)))  # type: ignore[attr-defined]
            return pg

        yield make
        browser.close()
