"""API under load: durable enqueue rate, GET latency while a job runs, websocket fan-out.

Starts a real `bartop serve` (realtime, rtf 1) on a free loopback port with a temporary data
dir, then measures, in order:
  enqueue_per_s   jobs POSTed (each committed to SQLite before its 201) per second, queue paused
  get_p99_ms      GET /api/jobs/{id} and /api/robot latency with 4 client threads, a job running
  ws_clients/ws_hz/ws_p99_ms   20 websocket clients: state messages per second each and the
                  p99 delivery latency (server wall stamp to client receipt, same host)
  rtf_drop        1 - (real-time factor under the websocket load) / (idle real-time factor)
Run: `python bench/api_load.py [--jobs 500] [--clients 20] [--seconds 10] [--steps enqueue]`
(`--steps` picks a subset: idle,enqueue,get,ws; the summary then holds those keys only).
The server runs from whatever `server` package PYTHONPATH finds, so the same script measures
two trees side by side.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import multiprocessing as mp
import os
import statistics
import tempfile
import threading
import time

import httpx
import numpy as np
import websockets
from _server import free_port, start_server

TOKEN = "bench-token"
H = {"Authorization": f"Bearer {TOKEN}"}


def rtf_over(client: httpx.Client, seconds: float) -> float:
    """Median of the server's windowed real-time factor sampled over `seconds`."""
    samples = []
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        samples.append(client.get("/api/health").json()["rtf"])
        time.sleep(0.25)
    return float(statistics.median(samples))


def _post_jobs(base: str, count: int) -> None:
    with httpx.Client(base_url=base, headers=H, timeout=10) as c:
        for _ in range(count):
            r = c.post("/api/jobs", json={"task": "home", "params": {}})
            assert r.status_code == 201, r.text


