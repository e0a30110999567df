"""Listening from a World: the neck's microphones read through World's public methods, the
`listen` skill (paper II-D: hear the drill's speed class) and the console's `audio` event.

`WorldMicrophones` is the World-level sensor in waiting: it holds an AudioScene and a
`Microphones` stream and takes its geometry from the world at each `read()` — microphone
positions from the ``mic_left``/``mic_right`` sites, joint velocities, where the joint motors
sit (shoulder body ``wam_link1``, wrist ``ft_site``, hand ``ee_site``, neck under the mics)
and the clock (`world.now()`). Reading at the sensor's cadence (e.g. every behavior tick) lets
it follow moving geometry; between reads it interpolates linearly.
"""

from __future__ import annotations

import threading
from typing import Any, Protocol

import numpy as np

from ._classifier import DrillSpeedModel, Hearing, default_model
from ._errors import AudioError
from ._features import N_FFT, SAMPLE_RATE_HZ, FloatArray, features_from, spectra, window_of
from ._microphones import AudioBlock, Microphones
from ._scene import AudioScene

MIC_SITES = ("mic_left", "mic_right")
SHOULDER_BODY = "wam_link1"
WRIST_SITE = "ft_site"
HAND_SITE = "ee_site"
NECK_BELOW_MICS_M = 0.06  # the neck servos sit this far below the microphones' midpoint
SPECTRUM_BANDS = 64
SPECTRUM_EDGES_HZ = np.geomspace(30.0, 16000.0, SPECTRUM_BANDS + 1)
_SPEC_IDX = np.searchsorted(np.fft.rfftfreq(N_FFT, 1.0 / SAMPLE_RATE_HZ), SPECTRUM_EDGES_HZ)
_SPEC_SCALE = 2.0 / (N_FFT**2 * float(np.mean(np.hanning(N_FFT) ** 2)))


class _WorldLike(Protocol):
    """The World methods the microphones use (robot.World satisfies it)."""

    def now(self) -> float: ...
    def site_pose(self, site: str) -> FloatArray: ...
    def body_pose(self, name: str) -> FloatArray: ...
    def joint_velocities(self) -> FloatArray: ...


class WorldMicrophones:
    """The neck's stereo pair listening to `scene` in `world` (a `Sensor`: name, rate_hz,
    delay_s, read). The World builds one for a robot with microphones (`World.microphones`)."""

    name = "microphones"
    streaming = True  # each read returns the audio since the last one (see SensorSet)

    def __init__(
        self,
        world: _WorldLike,
        scene: AudioScene,
        *,
        delay_s: float = 0.02,
        history_s: float = 2.0,
        mic_sites: tuple[str, str] = MIC_SITES,
    ) -> None:
        self.world = world
        self.scene = scene
        self.mic_sites = mic_sites  # (left, right): a RobotSpec's microphones
        self.mics = Microphones(scene, delay_s=delay_s, history_s=history_s, t0_s=world.now())
        # A tree's listening leaf and the console's audio event may read from two threads.
        self._lock = threading.RLock()
        self._geometry()  # fail now, not at the first read, if the robot lacks the sites

    @property
    def rate_hz(self) -> int:
        return self.mics.rate_hz

    @property
    def delay_s(self) -> float:
        return self.mics.delay_s

    def _geometry(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        w = self.world
        mics = np.stack([w.site_pose(s)[:3, 3] for s in self.mic_sites])
        neck = mics.mean(axis=0) - np.array([0.0, 0.0, NECK_BELOW_MICS_M])
        motors = np.stack(
            [
                w.body_pose(SHOULDER_BODY)[:3, 3],
                w.site_pose(WRIST_SITE)[:3, 3],
                w.site_pose(HAND_SITE)[:3, 3],
                neck,
            ]
        )
        return mics, np.asarray(w.joint_velocities(), dtype=float), motors

    def read(self, ctx: object = None) -> AudioBlock:
        """Everything heard since the last read, up to world.now() − delay_s (a sensor context
        is accepted and not needed: the geometry comes through the world's public methods)."""
        with self._lock:
            mics, qd, motors = self._geometry()
            return self.mics.read(self.world.now(), mics, qd, motors)

    def recent(self, duration_s: float) -> AudioBlock:
        """Catch up to now, then the last `duration_s` of audio."""
        with self._lock:
            self.read()
            return self.mics.recent(duration_s)

    def heard_s(self) -> float:
        """Seconds of audio available to `recent` (after catching up)."""
        with self._lock:
            self.read()
            return self.mics.heard_s


def _hearing(samples: object, model: DrillSpeedModel) -> tuple[Hearing, FloatArray, FloatArray]:
    """Classify a block's non-overlapping N_FFT windows (features averaged over them)."""
    x_all = np.asarray(samples)
    x = window_of(x_all)  # validates shape, dtype, length, finiteness
    n_win = x_all.shape[0] // N_FFT
    feats = []
    power = spectra(x)
    feats.append(features_from(x, power))
    for k in range(2, n_win + 1):
        xk = window_of(x_all[: x_all.shape[0] - (k - 1) * N_FFT])
        feats.append(features_from(xk, spectra(xk)))
    dec = model.ddag(np.mean(feats, axis=0))
    return Hearing(model.classes[dec.label], dec.margin), x, power


def listen(
    microphones: WorldMicrophones,
    window_s: float = N_FFT / SAMPLE_RATE_HZ,
    model: DrillSpeedModel | None = None,
) -> Hearing:
    """The drill's speed class (band, DAG margin) over the last `window_s` heard.

    `window_s` must hold at least one FFT window (0.46 s); longer ones average the features
    of their whole N_FFT windows. Raises AudioError ``short_window`` for a shorter window and
    ``not_enough_audio`` until the world has run for `window_s` since the microphones started.
    """
    if not np.isfinite(window_s) or window_s * SAMPLE_RATE_HZ < N_FFT - 0.5:
        raise AudioError(
            "short_window",
            f"listening window {window_s!r} s is shorter than the FFT length "
            f"{N_FFT / SAMPLE_RATE_HZ} s",
        )
    block = microphones.recent(window_s)
    return _hearing(block.samples, model or default_model())[0]


def audio_event(block: AudioBlock, model: DrillSpeedModel | None = None) -> dict[str, Any]:
    """The console's ``audio`` event payload for the last N_FFT samples of a block (send ~4 Hz).

    ``{"t": s, "band": str, "margin": float, "level_dbfs": float,
    "spectrum_db": [64 floats, dB re full scale, L/R averaged], "spectrum_edges_hz": [65]}``:
    log-spaced bands 30 Hz–16 kHz; no raw audio.
    """
    hearing, x, power = _hearing(block.samples, model or default_model())
    cs = np.cumsum(power.mean(axis=0))
    # one-sided Parseval with the Hann window's power: the bands sum to the mean square
    band_ms = np.diff(cs[_SPEC_IDX - 1]) * _SPEC_SCALE
    spectrum_db = 10 * np.log10(band_ms + 1e-15)
    level = 10 * np.log10(np.mean(x**2) + 1e-15)
    return {
        "t": block.t_s + block.duration_s,
        "band": hearing.band,
        "margin": round(float(hearing.margin), 4),
        "level_dbfs": round(float(level), 2),
        "spectrum_db": [round(float(v), 1) for v in spectrum_db],
        "spectrum_edges_hz": [round(float(f), 1) for f in SPECTRUM_EDGES_HZ],
    }
