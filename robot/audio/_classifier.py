"""Drill-speed classifier: binary RBF SVMs per class pair, combined by a decision DAG (or OvO).

The model is data: a standardising scaler and, per class pair (i, j), an RBF SVM's support
vectors, dual coefficients, intercept and gamma (trained offline by
tools/train_drill_sound.py with scikit-learn; evaluated here with numpy alone). The SVM for
(i, j) has decision f(x) = Σ_s α_s exp(−γ‖x − sv_s‖²) + b, positive for class i.

Decision DAG (Platt, Cristianini & Shawe-Taylor 2000; the paper's reference [14] uses it):
keep the candidate list [c_0 … c_{K−1}]; test its first against its last and drop the loser;
after K − 1 SVMs one class is left. Three classes → exactly two SVMs. Whenever one class beats
both others (no 1-1-1 cycle) the DAG and one-vs-one voting agree. The DAG's margin is the
smallest |f| on its path: the least certain decision that routed it.

Model file (``model/drill_speed_v1.json``): JSON with ``format`` = "bartop-drill-speed",
``version`` = MODEL_VERSION, ``classes``, ``feature_names``, ``n_fft``, ``sample_rate_hz``,
``scaler`` {mean, scale}, ``svms`` [{pos, neg, gamma, intercept, dual_coef, support_vectors}]
and ``training`` (how it was made). Floats are written with repr, so they load exactly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ._bands import CLASSES
from ._errors import AudioError
from ._features import FEATURE_NAMES, N_FFT, SAMPLE_RATE_HZ, FloatArray, features

MODEL_FORMAT = "bartop-drill-speed"
MODEL_VERSION = 1
MODEL_FILE = f"drill_speed_v{MODEL_VERSION}.json"


@dataclass(frozen=True)
class BinarySVM:
    """One RBF SVM separating class `pos` (f > 0) from class `neg` (indices into classes)."""

    pos: int
    neg: int
    support_vectors: FloatArray  # (n_sv, d), in scaled feature units
    dual_coef: FloatArray  # (n_sv,)
    intercept: float
    gamma: float

    def decision(self, x_scaled: FloatArray) -> float:
        d = self.support_vectors - x_scaled
        k = np.exp(-self.gamma * np.einsum("ij,ij->i", d, d))
        return float(self.dual_coef @ k + self.intercept)


class DagDecision(NamedTuple):
    label: int
    margin: float
    path: tuple[tuple[int, int, float], ...]  # (pos, neg, decision) of each SVM visited


class OvoDecision(NamedTuple):
    label: int
    votes: tuple[int, ...]
    decisions: dict[tuple[int, int], float]
    cyclic: bool  # every class won one duel: the vote was broken by summed decisions


@dataclass(frozen=True)
class DrillSpeedModel:
    """Scaler + pairwise SVMs over FEATURE_NAMES; classify with `ddag` or `ovo`."""

    classes: tuple[str, ...]
    feature_names: tuple[str, ...]
    mean: FloatArray
    scale: FloatArray
    svms: dict[tuple[int, int], BinarySVM]  # key (i, j) with i < j
    training: dict[str, Any] = field(default_factory=dict)

    def scaled(self, x: FloatArray) -> FloatArray:
        x = np.asarray(x, dtype=float)
        if x.shape != (len(self.feature_names),) or not np.all(np.isfinite(x)):
            raise AudioError(
                "bad_input",
                f"feature vector must be {len(self.feature_names)} finite values, got {x.shape}",
            )
        return (x - self.mean) / self.scale

    def decision(self, i: int, j: int, x_scaled: FloatArray) -> float:
        """Signed decision for the pair: positive favours class i."""
        if i < j:
            return self.svms[(i, j)].decision(x_scaled)
        return -self.svms[(j, i)].decision(x_scaled)

    def ddag(self, x: FloatArray) -> DagDecision:
        xs = self.scaled(x)
        remaining = list(range(len(self.classes)))
        path = []
        while len(remaining) > 1:
            i, j = remaining[0], remaining[-1]
            d = self.decision(i, j, xs)
            path.append((i, j, d))
            remaining.pop(-1 if d > 0 else 0)
        return DagDecision(remaining[0], min(abs(d) for _i, _j, d in path), tuple(path))

    def ovo(self, x: FloatArray) -> OvoDecision:
        xs = self.scaled(x)
        k = len(self.classes)
        votes = [0] * k
        score = [0.0] * k
        decisions = {}
        for (i, j), _svm in sorted(self.svms.items()):
            d = self.decision(i, j, xs)
            decisions[(i, j)] = d
            votes[i if d > 0 else j] += 1
            score[i] += d
            score[j] -= d
        top = max(votes)
        tied = [c for c in range(k) if votes[c] == top]
        label = max(tied, key=lambda c: score[c])
        return OvoDecision(label, tuple(votes), decisions, len(tied) > 1)

    def to_json(self) -> str:
        doc = {
            "format": MODEL_FORMAT,
            "version": MODEL_VERSION,
            "classes": list(self.classes),
            "feature_names": list(self.feature_names),
            "n_fft": N_FFT,
            "sample_rate_hz": SAMPLE_RATE_HZ,
            "scaler": {"mean": self.mean.tolist(), "scale": self.scale.tolist()},
            "svms": [
                {
                    "pos": self.classes[s.pos],
                    "neg": self.classes[s.neg],
                    "gamma": s.gamma,
                    "intercept": s.intercept,
                    "dual_coef": s.dual_coef.tolist(),
                    "support_vectors": s.support_vectors.tolist(),
                }
                for _k, s in sorted(self.svms.items())
            ],
            "training": self.training,
        }
        return json.dumps(doc, indent=1, sort_keys=True) + "\n"


def _expect(cond: bool, what: str, source: str) -> None:
    if not cond:
        raise AudioError("bad_model", f"drill-speed model {source}: {what}")


def parse_model(text: str, source: str = "<text>") -> DrillSpeedModel:
    """Build a model from its JSON text; another format, version or shape raises AudioError."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise AudioError("bad_model", f"drill-speed model {source} is not JSON: {e}") from e
    _expect(
        isinstance(doc, dict) and doc.get("format") == MODEL_FORMAT,
        f"format must be {MODEL_FORMAT!r}",
        source,
    )
    version = doc.get("version")
    _expect(
        version == MODEL_VERSION,
        f"is version {version!r}; this code reads version {MODEL_VERSION} only "
        "(retrain with tools/train_drill_sound.py)",
        source,
    )
    _expect(
        tuple(doc.get("feature_names", ())) == FEATURE_NAMES,
        "feature names differ from this code's FEATURE_NAMES",
        source,
    )
    _expect(
        doc.get("n_fft") == N_FFT and doc.get("sample_rate_hz") == SAMPLE_RATE_HZ,
        f"expects n_fft {doc.get('n_fft')} at {doc.get('sample_rate_hz')} Hz, "
        f"not {N_FFT} at {SAMPLE_RATE_HZ} Hz",
        source,
    )
    classes = tuple(doc.get("classes", ()))
    _expect(classes == CLASSES, f"classes {classes} are not {CLASSES}", source)
    d = len(FEATURE_NAMES)
    mean = np.asarray(doc["scaler"]["mean"], dtype=float)
    scale = np.asarray(doc["scaler"]["scale"], dtype=float)
    _expect(
        mean.shape == (d,) and scale.shape == (d,) and bool(np.all(scale > 0)),
        "scaler shape or scale values are wrong",
        source,
    )
    svms = {}
    for s in doc["svms"]:
        i, j = classes.index(s["pos"]), classes.index(s["neg"])
        sv = np.asarray(s["support_vectors"], dtype=float).reshape(-1, d)
        coef = np.asarray(s["dual_coef"], dtype=float)
        _expect(i < j and coef.shape == (sv.shape[0],), "an SVM's arrays do not match", source)
        svms[(i, j)] = BinarySVM(i, j, sv, coef, float(s["intercept"]), float(s["gamma"]))
    k = len(classes)
    _expect(
        set(svms) == {(i, j) for i in range(k) for j in range(i + 1, k)},
        "needs one SVM per class pair",
        source,
    )
    return DrillSpeedModel(classes, FEATURE_NAMES, mean, scale, svms, doc.get("training", {}))


def load_model(path: str | Path | None = None) -> DrillSpeedModel:
    """The shipped model (robot/audio/model/), or the file at `path`."""
    if path is None:
        text = resources.files(__package__).joinpath("model", MODEL_FILE).read_text()
        return parse_model(text, MODEL_FILE)
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as e:
        raise AudioError("bad_model", f"cannot read drill-speed model {p}: {e}") from e
    return parse_model(text, str(p))


_DEFAULT: list[DrillSpeedModel] = []


def default_model() -> DrillSpeedModel:
    """The shipped model, loaded once."""
    if not _DEFAULT:
        _DEFAULT.append(load_model())
    return _DEFAULT[0]


class Hearing(NamedTuple):
    """What one window sounded like: the speed class and the DAG's margin (unpacks as a pair)."""

    band: str
    margin: float


def classify(samples: object, model: DrillSpeedModel | None = None) -> Hearing:
    """Classify the last N_FFT samples (0.46 s) of an (n, 2) block with the DAG."""
    m = model or default_model()
    dec = m.ddag(features(samples))
    return Hearing(m.classes[dec.label], dec.margin)