def cpu_s(pid: int) -> float:
    """User + system CPU seconds the process has used (its threads together)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bench_enqueue(
    client: httpx.Client, base: str, n: int, clients: int, pid: int
) -> tuple[float, float]:
    """`clients` client processes POST n jobs in all; each 201 means committed with fsync.
    Returns (jobs per second, server CPU ms per job: the process's CPU while enqueuing less
    what it burns idle over the same time, i.e. the simulation loop's share, measured for 2 s
    first; a figure that a loaded machine distorts less than the rate).

    Processes, not threads: one Python httpx client spends ~2 ms per request itself, so a
    client in one process measured the client, not the server."""
    client.post("/api/executor/pause")
    ctx = mp.get_context("spawn")
    with ctx.Pool(clients) as pool:
        pool.apply(time.sleep, (0,))  # the workers are up before the clock starts
        idle0, w0 = cpu_s(pid), time.perf_counter()
        time.sleep(2.0)
        idle_per_s = (cpu_s(pid) - idle0) / (time.perf_counter() - w0)
        cpu0, t0 = cpu_s(pid), time.perf_counter()
        pool.starmap(_post_jobs, [(base, n // clients)] * clients)
        done = (n // clients) * clients
        elapsed = time.perf_counter() - t0
        rate = done / elapsed
        cpu_ms = (cpu_s(pid) - cpu0 - idle_per_s * elapsed) / done * 1e3
    for job in client.get("/api/jobs", params={"state": "queued", "limit": 1000}).json():
        client.post(f"/api/jobs/{job['id']}/cancel")
    return rate, cpu_ms


def bench_get_under_load(client: httpx.Client, base: str, seconds: float) -> float:
    job = client.post(
        "/api/jobs",
        json={"task": "move_joints", "params": {"q": [1.0, 0.7, 0.6, 2.0, 0.6, 1.0, 1.2]}},
    )
    client.post("/api/executor/resume")
    latencies: list[float] = []
    lock = threading.Lock()

    def worker() -> None:
        with httpx.Client(base_url=base, headers=H, timeout=10) as c:
            t_end = time.monotonic() + seconds
            while time.monotonic() < t_end:
                for path in (f"/api/jobs/{job.json()['id']}", "/api/robot"):
                    t0 = time.perf_counter()
                    c.get(path)
                    with lock:
                        latencies.append((time.perf_counter() - t0) * 1e3)

    threads = [threading.Thread(target=worker) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return float(np.percentile(latencies, 99))


async def ws_client(url: str, seconds: float, lat: list[float], counts: list[int]) -> None:
    async with websockets.connect(url, additional_headers=H, max_size=None) as ws:
        n = 0
        t_end = time.monotonic() + seconds
        while time.monotonic() < t_end:
            try:
                msg = json.loads(await asyncio.wait_for(ws.recv(), timeout=1.0))
            except TimeoutError:
                continue
            if msg["type"] == "state":
                n += 1
                lat.append((time.time() - msg["data"]["wall_s"]) * 1e3)
        counts.append(n)


async def bench_ws(port: int, clients: int, seconds: float) -> tuple[float, float]:
    lat: list[float] = []
    counts: list[int] = []
    url = f"ws://127.0.0.1:{port}/api/events"
    await asyncio.gather(*(ws_client(url, seconds, lat, counts) for _ in range(clients)))
    return float(statistics.median(counts)) / seconds, float(np.percentile(lat, 99))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--jobs", type=int, default=500)
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--enqueue-clients", dest="enqueue_clients", type=int, default=4)
    ap.add_argument("--steps", default="idle,enqueue,get,ws", help="comma list of steps to run")
    args = ap.parse_args()
    steps = set(args.steps.split(","))
    unknown = steps - {"idle", "enqueue", "get", "ws"}
    if unknown:
        ap.error(f"unknown steps {sorted(unknown)}; known: idle, enqueue, get, ws")
    summary: dict[str, object] = {"summary": True}
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryDirectory() as data_dir:
        proc = start_server(port, data_dir, TOKEN)
        try:
            with httpx.Client(base_url=base, headers=H, timeout=10) as client:
                rtf_idle = rtf_over(client, 3.0) if steps & {"idle", "ws"} else 0.0
                if "idle" in steps:
                    print(json.dumps({"step": "idle", "rtf": round(rtf_idle, 3)}), flush=True)
                if "enqueue" in steps:
                    enqueue_1, _ = bench_enqueue(client, base, args.jobs, 1, proc.pid)
                    enqueue, cpu_ms = bench_enqueue(
                        client, base, args.jobs, args.enqueue_clients, proc.pid
                    )
                    row = {
                        "jobs": args.jobs,
                        "enqueue_per_s_1_client": round(enqueue_1, 1),
                        "enqueue_per_s": round(enqueue, 1),
                        "enqueue_clients": args.enqueue_clients,
                        "server_cpu_ms_per_enqueue": round(cpu_ms, 3),
                    }
                    print(json.dumps({"step": "enqueue", **row}), flush=True)
                    summary.update(row)
                if "get" in steps:
                    get_p99 = bench_get_under_load(client, base, min(args.seconds, 5.0))
                    print(json.dumps({"step": "get", "get_p99_ms": round(get_p99, 2)}), flush=True)
                    summary["get_p99_ms"] = round(get_p99, 2)
                if "ws" in steps:
                    rtf_box: list[float] = []
                    sampler = threading.Thread(
                        target=lambda: rtf_box.append(rtf_over(client, args.seconds - 1.0))
                    )
                    sampler.start()
                    ws_hz, ws_p99 = asyncio.run(bench_ws(port, args.clients, args.seconds))
                    sampler.join()
                    print(
                        json.dumps(
                            {
                                "step": "ws",
                                "ws_hz": round(ws_hz, 2),
                                "ws_p99_ms": round(ws_p99, 2),
                                "rtf": rtf_box[0],
                            }
                        ),
                        flush=True,
                    )
                    summary.update(
                        ws_clients=args.clients,
                        ws_hz=round(ws_hz, 2),
                        ws_p99_ms=round(ws_p99, 2),
                        rtf_drop=round(max(0.0, 1.0 - rtf_box[0] / rtf_idle), 3),
                    )
        finally:
            proc.terminate()
            proc.wait(20)
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
