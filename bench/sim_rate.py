"""Simulation speed: physics + control steps per second, real-time factor, camera frame times.

Two workloads per repeat: the arm tracking trajectories back and forth (`steps_per_s`, `rtf`),
and the scene at rest, the arm held at home and the objects resting (`rest_steps_per_s`,
`rest_rtf`: a robot waiting between tasks, with the product's controller running). Prints one
JSON object per repeat and a summary line with keys steps_per_s, rtf, rest_steps_per_s,
rest_rtf, rgb_ms and depth_ms (medians).
Run: `python bench/sim_rate.py [--seconds 5] [--repeats 3]`.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

from robot import ARMS, World


def time_stepping(world: World, sim_seconds: float) -> dict[str, float]:
    """Wall time to simulate `sim_seconds` with the arm tracking trajectories back and forth."""
    home = world.home_configuration()
    offsets = (np.array([0.5, -0.3, 0.4, 0.5, -0.6, 0.4, 0.8]), np.zeros(7))
    n_periods = round(sim_seconds / world.control_period_s)
    chunk = round(1.0 / world.control_period_s)
    t0 = time.perf_counter()
    done = 0
    i = 0
    while done < n_periods:
        if world.trajectory_done():
            world.move_joints(home + offsets[i % 2])
            i += 1
        step = min(chunk, n_periods - done)
        world.step(step)
        done += step
    wall = time.perf_counter() - t0
    physics_steps = n_periods * round(world.control_period_s / world.dt_s)
    return {"steps_per_s": physics_steps / wall, "rtf": sim_seconds / wall}


def time_resting(world: World, sim_seconds: float, settle_s: float = 1.0) -> dict[str, float]:
    """Wall time to simulate `sim_seconds` of the arm held at home with the objects at rest
    (after `settle_s` for them to land)."""
    world.hold()
    world.run_for(settle_s)
    n_periods = round(sim_seconds / world.control_period_s)
    t0 = time.perf_counter()
    world.step(n_periods)
    wall = time.perf_counter() - t0
    physics_steps = n_periods * round(world.control_period_s / world.dt_s)
    return {"rest_steps_per_s": physics_steps / wall, "rest_rtf": sim_seconds / wall}


def time_camera(world: World, camera: str, depth: bool, frames: int) -> float:
    """Median milliseconds per frame."""
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        if depth:
            world.depth_image(camera, noisy=False)
        else:
            world.render_rgb(camera)
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per repeat")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--realism", default="realistic", choices=["realistic", "ideal"])
    args = ap.parse_args()
    world = World("bench", seed=0, realism=args.realism)
    runs = []
    for r in range(args.repeats):
        world.reset(seed=r)
        res = time_stepping(world, args.seconds)
        world.reset(seed=r)
        res |= time_resting(world, args.seconds)
        runs.append(res)
        print(json.dumps({"repeat": r, **{k: round(v, 2) for k, v in res.items()}}), flush=True)
    rgb_cam, depth_cam = "stereo_left", "tof"
    rgb_ms = time_camera(world, rgb_cam, False, args.frames) if world.gl_available else None
    depth_ms = time_camera(world, depth_cam, True, args.frames)
    summary = {
        "summary": True,
        "steps_per_s": round(statistics.median(r["steps_per_s"] for r in runs), 1),
        "rtf": round(statistics.median(r["rtf"] for r in runs), 2),
        "rest_steps_per_s": round(statistics.median(r["rest_steps_per_s"] for r in runs), 1),
        "rest_rtf": round(statistics.median(r["rest_rtf"] for r in runs), 2),
        "rgb_ms": None if rgb_ms is None else round(rgb_ms, 2),
        "depth_ms": round(depth_ms, 2),
        "rgb_resolution": [ARMS.camera(rgb_cam).width, ARMS.camera(rgb_cam).height],
        "depth_resolution": [ARMS.camera(depth_cam).width, ARMS.camera(depth_cam).height],
        "gl": world.gl_available,
        "realism": args.realism,
        "control_period_s": world.control_period_s,
    }
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
