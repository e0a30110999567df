"""The drill-speed classifier: DAG vs one-vs-one, the shipped model's accuracy, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robot.audio import (
    CLASSES,
    FEATURE_NAMES,
    MODEL_VERSION,
    N_FFT,
    AudioError,
    BinarySVM,
    DrillSpeedModel,
    classify,
    default_model,
    features,
    load_model,
    parse_model,
    trials,
)
from robot.audio._training import feature_matrix, fit_model

HELD_OUT_MASTER = 2026  # the shipped model was trained on master seed 16


class _Counting(BinarySVM):
    calls = 0

    def decision(self, x_scaled: np.ndarray) -> float:
        type(self).calls += 1
        return super().decision(x_scaled)


def _counting(model: DrillSpeedModel) -> DrillSpeedModel:
    svms = {
        k: _Counting(s.pos, s.neg, s.support_vectors, s.dual_coef, s.intercept, s.gamma)
        for k, s in model.svms.items()
    }
    return DrillSpeedModel(model.classes, model.feature_names, model.mean, model.scale, svms)


def _fixed_features(n: int = 400) -> np.ndarray:
    """A fixed spread of feature vectors: shape features around the training distribution,
    harmonic peaks across the whole 40–460 Hz running range."""
    m = default_model()
    rng = np.random.default_rng(123)
    x = m.mean + m.scale * rng.normal(0.0, 1.5, (n, len(FEATURE_NAMES)))
    x[:, FEATURE_NAMES.index("f0_log2_hz")] = rng.uniform(np.log2(40.0), np.log2(460.0), n)
    return x


def test_ddag_agrees_with_ovo_and_visits_two_svms() -> None:
    model = _counting(default_model())
    labels = set()
    cyclic = 0
    for x in _fixed_features():
        _Counting.calls = 0
        dag = model.ddag(x)
        assert _Counting.calls == 2 and len(dag.path) == 2
        assert dag.path[0][:2] == (0, 2)  # first against last
        ovo = model.ovo(x)
        if ovo.cyclic:
            cyclic += 1
            continue
        assert dag.label == ovo.label, (dag, ovo)
        assert dag.margin == pytest.approx(min(abs(d) for _i, _j, d in dag.path))
        labels.add(dag.label)
    assert labels == {0, 1, 2}  # the set exercised every class
    assert cyclic < 20


def test_ddag_and_ovo_differ_only_on_a_cycle() -> None:
    """Hand-made SVMs with constant decisions: low beats medium, medium beats high, high beats
    low. OvO sees a 1-1-1 tie (broken by summed decisions); the DAG follows its path."""
    d = len(FEATURE_NAMES)

    def const(i: int, j: int, value: float) -> BinarySVM:
        return BinarySVM(i, j, np.zeros((1, d)), np.zeros(1), value, 1.0)

    svms = {(0, 1): const(0, 1, 1.0), (1, 2): const(1, 2, 0.5), (0, 2): const(0, 2, -2.0)}
    m = DrillSpeedModel(CLASSES, FEATURE_NAMES, np.zeros(d), np.ones(d), svms)
    x = np.zeros(d)
    ovo = m.ovo(x)
    assert ovo.cyclic and ovo.votes == (1, 1, 1)
    assert ovo.label == 2  # summed decisions: low −1, medium −0.5... high +1.5
    dag = m.ddag(x)
    assert [p[:2] for p in dag.path] == [(0, 2), (1, 2)]  # high beat low, then met medium
    assert dag.label == 1 and dag.margin == pytest.approx(0.5)


def test_numpy_svm_matches_sklearn_decision_function() -> None:
    from sklearn.svm import SVC

    rng = np.random.default_rng(0)
    x = rng.normal(size=(60, 4))
    y = (x[:, 0] + 0.3 * x[:, 1] ** 2 > 0.2).astype(int)
    svc = SVC(C=3.0, gamma=0.4).fit(x, y)
    ours = BinarySVM(0, 1, svc.support_vectors_, svc.dual_coef_[0], svc.intercept_[0], 0.4)
    probe = rng.normal(size=(20, 4))
    assert np.allclose([ours.decision(p) for p in probe], svc.decision_function(probe))


def test_shipped_model_classifies_held_out_trials_at_10db() -> None:
    batch = trials(HELD_OUT_MASTER, 30, (10.0,))
    hits = [classify(t.samples).band == t.band for t in batch]
    accuracy = float(np.mean(hits))
    assert accuracy >= 0.95, f"held-out accuracy at 10 dB SNR {accuracy:.3f} < 0.95"


def test_training_is_reproducible_bit_for_bit() -> None:
    batch = trials(99, 6, (10.0, 0.0))
    x, y = feature_matrix(batch)
    a = fit_model(x, y, training={"seed": 99}).to_json()
    x2, y2 = feature_matrix(trials(99, 6, (10.0, 0.0)))
    assert a == fit_model(x2, y2, training={"seed": 99}).to_json()
    again = parse_model(a)  # the JSON round-trips exactly
    assert again.to_json() == a


def test_window_shorter_than_fft_is_refused() -> None:
    with pytest.raises(AudioError, match=f"shorter than the FFT length {N_FFT}") as e:
        features(np.zeros((N_FFT - 1, 2), dtype=np.int16))
    assert e.value.reason == "short_window"


def test_nan_block_is_refused() -> None:
    block = np.zeros((N_FFT, 2))
    block[100, 1] = np.nan
    with pytest.raises(AudioError, match="NaN") as e:
        classify(block)
    assert e.value.reason == "bad_input"
    with pytest.raises(AudioError, match=r"\(n, 2\) stereo"):
        features(np.zeros(N_FFT))


def test_model_of_another_version_is_refused(tmp_path: Path) -> None:
    doc = json.loads(default_model().to_json())
    doc["version"] = MODEL_VERSION + 1
    path = tmp_path / "drill_speed_v2.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(AudioError, match=f"version {MODEL_VERSION + 1}.*reads version 1") as e:
        load_model(path)
    assert e.value.reason == "bad_model"
    with pytest.raises(AudioError, match="not JSON"):
        parse_model("PK\x03\x04 a pickle or zip")
    with pytest.raises(AudioError, match="format"):
        parse_model(json.dumps({"format": "sklearn-pickle", "version": 1}))
    with pytest.raises(AudioError, match="cannot read"):
        load_model(tmp_path / "missing.json")
