"""Train the shipped drill-speed model (robot/audio/model/drill_speed_v1.json) from a seed.

    python tools/train_drill_sound.py                 # rewrite the shipped model
    python tools/train_drill_sound.py --check         # retrain and confirm it is byte-identical

Labelled simulated trials (robot.audio.trials: per-episode motors and rooms, random drill and
head placement, loads, robot motion) across SNRs 20, 10, 0, -5 dB and physical levels; the
settings live in robot/audio/_training.py so bench/sound.py retrains the same way.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from robot.audio import MODEL_FILE
from robot.audio._training import DEFAULT_C, TRAIN_SEED, TRAIN_TRIALS, train_model_text

SHIPPED = Path(__file__).resolve().parents[1] / "robot" / "audio" / "model" / MODEL_FILE


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--seed", type=int, default=TRAIN_SEED)
    ap.add_argument("--n", type=int, default=TRAIN_TRIALS, help="labelled trials")
    ap.add_argument("--c", type=float, default=DEFAULT_C, help="SVM soft-margin C")
    ap.add_argument("--out", type=Path, default=SHIPPED)
    ap.add_argument("--check", action="store_true", help="compare with --out instead of writing")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    text = train_model_text(args.seed, args.n, args.c)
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
