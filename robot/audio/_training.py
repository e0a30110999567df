"""Offline training of the drill-speed model: scikit-learn's SVC per class pair, on features of
labelled simulated trials. Deterministic: libsvm has no randomness without probability
estimates, and the trials come from hashed seeds, so a seed reproduces the model bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ._bands import CLASSES
from ._classifier import BinarySVM, DrillSpeedModel
from ._features import FEATURE_NAMES, FloatArray, features
from ._trials import Trial, trials

TRAIN_SEED = 16  # issue 16
TRAIN_TRIALS = 600
TRAIN_SNRS_DB: tuple[float | None, ...] = (20.0, 10.0, 0.0, -5.0, None)  # None: physical levels
DEFAULT_C = 10.0
DEFAULT_GAMMA = 0.025  # RBF width on scaled features (≈ 0.5 / d)
# Scaled-unit stretch per feature: the speed class *is* a range of motor fundamentals, so the
# harmonic peak gets 10× the resolution of the spectral-shape features, which mostly carry
# the episode's motor and room (measured on held-out trials: 0 dB accuracy 0.98 → 1.0).
FEATURE_WEIGHTS: dict[str, float] = {"f0_log2_hz": 10.0}


def feature_matrix(batch: Sequence[Trial]) -> tuple[FloatArray, np.ndarray]:
    """(n, d) features and (n,) class indices of a batch of trials."""
    x = np.stack([features(t.samples) for t in batch])
    y = np.array([CLASSES.index(t.band) for t in batch])
    return x, y


def fit_model(
    x: FloatArray,
    y: np.ndarray,
    c: float = DEFAULT_C,
    gamma: float = DEFAULT_GAMMA,
    training: dict[str, Any] | None = None,
) -> DrillSpeedModel:
    """Standardise (then stretch by FEATURE_WEIGHTS, folded into the stored scale), then one
    RBF SVC per class pair."""
    from sklearn.svm import SVC  # training only: the runtime evaluates the SVMs in numpy

    mean = x.mean(axis=0)
    scale = x.std(axis=0)
    scale[scale < 1e-9] = 1.0
    for name, w in FEATURE_WEIGHTS.items():
        scale[FEATURE_NAMES.index(name)] /= w
    xs = (x - mean) / scale
    svms = {}
    for i in range(len(CLASSES)):
        for j in range(i + 1, len(CLASSES)):
            sel = (y == i) | (y == j)
            svc = SVC(C=c, kernel="rbf", gamma=gamma, tol=1e-4)
            svc.fit(xs[sel], (y[sel] == i).astype(int))  # classes_ [0, 1]: f > 0 ↔ class i
            svms[(i, j)] = BinarySVM(
                i,
                j,
                svc.support_vectors_.copy(),
                svc.dual_coef_[0].copy(),
                float(svc.intercept_[0]),
                gamma,
            )
    return DrillSpeedModel(CLASSES, FEATURE_NAMES, mean, scale, svms, dict(training or {}))


def train_model_text(seed: int = TRAIN_SEED, n: int = TRAIN_TRIALS, c: float = DEFAULT_C) -> str:
    """The model file's text for a seed (what tools/train_drill_sound.py writes)."""
    x, y = feature_matrix(trials(seed, n, TRAIN_SNRS_DB))
    info = {
        "seed": seed,
        "n_trials": n,
        "snrs_db": list(TRAIN_SNRS_DB),
        "C": c,
        "gamma": DEFAULT_GAMMA,
        "feature_weights": FEATURE_WEIGHTS,
        "script": "tools/train_drill_sound.py",
    }
    return fit_model(x, y, c, DEFAULT_GAMMA, info).to_json()
