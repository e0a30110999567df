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

    def med(key: str, servo: bool) -> float | None:
        v = [r[key] for r in rows if r["servo_hand"] == servo and r[key] is not None]
        return round(float(np.median(v)), 3) if v else None

    summary = {
        "object": args.object,
        "trials": args.trials,
        "success_without": sum(r["success"] for r in rows if not r["servo_hand"]),
        "success_with": sum(r["success"] for r in rows if r["servo_hand"]),
        "pregrasp_err_mm_median_without": med("pregrasp_err_mm", False),
        "pregrasp_err_mm_median_with": med("servoed_pregrasp_err_mm", True),
        "pregrasp_err_xy_mm_median_without": med("pregrasp_err_xy_mm", False),
        "pregrasp_err_xy_mm_median_with": med("servoed_pregrasp_err_xy_mm", True),
        "servo_correction_mm_median": med("servo_correction_mm", True),
    }
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
