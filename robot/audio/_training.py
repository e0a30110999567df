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
from ._trials import Trial

DEFAULT_C = 10.0


def feature_matrix(batch: Sequence[Trial]) -> tuple[FloatArray, np.ndarray]:
    """(n, d) features and (n,) class indices of a batch of trials."""
    x = np.stack([features(t.samples) for t in batch])
    y = np.array([CLASSES.index(t.band) for t in batch])
    return x, y


def fit_model(
    x: FloatArray, y: np.ndarray, c: float = DEFAULT_C, training: dict[str, Any] | None = None
) -> DrillSpeedModel:
    """Standardise, then one RBF SVC per class pair (gamma 1 / d: sklearn's 'scale' rule on
    unit-variance features)."""
    from sklearn.svm import SVC  # training only: the runtime evaluates the SVMs in numpy

    mean = x.mean(axis=0)
    scale = x.std(axis=0)
    scale[scale < 1e-9] = 1.0
    xs = (x - mean) / scale
    gamma = 1.0 / xs.shape[1]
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
