"""Console throughput: pose batches a connected viser client receives per second, and the CPU
the console costs, with poses at 30 Hz + the depth cloud at 10 Hz + camera JPEGs at 10 Hz.

A World (not stepping: only console work is measured) feeds a ConsoleScene on a free loopback
port; a websocket client connected straight to viser decodes every frame and counts those that
carry body pose updates. server_cpu is this process's CPU time over wall time (fraction of one
core), the client's own decoding excluded by running it in a child process.
Run: `python bench/console_rate.py [--seconds 10] [--repeats 3]`.
"""

from __future__ import annotations

import argparse
import asyncio
import io
import json
import multiprocessing as mp
import os
import socket
import statistics
import threading
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import msgspec
import numpy as np
import viser
import websockets
import zstandard
from PIL import Image
from websockets.typing import Subprotocol

from console import ConsoleScene
from robot import World

POSE_TYPES = {"SetPositionMessage", "SetOrientationMessage"}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def count_pose_frames(port: int, seconds: float, out: Any) -> None:
    """Child process: connect like a browser and count frames carrying pose updates."""

    async def run() -> int:
        dctx = zstandard.ZstdDecompressor()
        frames = 0
        protocol = Subprotocol(f"viser-v{viser.__version__}")
        async with websockets.connect(
            f"ws://127.0.0.1:{port}/", max_size=None, subprotocols=[protocol]
        ) as ws:
            out.put("connected")
            t_end = time.monotonic() + seconds
            while time.monotonic() < t_end:
                try:
                    raw = await asyncio.wait_for(ws.recv(), timeout=1.0)
                except TimeoutError:
                    continue
                if not isinstance(raw, bytes) or len(raw) < 16:
                    continue
                size = int.from_bytes(raw[:8], "little")
                clen = int.from_bytes(raw[8:16], "little")
                inner = msgspec.msgpack.decode(dctx.decompress(raw[16 : 16 + clen], size))
                if any(m.get("type") in POSE_TYPES for m in inner.get("messages", ())):
                    frames += 1
        return frames

    out.put(asyncio.run(run()))


def feed(console: ConsoleScene, world: World, seconds: float, stop: threading.Event) -> None:
    """Poses at 30 Hz, the depth cloud at 10 Hz, a camera JPEG encoded at 10 Hz."""
    pos, quat = world.body_poses()
    # A moving arm over resting objects: the robot's bodies change every frame, the rest not.
    names = world.body_names()
    robot = np.array([n.startswith(("wam_", "hand_", "ft_", "neck_", "head")) for n in names])
    world.point_cloud("tof", noisy=True)  # warm the renderers up outside the timed window
    world.render_rgb("stereo_left")
    t0 = time.perf_counter()
    k = 0
    while not stop.is_set() and time.perf_counter() - t0 < seconds:
        # Jiggle the poses so every update is a real change viser must send.
        console.update_poses(pos + 1e-3 * (k % 2) * robot[:, None], quat)
        if k % 3 == 0:
            console.layers.set_point_cloud(world.point_cloud("tof", noisy=True))
            buf = io.BytesIO()
            Image.fromarray(world.render_rgb("stereo_left")).save(buf, format="JPEG", quality=85)
        k += 1
        time.sleep(max(0.0, t0 + k / 30.0 - time.perf_counter()))


def one_run(seconds: float) -> dict[str, float]:
    world = World("bench", seed=0, realism="realistic")
    port = free_port()
    console = ConsoleScene(world.geom_specs(), world.body_names(), port=port)
    try:
        out: Any = mp.get_context("spawn").Queue()
        client = mp.get_context("spawn").Process(
            target=count_pose_frames, args=(port, seconds, out)
        )
        client.start()
        first = out.get(timeout=60)
        assert first == "connected", first
        stop = threading.Event()
        cpu0, wall0 = time.process_time(), time.perf_counter()
        feed(console, world, seconds, stop)
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
        frames = out.get(timeout=30)
        client.join(10)
    finally:
        console.close()
    return {"viser_hz": frames / seconds, "server_cpu": cpu / wall}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    runs = []
    for r in range(args.repeats):
        res = one_run(args.seconds)
        runs.append(res)
        print(json.dumps({"repeat": r, **{k: round(v, 3) for k, v in res.items()}}), flush=True)
    print(
        json.dumps(
            {
                "summary": True,
                "viser_hz": round(statistics.median(r["viser_hz"] for r in runs), 2),
                "server_cpu": round(statistics.median(r["server_cpu"] for r in runs), 3),
                "load": "poses 30 Hz + tof cloud 10 Hz + 320x240 JPEG 10 Hz",
            }
        ),
        flush=True,
    )


if __name__ == "__main__":
    main()
