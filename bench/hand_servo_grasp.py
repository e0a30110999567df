"""Pre-grasp precision with and without servoing the seen hand (prints JSON lines, summary last).

Each trial: a seeded bench World (realistic preset: head-camera calibration error, encoder
offsets, object pose noise) with one small object, the `grasp` task with perception, once with
`servo_hand` off and once on (the same seed, so the same errors). Reports the pre-grasp error
— (true hand − true object) − (planned pre-grasp − localised object) — after the descent
(`pregrasp_err_mm`) and after the servo (`servoed_pregrasp_err_mm`), and the grasp outcome.

    MUJOCO_GL=egl .venv/bin/python bench/hand_servo_grasp.py --object screwdriver --trials 4
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2
import numpy as np

from robot import World
from tasks import execute_in_world


def world_seed(seed: int, trial: int) -> int:
    h = hashlib.sha256(f"bench_hand_servo_grasp:{seed}:{trial}".encode()).digest()
    return int.from_bytes(h[:8], "little") >> 1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--object", default="screwdriver")
    ap.add_argument("--trials", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    rows: list[dict[str, Any]] = []
    for k in range(args.trials):
        for servo in (False, True):
            w = World("bench", seed=world_seed(args.seed, k), realism="realistic",
                      objects=[args.object], use_gl=True)  # fmt: skip
            out = execute_in_world(
                w, "grasp", {"object": args.object, "servo_hand": servo}, max_sim_s=60.0
            )
            r = out.result
            row = {
                "trial": k,
                "servo_hand": servo,
                "success": bool(out.success),
                "failure_reason": out.failure_reason,
                "pregrasp_err_mm": r.get("pregrasp_err_mm"),
                "pregrasp_err_xy_mm": r.get("pregrasp_err_xy_mm"),
                "servoed_pregrasp_err_mm": r.get("servoed_pregrasp_err_mm"),
                "servoed_pregrasp_err_xy_mm": r.get("servoed_pregrasp_err_xy_mm"),
                "servo_correction_mm": r.get("servo_correction_mm"),
            }
            print(json.dumps(row), flush=True)
            rows.append(row)

    # Paired over the trials where the servo ran (same seed: the same errors both ways).
    by = {(r["trial"], r["servo_hand"]): r for r in rows}
    ran = [k for k in range(args.trials) if by[(k, True)]["servoed_pregrasp_err_mm"] is not None]
    before = [by[(k, False)]["pregrasp_err_mm"] for k in ran]
    after = [by[(k, True)]["servoed_pregrasp_err_mm"] for k in ran]

    def med(v: list[Any]) -> float | None:
        return round(float(np.median(np.asarray(v, dtype=float))), 3) if v else None

    summary = {
        "object": args.object,
        "trials": args.trials,
        "servo_ran": len(ran),
        "success_without": sum(bool(by[(k, False)]["success"]) for k in range(args.trials)),
        "success_with": sum(bool(by[(k, True)]["success"]) for k in range(args.trials)),
        "pregrasp_err_mm_median_without": med(before),
        "pregrasp_err_mm_median_with": med(after),
        "pregrasp_err_xy_mm_median_without": med(
            [by[(k, False)]["pregrasp_err_xy_mm"] for k in ran]
        ),
        "pregrasp_err_xy_mm_median_with": med(
            [by[(k, True)]["servoed_pregrasp_err_xy_mm"] for k in ran]
        ),
        "improved": sum(a < b for a, b in zip(after, before, strict=True)),
        "servo_correction_mm_median": med([by[(k, True)]["servo_correction_mm"] for k in ran]),
    }
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
