"""Train the shipped drill-speed model (robot/audio/model/drill_speed_v1.json) from a seed.

    python tools/train_drill_sound.py                 # rewrite the shipped model
    python tools/train_drill_sound.py --check         # retrain and confirm it is byte-identical

Labelled simulated trials (robot.audio.trials: per-episode motors and rooms, random drill and
head placement, loads, robot motion) across SNRs 20, 10, 0, -5 dB and physical levels.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from robot.audio import MODEL_FILE, trials
from robot.audio._training import DEFAULT_C, feature_matrix, fit_model

SHIPPED = Path(__file__).resolve().parents[1] / "robot" / "audio" / "model" / MODEL_FILE
SEED = 16  # issue 16
N_TRIALS = 900
SNRS_DB: tuple[float | None, ...] = (20.0, 10.0, 0.0, -5.0, None)


def train(seed: int = SEED, n: int = N_TRIALS, c: float = DEFAULT_C) -> str:
    """The model file's text for a seed."""
    x, y = feature_matrix(trials(seed, n, SNRS_DB))
    info = {
        "seed": seed,
        "n_trials": n,
        "snrs_db": list(SNRS_DB),
        "C": c,
        "script": "tools/train_drill_sound.py",
    }
    return fit_model(x, y, c, info).to_json()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--n", type=int, default=N_TRIALS, help="labelled trials")
    ap.add_argument("--c", type=float, default=DEFAULT_C, help="SVM soft-margin C")
    ap.add_argument("--out", type=Path, default=SHIPPED)
    ap.add_argument("--check", action="store_true", help="compare with --out instead of writing")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    text = train(args.seed, args.n, args.c)
    print(f"trained in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    if args.check:
        same = args.out.read_text() == text
        print("identical" if same else f"DIFFERS from {args.out}")
        return 0 if same else 1
    args.out.write_text(text)
    print(f"wrote {args.out} ({len(text)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
