"""Soak: jobs back to back with event clients connected; the server's memory and fds stay flat.

Starts a real `bartop serve` (realtime) on a free loopback port with a temporary data dir,
connects `--clients` websocket event clients (all but one read everything; one reads nothing,
the slow reader the server must skip, not buffer), then submits `--jobs` small jobs one after
another (alternating `home` and a short `move_joints`), waiting for each to finish. It samples
the server process's RSS and open file descriptors after every job and its real-time factor
throughout.

    python bench/soak.py [--jobs 100] [--clients 20] [--rtf 2]

One JSON line per 10 jobs; the last is the summary: {jobs, rss_mb_start, rss_mb_end,
rss_slope_mb_per_100_jobs (least squares over the run, after the first 10 jobs warm up),
fds_start, fds_end, rtf_min (the lowest windowed rtf sampled while jobs ran, over --rtf)}.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np
import websockets
from _server import free_port, start_server

TOKEN = "soak-token"
H = {"Authorization": f"Bearer {TOKEN}"}
# A short move from the home pose (robot/assets/arms_robot.xml keyframe) and back.
HOME_NEAR = [-1.5, 0.5, 0.9, 1.6, -0.5, 1.0, -2.0]


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return float(line.split()[1]) / 1024.0
    raise RuntimeError(f"no VmRSS for pid {pid}")


def fds(pid: int) -> int:
    return len(os.listdir(f"/proc/{pid}/fd"))


class EventClients:
    """`n` websocket clients on their own asyncio loop; client 0 never reads."""

    def __init__(self, port: int, n: int) -> None:
        self.url = f"ws://127.0.0.1:{port}/api/events"
        self.n = n
        self.received = [0] * n
        self._stop = threading.Event()
        self._thread = threading.Thread(target=lambda: asyncio.run(self._main()), daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(10)

    async def _client(self, i: int) -> None:
        async with websockets.connect(self.url, additional_headers=H, max_size=None) as ws:
            while not self._stop.is_set():
                if i == 0:
                    await asyncio.sleep(0.2)  # the slow reader: connected, reading nothing
                    continue
                try:
                    await asyncio.wait_for(ws.recv(), timeout=0.5)
                    self.received[i] += 1
                except TimeoutError:
                    continue

    async def _main(self) -> None:
        await asyncio.gather(*(self._client(i) for i in range(self.n)), return_exceptions=True)


def run_job(client: httpx.Client, k: int, timeout_s: float = 60.0) -> str:
    body = (
        {"task": "home", "params": {}}
        if k % 2
        else {"task": "move_joints", "params": {"q": HOME_NEAR}}
    )
    r = client.post("/api/jobs", json=body)
    r.raise_for_status()
    job_id = r.json()["id"]
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        state = str(client.get(f"/api/jobs/{job_id}").json()["state"])
        if state in ("succeeded", "failed", "cancelled", "interrupted"):
            return state
        time.sleep(0.05)
    raise RuntimeError(f"job {job_id} did not finish within {timeout_s} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=100)
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--rtf", type=float, default=2.0)
    args = ap.parse_args()
    port = free_port()
    rss: list[float] = []
    fd: list[int] = []
    rtfs: list[float] = []
    states: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as data_dir:
        proc = start_server(port, data_dir, TOKEN, args.rtf)
        clients = EventClients(port, args.clients)
        try:
            with httpx.Client(base_url=f"http://127.0.0.1:{port}", headers=H, timeout=30) as c:
                clients.start()
                time.sleep(2.0)  # all connected, the rtf window filled
                rss.append(rss_mb(proc.pid))
                fd.append(fds(proc.pid))
                done = threading.Event()

                def sample_rtf() -> None:
                    while not done.wait(0.5):
                        rtfs.append(float(c.get("/api/health").json()["rtf"]))

                sampler = threading.Thread(target=sample_rtf)
                sampler.start()
                try:
                    for k in range(args.jobs):
                        state = run_job(c, k)
                        states[state] = states.get(state, 0) + 1
                        rss.append(rss_mb(proc.pid))
                        fd.append(fds(proc.pid))
                        if (k + 1) % 10 == 0:
                            row = {"jobs": k + 1, "rss_mb": rss[-1], "fds": fd[-1]}
                            print(json.dumps(row), flush=True)
                finally:
                    done.set()
                    sampler.join()
        finally:
            clients.stop()
            proc.terminate()
            proc.wait(30)
    warm = min(10, len(rss) - 2)
    x = np.arange(warm, len(rss), dtype=float)
    slope = float(np.polyfit(x, np.asarray(rss[warm:]), 1)[0]) if len(x) >= 2 else 0.0
    print(
        json.dumps(
            {
                "summary": True,
                "jobs": args.jobs,
                "states": states,
                "clients": args.clients,
                "rss_mb_start": round(rss[0], 1),
                "rss_mb_end": round(rss[-1], 1),
                "rss_slope_mb_per_100_jobs": round(slope * 100.0, 2),
                "fds_start": fd[0],
                "fds_end": fd[-1],
                "rtf_target": args.rtf,
                "rtf_min": round(min(rtfs[2:] or rtfs or [0.0]), 3),
                "events_received_median": float(np.median(clients.received[1:] or [0])),
            }
        ),
        flush=True,
    )


if __name__ == "__main__":
    main()
