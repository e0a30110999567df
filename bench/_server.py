"""Start a `bartop serve` for a benchmark: a free loopback port, wait for /api/health."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import httpx


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def start_server(
    port: int, data_dir: str, token: str, rtf: float = 1.0, timeout_s: float = 90.0
) -> subprocess.Popen[bytes]:
    """`bartop serve` (ideal preset) on 127.0.0.1:port with an operator token, once healthy."""
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "server.cli",
            "serve",
            "--port",
            str(port),
            "--data-dir",
            data_dir,
            "--realism",
            "ideal",
            "--rtf",
            str(rtf),
            "--viser-port",
            str(free_port()),
        ],
        env={**os.environ, "BARTOP_TOKEN": token},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200:
                return proc
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    proc.kill()
    raise RuntimeError("bartop serve did not start")
