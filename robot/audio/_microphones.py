"""The neck's stereo microphones: a streaming 44.1 kHz int16 sensor over an AudioScene.

`Microphones.read(t_s, geometry)` renders everything the two microphones heard since the last
read, up to ``t_s - delay_s`` (a capture buffer's latency). Every source is rendered once as
mono pressure at 1 m, then carried to each microphone through its own fractional delay
(distance / 343 m/s, 4-point Lagrange interpolation over the source's history, so the delay
glides when the head moves) and a 1/r spreading loss. Geometry between two reads is
interpolated linearly. Room noise arrives diffuse; each microphone adds its own self-noise.

Output: ``round(pressure * COUNTS_PER_PA)`` clipped to int16 (full scale ≈ 114 dB SPL).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._errors import AudioError
from ._scene import AudioScene
from ._sources import (
    JOINT_GROUPS,
    N_JOINTS,
    DrillVoice,
    FloatArray,
    JointMotorVoice,
    RoomVoice,
)

SAMPLE_RATE_HZ = 44100
SPEED_OF_SOUND_M_S = 343.0
COUNTS_PER_PA = 32767.0 / 10.0  # ±10 Pa full scale
MIN_RANGE_M = 0.05  # closer than this a point source model is meaningless
SELF_NOISE_PA = 10 ** (20.0 / 20.0) * 2e-5  # 20 dB(A)-like equivalent input noise
_HISTORY = 8192  # samples of source history kept for the delay lines (≥ 60 m of range)


@dataclass(frozen=True)
class AudioBlock:
    """Consecutive stereo samples: column 0 left, column 1 right; `t_s` is the first sample's
    simulated time."""

    t_s: float
    samples: NDArray[np.int16]  # (n, 2)
    sample_rate_hz: int

    @property
    def duration_s(self) -> float:
        return self.samples.shape[0] / self.sample_rate_hz


@dataclass(frozen=True)
class Components:
    """A rendered block split as the SNR knob sees it, in pascals at the microphones (n, 2)."""

    drill_pa: FloatArray
    rest_pa: FloatArray  # joint motors + room + self-noise, after the SNR gain


class _DelayLine:
    """One source's mono history, read at a fractional delay per sample."""

    def __init__(self) -> None:
        self.hist = np.zeros(_HISTORY)

    def push(self, x: FloatArray) -> FloatArray:
        buf = np.concatenate([self.hist, x])
        self.hist = buf[-_HISTORY:]
        return buf

    @staticmethod
    def read(buf: FloatArray, n: int, r0_m: float, r1_m: float, fs: int) -> FloatArray:
        """y[j] = x(t_j − r_j / c) / r_j with r ramping r0 → r1 over the block."""
        r = np.maximum(r0_m + (r1_m - r0_m) * (np.arange(1, n + 1) / n), MIN_RANGE_M)
        pos = (len(buf) - n) + np.arange(n) - r / SPEED_OF_SOUND_M_S * fs
        i = np.floor(pos).astype(np.int64)
        mu = pos - i
        if i.min() < 1:
            raise AudioError("bad_input", f"source {r.max():.1f} m away: beyond the delay line")
        xm, x0, x1, x2 = buf[i - 1], buf[i], buf[i + 1], buf[i + 2]
        y = (
            -mu * (mu - 1) * (mu - 2) / 6 * xm
            + (mu + 1) * (mu - 1) * (mu - 2) / 2 * x0
            - (mu + 1) * mu * (mu - 2) / 2 * x1
            + (mu + 1) * mu * (mu - 1) / 6 * x2
        )
        return y / r


def _positions(a: object, shape: tuple[int, ...], what: str) -> FloatArray:
    arr = np.asarray(a, dtype=float)
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise AudioError("bad_input", f"{what} must be finite with shape {shape}, got {arr.shape}")
    return arr.copy()


