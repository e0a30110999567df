"""Drill-speed hearing: accuracy by SNR on held-out simulated trials, DAG vs OvO, speed, training.

Held-out trials (robot.audio.trials from a master seed the shipped model never saw: other
motors, rooms, placements, loads, robot motion) at 20, 10, 0 and −5 dB SNR, classified by the
shipped model's decision DAG. ddag_vs_ovo is the fraction of those windows where the DAG and
one-vs-one voting give the same class. ms_per_window is the median CPU time
(time.process_time) of features + DAG for one N_FFT-sample (0.46 s) int16 stereo window;
ms_per_window_min the fastest window (closest to an uncontended core on a shared machine),
ms_per_window_wall the median in wall-clock time. train_s is the wall time of retraining the
shipped model from its seed (trial synthesis + features + SVMs); reproducible says the
retrained file is byte-identical to the shipped one. One JSON line per SNR, the summary last.

    .venv/bin/python bench/sound.py                 # 150 windows per SNR, with retraining
    .venv/bin/python bench/sound.py --per-snr 30 --no-train
"""

from __future__ import annotations

import argparse
import json
import time
from importlib import resources

import numpy as np

from robot.audio import MODEL_FILE, default_model, features, trials
from robot.audio._training import train_model_text

SNRS_DB = (20.0, 10.0, 0.0, -5.0)
HELD_OUT_MASTER = 7_000_016


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--per-snr", type=int, default=150, help="held-out windows per SNR")
    ap.add_argument("--no-train", action="store_true", help="skip the retraining timing")
    a = ap.parse_args()
    model = default_model()
    accuracy: dict[str, float] = {}
    agree_all: list[bool] = []
    cpu_ms: list[float] = []
    wall_ms: list[float] = []
    for k, snr in enumerate(SNRS_DB):
        batch = trials(HELD_OUT_MASTER + k, a.per_snr, (snr,))
        hits, agree = [], []
        for t in batch:
            c0, w0 = time.process_time(), time.perf_counter()
            dag = model.ddag(features(t.samples))
            cpu_ms.append((time.process_time() - c0) * 1e3)
            wall_ms.append((time.perf_counter() - w0) * 1e3)
            ovo = model.ovo(features(t.samples))
            hits.append(model.classes[dag.label] == t.band)
            agree.append(dag.label == ovo.label)
        accuracy[str(int(snr))] = float(np.mean(hits))
        agree_all += agree
        print(
            json.dumps(
                {
                    "snr_db": snr,
                    "n": len(batch),
                    "accuracy": accuracy[str(int(snr))],
                    "ddag_ovo_agree": float(np.mean(agree)),
                }
            )
        )
    train_s = None
    reproducible = None
    if not a.no_train:
        t0 = time.perf_counter()
        text = train_model_text()
        train_s = round(time.perf_counter() - t0, 1)
        shipped = resources.files("robot.audio").joinpath("model", MODEL_FILE).read_text()
        reproducible = text == shipped
    summary = {
        "accuracy_by_snr_db": accuracy,
        "ddag_vs_ovo": float(np.mean(agree_all)),
        "ms_per_window": round(float(np.median(cpu_ms)), 3),
        "ms_per_window_min": round(float(np.min(cpu_ms)), 3),
        "ms_per_window_wall": round(float(np.median(wall_ms)), 3),
        "train_s": train_s,
        "reproducible": reproducible,
        "windows_per_snr": a.per_snr,
    }
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
