"""Train the hand tracker's convergence classifier from labelled tracking runs.

For each episode: a World (bench scene, realistic preset, GL rendering) seeded from --seed,
hand poses sampled over the workspace, and at each pose tracking runs from the default seeds
plus perturbed ones (up to 6 cm / 20° off the FK prediction), labelled converged when they end
within 5 mm / 3° of the true hand pose (the paper's precision: the
right basin, not a precision grade) in the true camera frame. Logistic regression on the
runs' own statistics; the weights are written as JSON (default: the shipped file). The same
--seed on the same machine rewrites the file bit for bit (rendering, tracking and the Newton
fit are deterministic and single-threaded).

    MUJOCO_GL=egl .venv/bin/python tools/train_hand_tracker.py --seed 0
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2
import numpy as np

from robot import World
from robot.perception.hands import (
    HandTracker,
    classifier_path,
    labelled_runs,
    train_classifier,
)


def episode_seed(seed: int, episode: int, purpose: str = "train") -> int:
    """A world seed in [0, 2**63) derived by hashing (never by truncation)."""
    h = hashlib.sha256(f"hand_tracker:{purpose}:{seed}:{episode}".encode()).digest()
    return int.from_bytes(h[:8], "little") >> 1


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--poses", type=int, default=10, help="hand poses per episode")
    ap.add_argument("--random-seeds", type=int, default=16, help="perturbed seeds per pose")
    ap.add_argument("--out", type=Path, default=classifier_path())
    args = ap.parse_args(argv)
    cv2.setNumThreads(1)
    X_all, y_all = [], []
    for e in range(args.episodes):
        world = World("bench", seed=episode_seed(args.seed, e), realism="realistic", use_gl=True)
        if not world.gl_available:
            print("training needs offscreen GL (MUJOCO_GL=egl)", file=sys.stderr)
            return 2
        rng = np.random.default_rng([args.seed, e])
        X, y, _ = labelled_runs(world, HandTracker(world), rng, args.poses, args.random_seeds)
        X_all.append(X)
        y_all.append(y)
        print(f"episode {e}: {len(y)} runs, {int(y.sum())} converged", file=sys.stderr)
    X, y = np.concatenate(X_all), np.concatenate(y_all)
    meta = {
        "trained_by": "tools/train_hand_tracker.py",
        "seed": args.seed,
        "episodes": args.episodes,
        "poses_per_episode": args.poses,
        "random_seeds_per_pose": args.random_seeds,
        "runs": len(y),
        "converged_runs": int(y.sum()),
        "label": "final pose within 5 mm and 3 deg of the truth (true camera frame)",
    }
    clf = train_classifier(X, y, meta)
    acc = float(np.mean(clf.converged(X) == (y > 0.5)))
    false_accept = float(np.mean(clf.converged(X[y < 0.5])))
    clf = train_classifier(
        X,
        y,
        {**meta, "train_accuracy": round(acc, 4), "train_false_accept": round(false_accept, 4)},
    )
    args.out.write_text(clf.to_json())
    print(
        f"wrote {args.out}: {len(y)} runs, accept p >= {clf.accept_p:.3f}, train accuracy "
        f"{acc:.3f}, diverged runs accepted {false_accept:.3f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
