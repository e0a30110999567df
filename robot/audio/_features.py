"""The feature vector of one stereo window (paper II-D: frequency and time domain, L/R averaged).

One window is the last ``N_FFT`` samples (0.46 s at 44.1 kHz) of a block, Hann-weighted, real
FFT (2.15 Hz bins). Features are computed per channel and the two vectors averaged:

==========================  =================================================================
``band_XX_db``              energy share of 12 log-spaced bands 30 Hz–16 kHz [dB re total]
``rms_dbfs``                time-domain rms [dB re full scale]
``zcr_log2_hz``             zero-crossing rate, log2(crossings per second)
``centroid_log2_hz``        spectral centroid 30 Hz–16 kHz, log2 Hz
``rolloff_log2_hz``         85 % energy roll-off frequency, log2 Hz
``flatness_db``             spectral flatness (geometric / arithmetic mean) 30 Hz–10 kHz [dB]
``peak_log2_hz``            strongest spectral line 25–2000 Hz, log2 Hz
``f0_log2_hz``              harmonic peak: the motor fundamental, log2 Hz (see below)
``f0_salience_db``          how far that harmonic comb stands above the spectrum [dB]
==========================  =================================================================

Harmonic peak: for candidates f0 in 25–500 Hz (0.5 Hz steps) the comb score is a weighted
mean (weights 0.9^(k−1)) over harmonics k = 1..8 of log power at k·f0 minus log power at
(k − ½)·f0 (±1 bin max-pooled against speed wobble). The mean halves the score of f0/2 (its
odd harmonics fall on noise) and the midpoint term penalises 2·f0 (its midpoints are f0's odd
harmonics), so the comb locks onto the fundamental, not an octave. The two channels' score
curves are averaged (by linearity: the comb of the channels' mean pooled log spectrum) before
the peak is picked: averaging two picked peaks would turn one channel's octave error into a
frequency neither heard.
"""

from __future__ import annotations

import numpy as np
import scipy.fft
from numpy.typing import NDArray

from ._errors import AudioError

FloatArray = NDArray[np.float64]
SAMPLE_RATE_HZ = 44100
N_FFT = 20480  # 0.464 s: 2^12·5 transforms 35 % faster than 22050 (0.5 s)
_DF_HZ = SAMPLE_RATE_HZ / N_FFT
_FREQS = np.fft.rfftfreq(N_FFT, 1.0 / SAMPLE_RATE_HZ)
_HANN = np.hanning(N_FFT)
_BAND_EDGES_HZ = np.geomspace(30.0, 16000.0, 13)
_BAND_IDX = np.searchsorted(_FREQS, _BAND_EDGES_HZ)
_LO, _HI, _FLAT_HI = (int(np.searchsorted(_FREQS, f)) for f in (30.0, 16000.0, 10000.0))
_PEAK_LO, _PEAK_HI = (int(np.searchsorted(_FREQS, f)) for f in (25.0, 2000.0))
_F0_HZ = np.arange(25.0, 500.0 + 1e-9, 0.5)
_K = np.arange(1, 9, dtype=float)
_COMB_W = 0.9 ** (_K - 1) / np.sum(0.9 ** (_K - 1))
_COMB_ON = np.rint(np.outer(_F0_HZ, _K) / _DF_HZ).astype(np.int64)
_COMB_MID = np.rint(np.outer(_F0_HZ, _K - 0.5) / _DF_HZ).astype(np.int64)
_COMB_TOP = int(_COMB_ON.max()) + 2

FEATURE_NAMES: tuple[str, ...] = (
    *(f"band_{i:02d}_db" for i in range(12)),
    "rms_dbfs",
    "zcr_log2_hz",
    "centroid_log2_hz",
    "rolloff_log2_hz",
    "flatness_db",
    "peak_log2_hz",
    "f0_log2_hz",
    "f0_salience_db",
)
_EPS = 1e-12


