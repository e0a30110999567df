"""Human detection benchmark: seeded runs of walkers in the warehouse hall seen by the AGV's
safety camera (realistic preset), scored against ground truth per frame.

Each run: a fresh World with `--walkers` people on routes drawn from the run's seed, the AGV
standing at the hall's east end looking down one of its lanes, `--seconds` of simulated time
with the detector at 10 Hz. A walker is "visible" when inside the coverage (1-20 m, 100 deg)
with its vest in sight (`visible_walkers`). Recall: visible walkers with a detection within
`MATCH_M`; precision: detections within `MATCH_M` of some walker; the same for confirmed
tracks (and their velocity error against the walker's). One JSON line per run, then the
summary {runs, frames, detection_recall, detection_precision, track_recall, track_precision,
track_vel_err_m_s_median, detection_ms_median}.

    .venv/bin/python bench/people_detection.py [--runs 10] [--walkers 6] [--seconds 20] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from typing import Any

import numpy as np

from robot import World
from robot.fixtures import Walkers
from robot.perception.people import SAFETY_CAMERA, PeopleDetector, visible_walkers
from robot.scenes import warehouse_with_walkers

MATCH_M = 0.5
# Where the AGV stands: the east end of the hall looking west down the north and south lanes.
POSES = ((2.5, 2.4, math.pi), (2.5, -2.4, math.pi))


def one_run(seed: int, n_walkers: int, seconds: float) -> dict[str, Any]:
    world = World(warehouse_with_walkers(n_walkers), seed=seed, realism="realistic", use_gl=False)
    world.teleport_base(list(POSES[seed % len(POSES)]))
    walkers = world.fixtures["walkers"]
    assert isinstance(walkers, Walkers)
    det = PeopleDetector(world)
    n_vis = n_vis_hit = n_det = n_det_ok = n_trk = n_trk_ok = n_vis_trk = 0
    vel_err: list[float] = []
    ms: list[float] = []
    frames = int(seconds * 10)
    for _ in range(frames):
        world.run_for(0.1)
        truth = walkers.truth()
        obs = det.observe()
        ms.append(obs.detection_ms)
        pos = {t.name: np.array(t.pos_xy_m) for t in truth}
        vis = visible_walkers(world, SAFETY_CAMERA, truth)
        n_vis += len(vis)
        for name in vis:
            if any(np.hypot(*(d.pos_xy_m - pos[name])) < MATCH_M for d in obs.detections):
                n_vis_hit += 1
            if any(np.hypot(*(t.pos_xy_m - pos[name])) < MATCH_M for t in obs.tracks):
                n_vis_trk += 1
        for d in obs.detections:
            n_det += 1
            n_det_ok += any(np.hypot(*(d.pos_xy_m - p)) < MATCH_M for p in pos.values())
        for tr in obs.tracks:
            n_trk += 1
            near = [t for t in truth if np.hypot(*(tr.pos_xy_m - pos[t.name])) < MATCH_M]
            if near:
                n_trk_ok += 1
                vel_err.append(float(np.hypot(*(tr.vel_xy_m_s - np.array(near[0].vel_xy_m_s)))))
    return {
        "seed": seed,
        "frames": frames,
        "visible": n_vis,
        "detected": n_vis_hit,
        "tracked": n_vis_trk,
        "detections": n_det,
        "detections_true": n_det_ok,
        "tracks": n_trk,
        "tracks_true": n_trk_ok,
        "vel_err_m_s_median": float(np.median(vel_err)) if vel_err else None,
        "vel_err": vel_err,
        "detection_ms_median": float(np.median(ms)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--walkers", type=int, default=6)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rows = []
    for k in range(args.runs):
        t0 = time.perf_counter()
        row = one_run(args.seed + k, args.walkers, args.seconds)
        row["wall_s"] = time.perf_counter() - t0
        rows.append(row)
        print(json.dumps({key: v for key, v in row.items() if key != "vel_err"}), flush=True)

    def ratio(a: str, b: str) -> float | None:
        den = sum(r[b] for r in rows)
        return None if den == 0 else sum(r[a] for r in rows) / den

    vel = [e for r in rows for e in r["vel_err"]]
    print(
        json.dumps(
            {
                "runs": len(rows),
                "frames": sum(r["frames"] for r in rows),
                "detection_recall": ratio("detected", "visible"),
                "detection_precision": ratio("detections_true", "detections"),
                "track_recall": ratio("tracked", "visible"),
                "track_precision": ratio("tracks_true", "tracks"),
                "track_vel_err_m_s_median": float(np.median(vel)) if vel else None,
                "detection_ms_median": float(np.median([r["detection_ms_median"] for r in rows])),
            }
        )
    )


if __name__ == "__main__":
    main()
