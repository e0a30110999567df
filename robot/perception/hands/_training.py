"""Labelled tracking runs for the convergence classifier, and its training.

A run starts from a seed pose perturbed from the FK prediction by up to a few centimetres and
degrees — the default seeds included, so training sees what tracking sees — and is labelled
converged when its final pose is within `CONVERGED_MM` and `CONVERGED_DEG` of the truth.
Final errors are bimodal — runs that found the hand end within a few millimetres, the others
6 mm / 7° and more away — so the label marks the basin (the paper's 5 mm / 3°), not a grade
of precision inside it.
"""

from __future__ import annotations

import numpy as np

from ..._spatial import FloatArray, rotation_about_axis
from ..._world import World
from ._classifier import ConvergenceClassifier, fit_logistic
from ._frame import capture_frame
from ._image import F_MJ_OPT
from ._staging import pose_error_mm_deg, present_hand, sample_hand_pose, true_hand_in_camera
from ._tracker import HandTracker

CONVERGED_MM = 5.0
CONVERGED_DEG = 3.0


def perturbed_seeds(
    T_opt_hand: FloatArray, rng: np.random.Generator, n: int, max_m: float, max_deg: float
) -> list[FloatArray]:
    """n poses around T_opt_hand: uniform translation and rotation magnitudes up to the maxima,
    random directions (rotation about the hand origin)."""
    out = []
    for _ in range(n):
        d = rng.normal(size=3)
        a = rng.normal(size=3)
        T = T_opt_hand.copy()
        T[:3, 3] += rng.uniform(0.0, max_m) * d / np.linalg.norm(d)
        T[:3, :3] = rotation_about_axis(a, np.deg2rad(rng.uniform(0.0, max_deg))) @ T[:3, :3]
        out.append(T)
    return out


def labelled_runs(
    world: World,
    tracker: HandTracker,
    rng: np.random.Generator,
    n_poses: int,
    n_random_seeds: int = 16,
    max_m: float = 0.06,
    max_deg: float = 20.0,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Features, labels (1 = converged) and final (pos mm, rot deg) errors of tracking runs
    from the default seeds plus `n_random_seeds` perturbed ones, at `n_poses` hand poses.

    The perturbations reach 6 cm / 20°: with depth fused, runs from 3.5 cm / 12° nearly all
    converge, and a classifier needs diverged runs to learn what they look like."""
    feats, labels, errs = [], [], []
    done = 0
    while done < n_poses:
        if not present_hand(world, sample_hand_pose(rng)):
            continue
        frame = capture_frame(world)
        prep = tracker.prepare(frame)
        if isinstance(prep, str):
            continue
        done += 1
        T_true_opt = F_MJ_OPT @ true_hand_in_camera(world, frame.cameras[0])
        seeds = tracker.seeds(prep) + perturbed_seeds(
            prep.T_opt_hand_fk, rng, n_random_seeds, max_m, max_deg
        )
        for run in tracker.run_seeds(frame, prep, seeds):
            e_mm, e_deg = pose_error_mm_deg(run.T_opt_hand, T_true_opt)
            feats.append(run.features)
            labels.append(float(e_mm <= CONVERGED_MM and e_deg <= CONVERGED_DEG))
            errs.append((e_mm, e_deg))
    return np.array(feats), np.array(labels), np.array(errs)


def train_classifier(
    X: FloatArray, y: FloatArray, meta: dict | None = None
) -> ConvergenceClassifier:
    """Logistic regression on labelled runs (deterministic)."""
    return fit_logistic(X, y, meta=meta)
