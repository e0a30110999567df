"""Perception accuracy and speed over seeded realistic scenes (prints JSON lines, summary last).

Each scene: a seeded World (realistic preset, no GL) with a seeded subset of 3 objects, a
two-pan survey, detection, then per candidate: re-centre the neck, re-sample, verify,
localise against all nine models. cycle_ms is the CPU time
(time.process_time: every thread of the process, so never less than one core's share) of
detect + verify + localise per scene of K objects (K = --objects, printed as
objects_per_scene); neck motion and rendering are simulated/sensor time and not counted.
cycle_wall_ms is the same span in wall-clock time (inflated when the CPUs are shared).

    .venv/bin/python bench/perception.py --scenes 100
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from robot import BENCH_OBJECTS, World, look_at, make_transform, quat_wxyz_to_matrix
from robot.perception import (
    detect,
    localize,
    object_models,
    observe,
    pose_errors,
    table_model,
    verify,
)


def aim(w: World, p: np.ndarray) -> None:
    s = w.state()
    q = s.q_rad
    w.set_neck(look_at(w.robot, q, np.asarray(p, dtype=float)).q_neck)
    w.run_for(0.8)


def scene(seed: int, n_objects: int) -> dict:
    rng = np.random.default_rng(seed)
    names = list(rng.choice(BENCH_OBJECTS, n_objects, replace=False))
    w = World(seed=seed, realism="realistic", use_gl=False, objects=names)
    w.run_for(0.3)
    table, models, sigma = table_model(w), object_models(), w.realism.depth_noise_sigma_m
    views = []
    for y in (-0.25, 0.25):
        aim(w, np.array([0.6, y, table.height_m]))
        views.append(observe(w))
    t = {"detect": 0.0, "verify": 0.0, "localize": 0.0}
    wall = 0.0
    w0, t0 = time.perf_counter(), time.process_time()
    det = detect(views, table, models, sigma, seed=seed)
    t["detect"] = (time.process_time() - t0) * 1e3
    wall += time.perf_counter() - w0
    locs = []
    for i, c in enumerate(det.candidates):
        aim(w, c.centroid_world_m)
        obs = observe(w)
        w0, t0 = time.perf_counter(), time.process_time()
        vc, seg = verify(c, obs, table, models, sigma, seed=seed + i, camera_fix=det.camera_fix)
        t["verify"] += (time.process_time() - t0) * 1e3
        wall += time.perf_counter() - w0
        if vc is None:
            continue
        w0, t0 = time.perf_counter(), time.process_time()
        loc = localize(vc, seg.camera_centre_world_m, table, models, view=seg)
        t["localize"] += (time.process_time() - t0) * 1e3
        wall += time.perf_counter() - w0
        if loc is not None:
            locs.append(loc)
    objs = []
    for n in names:
        p, q = w.object_pose(n)
        T = make_transform(quat_wxyz_to_matrix(q), p)
        detected = any(
            np.min(np.linalg.norm(c.points_world_m[:, :2] - p[:2], axis=1)) < 0.03
            for c in det.candidates
        )
        mine = [loc for loc in locs if np.linalg.norm(loc.T_world_object[:2, 3] - p[:2]) < 0.05]
        best = max(mine, key=lambda loc: loc.score) if mine else None
        entry = {"name": n, "detected": bool(detected), "identified": bool(best and best.name == n)}
        if best is not None and best.name != n:
            entry.update(as_name=best.name, as_score=best.score)
        if best is not None and best.name == n:
            pe, re = pose_errors(n, best.T_world_object, T)
            entry.update(pos_err_mm=pe * 1e3, rot_err_deg=float(np.rad2deg(re)), score=best.score)
        objs.append(entry)
    cycle = sum(t.values())
    return {
        "seed": seed,
        "objects": objs,
        "timings_ms": t,
        "cycle_ms": cycle,
        "cycle_wall_ms": wall * 1e3,
        "detect_steps_ms": det.timings_ms,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", type=int, default=100)
    ap.add_argument("--objects", type=int, default=3)
    a = ap.parse_args()
    object_models()
    rows = []
    for s in range(a.scenes):
        r = scene(s, a.objects)
        rows.append(r)
        print(json.dumps(r))
    objs = [o for r in rows for o in r["objects"]]
    pe = np.array([o["pos_err_mm"] for o in objs if "pos_err_mm" in o])
    re = np.array([o["rot_err_deg"] for o in objs if "rot_err_deg" in o])
    med = lambda k: float(np.median([r["timings_ms"][k] for r in rows]))  # noqa: E731
    summary = {
        "summary": True,
        "scenes": len(rows),
        "objects_per_scene": a.objects,
        "preset": "realistic",
        "detection_rate": float(np.mean([o["detected"] for o in objs])),
        "identification_rate": float(np.mean([o["identified"] for o in objs])),
        "pos_err_mm_median": float(np.median(pe)) if len(pe) else None,
        "pos_err_mm_p90": float(np.percentile(pe, 90)) if len(pe) else None,
        "rot_err_deg_median": float(np.median(re)) if len(re) else None,
        "rot_err_deg_p90": float(np.percentile(re, 90)) if len(re) else None,
        "cycle_ms_median": float(np.median([r["cycle_ms"] for r in rows])),
        "cycle_wall_ms_median": float(np.median([r["cycle_wall_ms"] for r in rows])),
        "cycle_ms_per_object_median": float(np.median([r["cycle_ms"] / a.objects for r in rows])),
        "step_ms_median": {k: med(k) for k in ("detect", "verify", "localize")},
        "detect_step_ms_median": {
            k: float(np.median([r["detect_steps_ms"][k] for r in rows]))
            for k in ("calibrate", "segment", "cluster", "filter")
        },
    }
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