def window_of(samples: object) -> FloatArray:
    """The last N_FFT samples of an (n, 2) block as float (2, N_FFT) in full-scale units."""
    x = np.asarray(samples)
    if x.ndim != 2 or x.shape[1] != 2:
        raise AudioError("bad_input", f"audio must be (n, 2) stereo samples, got shape {x.shape}")
    if x.shape[0] < N_FFT:
        raise AudioError(
            "short_window",
            f"window of {x.shape[0]} samples is shorter than the FFT length {N_FFT} "
            f"({N_FFT / SAMPLE_RATE_HZ} s at {SAMPLE_RATE_HZ} Hz)",
        )
    x = x[-N_FFT:]
    if x.dtype == np.int16:  # C order: the channel rows are contiguous (4× faster below)
        return np.ascontiguousarray(x.T, dtype=np.float64) / 32768.0
    if not np.issubdtype(x.dtype, np.floating) and not np.issubdtype(x.dtype, np.integer):
        raise AudioError("bad_input", f"audio samples must be int16 or float, got {x.dtype}")
    xf = np.ascontiguousarray(x.T, dtype=np.float64)
    if not np.all(np.isfinite(xf)):
        raise AudioError("bad_input", "audio block holds NaN or infinite samples")
    return xf


def spectra(window: FloatArray) -> FloatArray:
    """Power spectra (2, N_FFT/2 + 1) of a (2, N_FFT) window.

    scipy.fft's rfft, not numpy's: the same pocketfft transform, measured 4× faster here on
    (2, 20480) rows (0.25 vs 1.0 ms under load), which is most of the 1 ms window budget.
    """
    X = scipy.fft.rfft(window * _HANN, axis=1)
    return X.real**2 + X.imag**2


def features(samples: object) -> FloatArray:
    """FEATURE_NAMES values for the last N_FFT samples of an (n, 2) block, L/R averaged."""
    x = window_of(samples)
    return features_from(x, spectra(x))


def features_from(x: FloatArray, power: FloatArray) -> FloatArray:
    """Features from a (2, N_FFT) window and its power spectra (callers that already have them)."""
    out = np.empty((2, len(FEATURE_NAMES)))
    cums = np.cumsum(power[:, :_HI], axis=1)
    lp = np.log10(power[:, :_FLAT_HI] + _EPS)  # shared by the comb and the flatness
    lc = lp[:, :_COMB_TOP]
    pooled = np.maximum(np.maximum(lc[:, :-2], lc[:, 1:-1]), lc[:, 2:])  # bins i-1..i+1 → i
    pooled = 10 * np.concatenate([lc[:, :1], pooled], axis=1).mean(axis=0)
    comb = (pooled[_COMB_ON] - pooled[_COMB_MID]) @ _COMB_W
    best = int(np.argmax(comb))
    out[:, 18] = np.log2(_F0_HZ[best])
    out[:, 19] = comb[best]
    total = cums[:, _HI - 1] - cums[:, _LO - 1] + _EPS
    out[:, :12] = 10 * np.log10(np.diff(cums[:, _BAND_IDX - 1], axis=1) / total[:, None] + _EPS)
    out[:, 12] = 10 * np.log10(np.mean(x**2, axis=1) + _EPS)
    zc = np.count_nonzero(np.signbit(x[:, 1:]) != np.signbit(x[:, :-1]), axis=1)
    out[:, 13] = np.log2(zc * (SAMPLE_RATE_HZ / N_FFT) + 1.0)
    out[:, 14] = np.log2(power[:, _LO:_HI] @ _FREQS[_LO:_HI] / total + 1.0)
    for c in range(2):
        roll = int(np.searchsorted(cums[c], cums[c, _LO - 1] + 0.85 * total[c]))
        out[c, 15] = np.log2(_FREQS[min(roll, _HI - 1)] + 1.0)
    mean_p = np.mean(power[:, _LO:_FLAT_HI], axis=1) + _EPS
    out[:, 16] = 10 * (np.mean(lp[:, _LO:], axis=1) - np.log10(mean_p))
    out[:, 17] = np.log2(_FREQS[_PEAK_LO + np.argmax(power[:, _PEAK_LO:_PEAK_HI], axis=1)])
    return out.mean(axis=0)


def harmonic_peak_hz(samples: object) -> float:
    """The motor fundamental the comb finds in an (n, 2) block (L/R averaged) [Hz]."""
    return float(2.0 ** features(samples)[FEATURE_NAMES.index("f0_log2_hz")])
