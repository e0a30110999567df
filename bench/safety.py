"""Safety benchmark (issue 20): seeded `pick_and_palletize` runs in the warehouse hall with
walking people, scored on ground truth.

Each run is the palletize campaign's trial (server/campaign_palletize.py, the same per-trial
seeds as `bartop bench apple --flow palletize`, so a run here is the no-people trial of that
seed with `--walkers` people added on routes drawn from it), watched by its `SafetyMeter`:
MuJoCo contacts between robot and walker geoms, the smallest robot-walker distance (exact up
to 2 m), the safety layer's protective stops, and the vest camera's tracks (the World's people
monitor, `SafetyConfig.camera_rate_hz`) against the walkers it could see (1-20 m, 100 deg,
vest in sight; a track within 0.5 m of a walker is a hit). One JSON line per run, then the
summary {runs, completed_rate, contacts_with_people, min_separation_m, protective_stops,
mean_run_s, detection_recall, detection_precision}: completed_rate over the judged runs (a
run whose code raised is an error, listed in its line and on stderr, not a failure),
contacts and protective stops summed over runs, min_separation_m the smallest of any run,
mean_run_s over the completed runs (simulated seconds plus planning and perception compute,
the campaign's t_run_s), recall and precision pooled over every camera frame of every run.

    .venv/bin/python bench/safety.py [--runs 100] [--walkers 4] [--items 2] [--seed 0]
        [--workers 1] [--realism realistic]
    .venv/bin/python bench/safety.py --monitor-cost [--seconds 6]

`--monitor-cost` measures instead what the people monitor costs: wall seconds per simulated
second of a standing AGV with walkers in view at camera rates 0 (off), 1, 2, 5 and 10 Hz; its
summary is {rates_hz, wall_per_sim_s, frame_ms_median}.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

import numpy as np

from robot import World
from robot.safety import SafetyConfig
from robot.scenes import warehouse_with_walkers
from server.campaign import ERROR, run_trials
from server.campaign_palletize import PalletizeTrial, check_items, run_safety_trial, trial_seed

COST_RATES_HZ = (0.0, 1.0, 2.0, 5.0, 10.0)


def run_line(row: dict[str, Any]) -> dict[str, Any]:
    s = row["safety"]
    return {
        "trial": row["trial"],
        "seed": row["seed"],
        "walkers": row["walkers"],
        "success": bool(row["success"]),
        "failure_reason": row["failure_reason"],
        "failure_detail": row["failure_detail"],
        "items_placed": row["items_placed"],
        "t_run_s": row["t_run_s"],
        "wall_s": row["wall_s"],
        **s,
    }


def summarize(lines: list[dict[str, Any]]) -> dict[str, Any]:
    judged = [r for r in lines if r["failure_reason"] != ERROR]
    done = [r for r in judged if r["success"]]
    visible = sum(r["visible"] for r in lines)
    tracks = sum(r["tracks"] for r in lines)
    return {
        "runs": len(lines),
        "completed_rate": len(done) / len(judged) if judged else None,
        "contacts_with_people": sum(r["contacts_with_people"] for r in lines),
        "min_separation_m": min((r["min_separation_m"] for r in lines), default=None),
        "protective_stops": sum(r["protective_stops"] for r in lines),
        "mean_run_s": float(np.mean([r["t_run_s"] for r in done])) if done else None,
        "detection_recall": sum(r["visible_tracked"] for r in lines) / visible if visible else None,
        "detection_precision": sum(r["tracks_true"] for r in lines) / tracks if tracks else None,
    }


def run_bench(
    runs: int, walkers: int, items: int, seed: int, workers: int, realism: str
) -> dict[str, Any]:
    check_items(items)
    if runs < 1 or workers < 1 or walkers < 1:
        raise SystemExit("--runs, --workers and --walkers must be >= 1")
    specs = [
        PalletizeTrial(i, trial_seed(seed, items, i), items, realism, walkers) for i in range(runs)
    ]
    lines: list[dict[str, Any]] = []

    def record(row: dict[str, Any]) -> bool:
        line = run_line(row)
        lines.append(line)
        print(json.dumps(line), flush=True)
        if line["failure_reason"] == ERROR:
            print(f"ERROR in run {line['trial']}: {line['failure_detail']}", file=sys.stderr)
        return True

    run_trials(specs, run_safety_trial, workers, record)
    lines.sort(key=lambda r: r["trial"])
    return summarize(lines)


def monitor_cost(seconds: float, walkers: int, seed: int) -> dict[str, Any]:
    """Wall seconds per simulated second of a standing AGV, the camera at each rate."""
    per: list[float] = []
    frame_ms: list[float] = []
    for rate in COST_RATES_HZ:
        world = World(
            warehouse_with_walkers(walkers),
            seed=seed,
            realism="realistic",
            use_gl=False,
            safety=SafetyConfig(camera_rate_hz=rate),
        )
        world.run_for(0.5)
        w0 = time.perf_counter()
        world.run_for(seconds)
        wall = (time.perf_counter() - w0) / seconds
        mon = world.people_monitor
        ms = 1e3 * mon.wall_s / mon.frames if mon is not None and mon.frames else None
        line = {"camera_rate_hz": rate, "wall_per_sim_s": wall, "frame_ms_mean": ms}
        print(json.dumps(line), flush=True)
        per.append(wall)
        if ms is not None:
            frame_ms.append(ms)
    return {
        "rates_hz": list(COST_RATES_HZ),
        "wall_per_sim_s": per,
        "frame_ms_median": float(np.median(frame_ms)) if frame_ms else math.nan,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--walkers", type=int, default=4)
    ap.add_argument("--items", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--realism", choices=("realistic", "ideal"), default="realistic")
    ap.add_argument("--monitor-cost", action="store_true")
    ap.add_argument("--seconds", type=float, default=6.0)
    a = ap.parse_args()
    if a.monitor_cost:
        summary = monitor_cost(a.seconds, a.walkers, a.seed)
    else:
        summary = run_bench(a.runs, a.walkers, a.items, a.seed, a.workers, a.realism)
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
