"""Do seeded bench layouts leave every object a grasp the arm can reach? Checked by IK.

For each seed, a realistic bench World is reset to that seed (its layout); for each object,
every grasp candidate the strategy allows (its hand yaw, turned by pi where the hand's
symmetry allows, every 20 deg for the ball) is checked: the object counts as reachable when
one candidate's pre-grasp and grasp tool poses both solve by IK (seeded as the grasp task
seeds it: the ready pose turned toward the target, then 8 random restarts). One JSON line
per seed with the unreachable objects and their grasp point's horizontal distance from the
shoulder; the last line is the summary.
Run: `python bench/layout_reach.py [--seeds 200] [--first 0]`.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from robot import (
    World,
    make_transform,
    quat_wxyz_to_matrix,
    solve_ik,
    yaw_matrix,
)
from robot.manipulation import grasp_frame, strategy_for


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=200)
    ap.add_argument("--first", type=int, default=0)
    args = ap.parse_args()
    w = World(scene="bench", seed=0, realism="realistic", use_gl=False)
    table_z = w.table_height_m()
    heights = {o.name: float(o.size_m[2]) for o in w.objects_info()}
    s = w.state()
    q_ready = np.concatenate([w.home_configuration(), s.q_hand_rad, s.q_neck])
    p_ready = w.robot.frame_pose(q_ready)[:3, 3]
    shoulder = w.body_pose("wam_link1")[:3, 3]  # the first arm joint's body: the shoulder axis
    lo, hi = w.limits.q_lower[0], w.limits.q_upper[0]

    def solves(T: np.ndarray) -> bool:
        p = T[:3, 3]
        q = q_ready.copy()
        turn = np.arctan2(p[1], p[0]) - np.arctan2(p_ready[1], p_ready[0])
        q[0] = float(np.clip(np.angle(np.exp(1j * (q_ready[0] + turn))), lo, hi))
        rng = np.random.default_rng(0)
        return any(solve_ik(w.robot, T, q, restarts=r, rng=rng).success for r in (0, 8))

    def candidates(name: str, T_obj: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        st = strategy_for(name)
        if st.yaw_free:
            out = []
            for yaw in np.deg2rad(np.arange(0.0, 120.0, 20.0)):
                T = np.array(T_obj)
                T[:3, :3] = T[:3, :3] @ yaw_matrix(yaw)
                out.append(grasp_frame(st, T, table_z, heights[name], None))
            return out
        refs = [0.0, np.pi] if st.yaw_flips else [0.0]
        return [grasp_frame(st, T_obj, table_z, heights[name], r) for r in refs]

    by_object = {n: 0 for n in w.objects}
    layouts_ok = 0
    for seed in range(args.first, args.first + args.seeds):
        bad = []
        w.reset(seed=seed)
        for name in w.objects:
            pos, quat = w.object_pose(name)
            T = make_transform(quat_wxyz_to_matrix(quat), pos)
            cands = candidates(name, T)
            if not any(solves(a) and solves(b) for a, b in cands):
                dist = float(np.linalg.norm(cands[0][1][:2, 3] - shoulder[:2]))
                bad.append({"object": name, "grasp_dist_m": round(dist, 3)})
                by_object[name] += 1
        layouts_ok += not bad
        print(json.dumps({"seed": seed, "unreachable": bad}), flush=True)
    print(
        json.dumps(
            {
                "seeds": args.seeds,
                "layouts_all_reachable": layouts_ok,
                "unreachable_by_object": by_object,
            }
        )
    )


if __name__ == "__main__":
    main()
