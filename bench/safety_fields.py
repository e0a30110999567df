"""Stopping distance vs speed of the forklift's safety layer (EN 1525-style fields).

For each speed the forklift drives straight at a standing person (`person_b` in the
warehouse) with the drive commanded at that speed throughout (a navigator that never slows);
the warning field's slow-down is switched off so the protective field alone stops it. Per
speed: the configured stopping distance v t_r + v²/(2 a) and protective field length, the
distance actually covered from the scan that saw the person to standstill, and the gap left.
Last line: a summary with the worst margin (configured minus measured stopping distance) and
the safety layer's cost (wall time per simulated second with and without it, side by side).

    PYTHONPATH=. MUJOCO_GL=egl python bench/safety_fields.py [--speeds 0.2,0.4,0.6,0.8,1.0]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from robot import World
from robot.safety import SafetyConfig

PERSON_X_M = 1.6 - 0.22  # person_b's near face, on y = -2.8
START = [-2.2, -2.8, 0.0]


def one_speed(speed_m_s: float) -> dict[str, float]:
    cfg = SafetyConfig(warning_speed_m_s=5.0)
    w = World("warehouse", seed=0, realism="ideal", use_gl=False, safety=cfg)
    assert w.safety is not None and w.base_drive is not None
    w.teleport_base(START)
    w.drive_base(speed_m_s, 0.0)
    log: list[tuple[float, str, float, float, float]] = []
    for _ in range(round(12.0 / w.control_period_s)):
        w.step()
        s = w.safety_status()
        assert s is not None
        front = w.true_base_pose()[0] + w.safety.contour_now.x_front_m
        log.append((w.now(), s.state, w.base_drive.state.speed_m_s, PERSON_X_M - front, s.t_s))
        if s.state == "protective_stop" and w.base_drive.state.speed_m_s == 0.0:
            break
    i_stop = next(i for i, e in enumerate(log) if e[1] == "protective_stop")
    t_scan = log[i_stop][4] - cfg.brake_latency_s
    i_scan = next(i for i, e in enumerate(log) if e[0] >= t_scan - 1e-9)
    v0 = log[i_scan][2]
    return {
        "speed_m_s": speed_m_s,
        "speed_at_detection_m_s": round(v0, 4),
        "stopping_distance_m": round(cfg.stopping_distance_m(v0), 4),
        "protective_field_m": round(cfg.protective_length_m(v0), 4),
        "measured_stop_m": round(log[i_scan][3] - log[-1][3], 4),
        "gap_left_m": round(log[-1][3], 4),
        "stop_time_s": round(log[-1][0] - log[i_scan][0], 3),
    }


def cost(seconds: float = 2.0, repeats: int = 3) -> tuple[float, float]:
    """Median wall seconds per simulated second, driving in the open, with and without."""
    out: dict[bool, list[float]] = {True: [], False: []}
    for _ in range(repeats):
        for on in (True, False):
            w = World("warehouse", seed=0, realism="ideal", use_gl=False)
            if not on:
                w.safety = None
            w.teleport_base([-2.2, 2.5, 0.0])
            w.drive_base(0.5, 0.0)
            t0 = time.perf_counter()
            w.run_for(seconds)
            out[on].append((time.perf_counter() - t0) / seconds)
    return statistics.median(out[True]), statistics.median(out[False])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", default="0.2,0.4,0.6,0.8,1.0")
    args = ap.parse_args()
    rows = [one_speed(float(v)) for v in args.speeds.split(",")]
    for r in rows:
        print(json.dumps(r))
    with_s, without_s = cost()
    print(
        json.dumps(
            {
                "speeds": len(rows),
                "worst_margin_m": round(
                    min(r["stopping_distance_m"] - r["measured_stop_m"] for r in rows), 4
                ),
                "min_gap_left_m": min(r["gap_left_m"] for r in rows),
                "wall_per_sim_s_with_safety": round(with_s, 3),
                "wall_per_sim_s_without": round(without_s, 3),
                "safety_cost_ratio": round(with_s / without_s, 3),
            }
        )
    )


if __name__ == "__main__":
    main()