class Microphones:
    """The stereo pair as a sensor: `rate_hz` (sample rate), `delay_s` (capture latency), `read`.

    Phase-continuous across reads: each read continues the sources' oscillators, filters and
    delay lines. `history_s` of output is kept for `recent` (what `listen` classifies); a read
    more than `history_s` after the last one returns only the last `history_s`.
    """

    SNR_TAU_S = 0.1  # time constant of the running powers behind the SNR knob

    def __init__(
        self,
        scene: AudioScene,
        *,
        delay_s: float = 0.02,
        history_s: float = 2.0,
        t0_s: float = 0.0,
    ) -> None:
        if not (np.isfinite(delay_s) and 0.0 <= delay_s <= 1.0):
            raise AudioError("bad_input", f"delay_s must be in [0, 1] s, got {delay_s!r}")
        if not (np.isfinite(history_s) and 0.5 <= history_s <= 60.0):
            raise AudioError("bad_input", f"history_s must be in [0.5, 60] s, got {history_s!r}")
        self.scene = scene
        self.rate_hz = SAMPLE_RATE_HZ
        self.delay_s = float(delay_s)
        self.noise_pa = SELF_NOISE_PA  # each microphone's equivalent input noise (rms)
        fs = self.rate_hz
        seq = np.random.SeedSequence([scene.seed, 0xA0D10])
        r_drill, r_room, r_self = (np.random.default_rng(s) for s in seq.spawn(3))
        # The episode's drill has a voice even before it is placed (`AudioScene.place_drill`).
        drill_params = scene.drill.params if scene.drill is not None else scene.drill_params
        self._drill = None if drill_params is None else DrillVoice(drill_params, fs, r_drill)
        self._motors = JointMotorVoice(scene.motors, fs)
        self._room = RoomVoice(scene.room, fs, r_room)
        self._self_rng = r_self
        self._lines = [_DelayLine() for _ in range(1 + len(JOINT_GROUPS))]
        self._last_geom: tuple[FloatArray, FloatArray] | None = None  # mics, sources
        self._t0_s = float(t0_s)
        self._last_read_t_s = float(t0_s)
        self._n_done = 0  # samples rendered so far
        self._p_drill = -1.0  # running powers for the SNR knob (−1: not started)
        self._p_rest = -1.0
        self._gain = 1.0
        self._hist = np.zeros((0, 2), dtype=np.int16)
        self._hist_max = round(history_s * fs)
        self.last_components: Components | None = None

    @property
    def t_next_s(self) -> float:
        """Simulated time of the next sample to be rendered."""
        return self._t0_s + self._n_done / self.rate_hz

    def read(
        self,
        t_s: float,
        mic_positions_m: object,
        joint_velocities_rad_s: object | None = None,
        motor_positions_m: object | None = None,
    ) -> AudioBlock:
        """Audio since the last read up to `t_s - delay_s`.

        mic_positions_m: (2, 3) left and right microphone positions, world frame [m];
        joint_velocities_rad_s: (19,) in ROBOT_JOINTS order, None for a silent robot;
        motor_positions_m: (4, 3) where the JOINT_GROUPS motors sit (needed with velocities).
        Bad input raises AudioError before any state changes.
        """
        mics = _positions(mic_positions_m, (2, 3), "mic_positions_m")
        qd = np.zeros(N_JOINTS)
        motors = np.repeat(mics.mean(axis=0, keepdims=True), len(JOINT_GROUPS), axis=0)
        if joint_velocities_rad_s is not None:
            qd = _positions(joint_velocities_rad_s, (N_JOINTS,), "joint_velocities_rad_s")
            if motor_positions_m is None:
                raise AudioError("bad_input", "joint velocities need motor_positions_m (4, 3)")
            motors = _positions(motor_positions_m, (len(JOINT_GROUPS), 3), "motor_positions_m")
        if not np.isfinite(t_s):
            raise AudioError("bad_input", f"t_s must be finite, got {t_s!r}")
        if t_s < self._last_read_t_s:
            raise AudioError(
                "bad_input",
                f"read at t {t_s} s after a read at {self._last_read_t_s} s: the clock went "
                "back (a world reset?); a new episode needs new Microphones",
            )
        drill = self.scene.drill
        sources = np.vstack([drill.position_m if drill else np.zeros(3), motors])
        fs = self.rate_hz
        n_end = int(np.floor((t_s - self.delay_s - self._t0_s) * fs + 1e-9))
        self._last_read_t_s = float(t_s)
        if n_end - self._n_done > self._hist_max:
            # fell more than history_s behind: that older audio is lost, as from a ring buffer
            self._n_done = n_end - self._hist_max
        n = n_end - self._n_done
        if n <= 0:
            return AudioBlock(self.t_next_s, np.zeros((0, 2), dtype=np.int16), fs)
        t_first = self.t_next_s
        samples = self._render(n, mics, sources, qd)
        self._n_done = n_end
        self._hist = np.concatenate([self._hist, samples])[-self._hist_max :]
        return AudioBlock(t_first, samples, fs)

    @property
    def heard_s(self) -> float:
        """Seconds of output held for `recent` (at most history_s)."""
        return self._hist.shape[0] / self.rate_hz

    def recent(self, duration_s: float) -> AudioBlock:
        """The last `duration_s` of output (AudioError if fewer samples were heard yet)."""
        n = round(duration_s * self.rate_hz)
        if not 0 < n <= self._hist_max:
            raise AudioError(
                "bad_input",
                f"duration must be in (0, {self._hist_max / self.rate_hz}] s, got {duration_s!r}",
            )
        if self._hist.shape[0] < n:
            raise AudioError(
                "not_enough_audio",
                f"{duration_s} s requested but only {self._hist.shape[0] / self.rate_hz:.3f} s "
                "heard so far: let simulated time run on",
            )
        return AudioBlock(self.t_next_s - n / self.rate_hz, self._hist[-n:].copy(), self.rate_hz)

    def _render(
        self, n: int, mics: FloatArray, sources: FloatArray, qd: FloatArray
    ) -> NDArray[np.int16]:
        fs = self.rate_hz
        m0, s0 = self._last_geom if self._last_geom is not None else (mics, sources)
        self._last_geom = (mics, sources)
        r0 = np.linalg.norm(s0[:, None, :] - m0[None, :, :], axis=2)  # (sources, mics)
        r1 = np.linalg.norm(sources[:, None, :] - mics[None, :, :], axis=2)
        drill = self.scene.drill
        mono = np.zeros((len(self._lines), n))
        if drill is not None and self._drill is not None:
            mono[0] = self._drill.render(n, drill.rpm, drill.load)
        mono[1:] = self._motors.render(n, qd)
        at_mics = np.zeros((len(self._lines), n, 2))
        for s, line in enumerate(self._lines):
            buf = line.push(mono[s])
            if not mono[s].any() and not buf[:-n].any():
                continue  # silent and nothing in flight
            for m in range(2):
                at_mics[s, :, m] = line.read(buf, n, r0[s, m], r1[s, m], fs)
        drill_pa = at_mics[0]
        rest = at_mics[1:].sum(axis=0) + self._room.render(n)
        rest += SELF_NOISE_PA * self._self_rng.standard_normal((n, 2))
        rest_pa = rest * self._snr_gain(drill_pa, rest)
        self.last_components = Components(drill_pa, rest_pa)
        counts = np.rint((drill_pa + rest_pa) * COUNTS_PER_PA)
        return np.clip(counts, -32768, 32767).astype(np.int16)

    def _snr_gain(self, drill_pa: FloatArray, rest_pa: FloatArray) -> FloatArray | float:
        """Per-sample gain on everything-but-the-drill that realises the scene's snr_db."""
        snr_db = self.scene.snr_db
        if snr_db is None:
            self._gain = 1.0
            return 1.0
        n = drill_pa.shape[0]
        pd, pr = float(np.mean(drill_pa**2)), float(np.mean(rest_pa**2))
        first = self._p_drill < 0
        if first:
            self._p_drill, self._p_rest = pd, pr
        else:
            keep = np.exp(-n / (self.SNR_TAU_S * self.rate_hz))
            self._p_drill = keep * self._p_drill + (1 - keep) * pd
            self._p_rest = keep * self._p_rest + (1 - keep) * pr
        g_prev = self._gain
        if self._p_drill > 1e-12 and self._p_rest > 0:
            self._gain = float(np.sqrt(self._p_drill / (self._p_rest * 10 ** (snr_db / 10))))
            if first:
                g_prev = self._gain
        # glide over ≤ 10 ms so a gain change is no click
        ramp = np.minimum(np.arange(1, n + 1) / min(n, 441), 1.0)
        return (g_prev + (self._gain - g_prev) * ramp)[:, None]
