"""The convergence classifier: a linear model on a tracking run's own statistics.

The paper picks the best of several seeds "according to a linear regression classifier that
was trained on labeled convergences". Ours is logistic regression (a linear score through a
sigmoid) on standardised features; the weights ship as a small versioned JSON file that
tools/train_hand_tracker.py rewrites bit for bit from its seed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._spatial import FloatArray
from ._errors import HandTrackingError

CLASSIFIER_FILE = "hand_convergence_v2.json"
FORMAT_VERSION = 2  # 2: the depth features

# What a seed's run reports about itself at its last iteration (see _tracker.SeedRun).
FEATURES: tuple[str, ...] = (
    "consistent_frac",  # control points whose left and right edges agreed
    "inlier_frac",  # measurements with a non-zero Tukey weight
    "residual_px",  # weighted RMS normal offset left after the last step
    "scale_px",  # the robust (MAD) residual scale
    "strength",  # mean |gradient| of the edges used [grey levels / px]
    "step_mm",  # size of the last translation step
    "moved_mm",  # distance travelled from the FK prediction
    "turned_deg",  # rotation from the FK prediction
    "pos_std_mm",  # largest translation standard deviation of the last step's fit
    # The depth camera's hand points (NaN without depth: an unmeasured feature is read as
    # the training mean, so it says nothing either way).
    "depth_inlier_frac",  # depth points with a non-zero Tukey weight
    "depth_scale_mm",  # their robust residual scale
)


@dataclass(frozen=True)
class ConvergenceClassifier:
    """p(converged | features) = σ(w · (x − mean) / std + b).

    `accept_p` is the operating point: a run counts as converged when p ≥ accept_p. Training
    sets it so that at most 1 % of the diverged training runs pass (never below 0.5): a wrong
    pose reported as tracked costs more than a frame reported as not converged."""

    weights: FloatArray
    bias: float
    mean: FloatArray
    std: FloatArray
    features: tuple[str, ...] = FEATURES
    meta: dict[str, Any] = field(default_factory=dict)
    accept_p: float = 0.5

    def converged(self, x: FloatArray) -> NDArray[np.bool_]:
        return np.asarray(self.probability(x) >= self.accept_p)

    def logit(self, x: FloatArray) -> FloatArray:
        z = (np.atleast_2d(np.asarray(x, dtype=float)) - self.mean) / self.std
        z = np.where(np.isfinite(z), z, 0.0)
        return np.asarray(z @ self.weights + self.bias)

    def probability(self, x: FloatArray) -> FloatArray:
        return np.asarray(1.0 / (1.0 + np.exp(-np.clip(self.logit(x), -50, 50))))

    def to_json(self) -> str:
        doc = {
            "format_version": FORMAT_VERSION,
            "model": "logistic_regression",
            "features": list(self.features),
            "mean": self.mean.tolist(),
            "std": self.std.tolist(),
            "weights": self.weights.tolist(),
            "bias": self.bias,
            "accept_probability": self.accept_p,
            "meta": self.meta,
        }
        return json.dumps(doc, indent=1, sort_keys=True) + "\n"


def fit_logistic(
    X: FloatArray,
    y: FloatArray,
    l2: float = 1e-2,
    iterations: int = 50,
    meta: dict | None = None,
    max_false_accept: float = 0.01,
) -> ConvergenceClassifier:
    """L2-regularised logistic regression by Newton's method (deterministic, no random state),
    with its acceptance threshold set from the training runs (see ConvergenceClassifier)."""
    X = np.asarray(X, dtype=float)
    y = np.asarray(y, dtype=float)
    if X.ndim != 2 or X.shape[1] != len(FEATURES) or len(y) != len(X):
        raise HandTrackingError(
            "bad_input",
            f"expected N×{len(FEATURES)} features and N labels, got {X.shape}, {y.shape}",
        )
    if y.min() == y.max():
        raise HandTrackingError("bad_input", "training needs both converged and diverged runs")
    seen = np.isfinite(X).any(axis=0)
    mean = (
        np.where(seen, np.nanmean(np.where(np.isfinite(X), X, np.nan), axis=0), 0.0)
        if len(X)
        else np.zeros(X.shape[1])
    )
    std = np.where(seen, np.nanstd(np.where(np.isfinite(X), X, np.nan), axis=0), 1.0)
    std = np.where(std > 1e-12, std, 1.0)
    Zf = (X - mean) / std
    Z = np.hstack([np.where(np.isfinite(Zf), Zf, 0.0), np.ones((len(X), 1))])
    theta = np.zeros(Z.shape[1])
    reg = np.full(Z.shape[1], l2 * len(X))
    reg[-1] = 0.0  # the bias is not shrunk
    for _ in range(iterations):
        p = 1.0 / (1.0 + np.exp(-np.clip(Z @ theta, -50, 50)))
        g = Z.T @ (p - y) + reg * theta
        H = (Z * (p * (1 - p))[:, None]).T @ Z + np.diag(reg) + 1e-9 * np.eye(len(theta))
        step = np.linalg.solve(H, g)
        theta -= step
        if np.max(np.abs(step)) < 1e-12:
            break
    clf = ConvergenceClassifier(theta[:-1], float(theta[-1]), mean, std, FEATURES, meta or {})
    p_diverged = clf.probability(X[y < 0.5])
    accept = float(np.quantile(p_diverged, 1.0 - max_false_accept, method="higher"))
    return replace(clf, accept_p=max(0.5, accept))


def classifier_from_json(text: str) -> ConvergenceClassifier:
    doc = json.loads(text)
    if doc.get("format_version") != FORMAT_VERSION or tuple(doc.get("features", ())) != FEATURES:
        raise HandTrackingError(
            "bad_input",
            f"classifier file has format {doc.get('format_version')} and features "
            f"{doc.get('features')}; expected format {FORMAT_VERSION} with {list(FEATURES)}",
        )
    return ConvergenceClassifier(
        np.array(doc["weights"], dtype=float),
        float(doc["bias"]),
        np.array(doc["mean"], dtype=float),
        np.array(doc["std"], dtype=float),
        FEATURES,
        dict(doc.get("meta", {})),
        float(doc.get("accept_probability", 0.5)),
    )


def classifier_path() -> Path:
    return Path(str(resources.files("robot.perception.hands") / CLASSIFIER_FILE))


def load_classifier(path: Path | None = None) -> ConvergenceClassifier:
    """The shipped classifier (or one at `path`)."""
    p = classifier_path() if path is None else Path(path)
    if not p.is_file():
        raise HandTrackingError(
            "bad_input", f"no hand-tracking classifier at {p}: run tools/train_hand_tracker.py"
        )
    return classifier_from_json(p.read_text())
