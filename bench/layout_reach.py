"""Do seeded bench layouts leave every object a grasp the arm can reach? Checked by IK.

For each seed a realistic bench World is reset to that seed (its layout) and
`robot.manipulation.unreachable_objects` checks every object: reachable when one of its
strategy's grasp candidates has both its pre-grasp and grasp tool poses solved by IK (seeded as
the grasp task seeds it). One JSON line per seed with the unreachable objects and their grasp
point's horizontal distance from the shoulder; the last line is the summary.
Run: `python bench/layout_reach.py [--seeds 200] [--first 0]`.
"""

from __future__ import annotations

import argparse
import json
import time

from robot import World
from robot.manipulation import unreachable_objects


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=200)
    ap.add_argument("--first", type=int, default=0)
    args = ap.parse_args()
    w = World(scene="bench", seed=args.first, realism="realistic", use_gl=False)
    by_object = {n: 0 for n in w.objects}
    layouts_ok = 0
    reset_s: list[float] = []
    for seed in range(args.first, args.first + args.seeds):
        t0 = time.perf_counter()
        w.reset(seed=seed)
        reset_s.append(time.perf_counter() - t0)
        bad = unreachable_objects(w)
        for name in bad:
            by_object[name] += 1
        layouts_ok += not bad
        row = [{"object": n, "grasp_dist_m": round(d, 3)} for n, d in bad.items()]
        print(json.dumps({"seed": seed, "unreachable": row}), flush=True)
    reset_s.sort()
    print(
        json.dumps(
            {
                "seeds": args.seeds,
                "layouts_all_reachable": layouts_ok,
                "unreachable_by_object": by_object,
                "reset_median_s": round(reset_s[len(reset_s) // 2], 4),
            }
        )
    )


if __name__ == "__main__":
    main()
