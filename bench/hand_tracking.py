"""Stereo hand tracking accuracy and speed over the workspace (prints JSON lines, summary last).

Each episode is a seeded World (bench scene, realistic preset: ~1 cm / 0.5° head-camera
extrinsic error, 0.2° encoder offsets) with GL rendering; at each of --poses tool poses sampled
over the table the arm moves there, the neck aims the left stereo camera at the hand, and
`track_hand` runs from the believed joint angles. Errors are the tool-frame origin distance
and rotation angle against the true hand pose in the true left-camera frame, for the tracker
(tracked frames only) and for forward kinematics through the believed extrinsics (every
frame). Poses where the arm hides the hand from a camera (`not_visible`, decided from the
believed state before any search) are counted apart and resampled until --poses frames per
episode were tracked or rejected by the classifier; converged_rate is over those frames.
fps = 1 / median tracking CPU time (time.process_time, single-threaded: one core),
rendering excluded and reported as render_ms_median; track_wall_ms_median is wall time (it
is inflated when the machine's cores are shared).

    MUJOCO_GL=egl .venv/bin/python bench/hand_tracking.py --episodes 3 --poses 10

Ablations: --no-depth (stereo edges alone, no time-of-flight fusion), --all-seeds (every seed
on every frame instead of the FK seed alone when the classifier is confident).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from dataclasses import replace

import cv2
import numpy as np

from robot import World
from robot.perception.hands import (
    TrackerConfig,
    capture_frame,
    pose_error_mm_deg,
    present_hand,
    sample_hand_pose,
    tracker_for,
    true_hand_in_camera,
)


def world_seed(seed: int, episode: int) -> int:
    h = hashlib.sha256(f"bench_hand_tracking:{seed}:{episode}".encode()).digest()
    return int.from_bytes(h[:8], "little") >> 1


def episode(seed: int, e: int, n_poses: int, config: TrackerConfig) -> list[dict]:
    w = World("bench", seed=world_seed(seed, e), realism="realistic", use_gl=True)
    tracker = tracker_for(w, config)
    rng = np.random.default_rng([seed, e, 17])
    out: list[dict] = []
    attempts = 0
    seen = 0
    while seen < n_poses and attempts < 6 * n_poses:
        attempts += 1
        if not present_hand(w, sample_hand_pose(rng)):
            continue
        r0 = time.perf_counter()
        frame = capture_frame(w)
        render_s = time.perf_counter() - r0
        c0, w0 = time.process_time(), time.perf_counter()
        res = tracker.track(frame)
        cpu_s, wall_s = time.process_time() - c0, time.perf_counter() - w0
        T_true = true_hand_in_camera(w, frame.cameras[0])
        fk_mm, fk_deg = pose_error_mm_deg(res.T_cam_hand_fk, T_true)
        row = {
            "episode": e,
            "pose": attempts,
            "status": res.status,
            "probability": round(res.probability, 4),
            "n_points": res.n_points,
            "n_consistent": res.n_consistent,
            "seeds": res.seeds,
            "iterations": res.iterations,
            "fk_pos_err_mm": round(fk_mm, 3),
            "fk_rot_err_deg": round(fk_deg, 3),
            "pos_err_mm": None,
            "rot_err_deg": None,
            "track_cpu_ms": round(cpu_s * 1e3, 2),
            "track_wall_ms": round(wall_s * 1e3, 2),
            "render_ms": round(render_s * 1e3, 2),
            "distance_m": round(float(np.linalg.norm(T_true[:3, 3])), 3),
        }
        if res.T_cam_hand is not None:
            mm, deg = pose_error_mm_deg(res.T_cam_hand, T_true)
            row["pos_err_mm"], row["rot_err_deg"] = round(mm, 3), round(deg, 3)
        print(json.dumps(row), flush=True)
        out.append(row)
        seen += res.status != "not_visible"
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--poses", type=int, default=10, help="hand poses per episode")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-depth", action="store_true", help="stereo edges alone")
    ap.add_argument("--all-seeds", action="store_true", help="every seed on every frame")
    args = ap.parse_args()
    config = TrackerConfig()
    if args.no_depth:
        config = replace(config, use_depth=False)
    if args.all_seeds:
        config = replace(config, confident_p=2.0)
    cv2.setNumThreads(1)  # one core, and no outcome depending on OpenCV's thread pool
    every = [r for e in range(args.episodes) for r in episode(args.seed, e, args.poses, config)]
    rows = [r for r in every if r["status"] != "not_visible"]  # frames the tracker ran on
    tracked = [r for r in rows if r["status"] == "tracked"]
    pos = np.array([r["pos_err_mm"] for r in tracked]) if tracked else np.array([np.nan])
    rot = np.array([r["rot_err_deg"] for r in tracked]) if tracked else np.array([np.nan])
    fk = np.array([r["fk_pos_err_mm"] for r in rows])
    cpu = np.median([r["track_cpu_ms"] for r in rows])
    summary = {
        "fps": round(1e3 / cpu, 2),
        "pos_err_mm_median": round(float(np.median(pos)), 3),
        "pos_err_mm_p90": round(float(np.percentile(pos, 90)), 3),
        "rot_err_deg_median": round(float(np.median(rot)), 3),
        "fk_pos_err_mm_median": round(float(np.median(fk)), 3),
        "converged_rate": round(len(tracked) / max(len(rows), 1), 3),
        "frames": len(rows),
        "not_visible_frames": len(every) - len(rows),
        "track_cpu_ms_median": round(float(cpu), 2),
        "track_wall_ms_median": round(float(np.median([r["track_wall_ms"] for r in rows])), 2),
        "render_ms_median": round(float(np.median([r["render_ms"] for r in rows])), 2),
        "fk_rot_err_deg_median": round(float(np.median([r["fk_rot_err_deg"] for r in rows])), 3),
        "error_ratio_to_fk": round(float(np.median(pos)) / float(np.median(fk)), 3),
        "seeds_mean": round(float(np.mean([r["seeds"] for r in rows])), 2),
        "config": {"use_depth": config.use_depth, "confident_p": config.confident_p},
    }
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
