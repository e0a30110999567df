"""Drill-sound synthesis: the pitch follows speed, geometry sets the delay, the SNR knob holds."""

from __future__ import annotations

import numpy as np
import pytest

from robot.audio import (
    COUNTS_PER_PA,
    GEAR_RATIO,
    SAMPLE_RATE_HZ,
    SPEED_OF_SOUND_M_S,
    AudioError,
    AudioScene,
    Microphones,
    harmonic_peak_hz,
    speed_band,
    trigger_to_rpm,
)

MICS_M = np.array([[-0.19, 0.115, 1.72], [-0.19, -0.115, 1.72]])  # the neck's sites at zero pose
DRILL_M = np.array([0.6, 0.3, 0.76])
MOTORS_M = np.array([[0.0, -0.2, 0.95], [0.2, -0.4, 1.1], [0.25, -0.5, 1.1], [-0.19, 0.0, 1.66]])


def _heard(scene: AudioScene, seconds: float, step_s: float | None = None) -> tuple:
    """Samples and (drill, rest) components of `seconds` of audio read in steps of `step_s`."""
    mics = Microphones(scene, delay_s=0.0)
    qd = np.linspace(-0.5, 0.5, 19)
    blocks, drill, rest = [], [], []
    t = 0.0
    step = step_s or seconds
    while t < seconds - 1e-9:
        t += step
        b = mics.read(t, MICS_M, qd, MOTORS_M)
        c = mics.last_components
        assert c is not None
        blocks.append(b.samples)
        drill.append(c.drill_pa)
        rest.append(c.rest_pa)
    return np.concatenate(blocks), np.concatenate(drill), np.concatenate(rest)


@pytest.mark.parametrize("seed", [1, 2])
def test_harmonic_peak_moves_with_motor_speed(seed: int) -> None:
    peaks = []
    for rpm in (450.0, 900.0, 1350.0, 1800.0):
        scene = AudioScene.episode(seed, drill_position_m=DRILL_M, snr_db=10.0)
        assert scene.drill is not None
        scene.drill.set_rpm(rpm)
        samples, _d, _r = _heard(scene, 0.55)
        peak = harmonic_peak_hz(samples)
        assert peak == pytest.approx(rpm * GEAR_RATIO / 60.0, rel=0.02), (rpm, peak)
        peaks.append(peak)
    assert np.all(np.diff(peaks) > 0)


def _gcc_phat_delay_s(left: np.ndarray, right: np.ndarray, max_lag: int) -> float:
    """Delay of right behind left [s] by phase-transform cross-correlation, parabolic peak."""
    n = 2 * len(left)
    cross = np.fft.rfft(right, n) * np.conj(np.fft.rfft(left, n))
    cc = np.fft.irfft(cross / (np.abs(cross) + 1e-12), n)
    cc = np.concatenate([cc[-max_lag:], cc[: max_lag + 1]])
    k = int(np.argmax(cc))
    a, b, c = cc[k - 1], cc[k], cc[k + 1]
    return (k - max_lag + 0.5 * (a - c) / (a - 2 * b + c)) / SAMPLE_RATE_HZ


@pytest.mark.parametrize("drill_m", [[0.6, 0.45, 0.76], [0.3, -0.5, 0.9], [0.9, 0.0, 0.8]])
def test_interchannel_delay_matches_geometry(drill_m: list[float]) -> None:
    scene = AudioScene.episode(5, drill_position_m=drill_m, snr_db=30.0)
    assert scene.drill is not None
    scene.drill.set_band("medium")
    samples, _d, _r = _heard(scene, 1.0, 0.05)
    x = samples[2205:].astype(float)  # after the first sound has arrived
    measured = _gcc_phat_delay_s(x[:, 0], x[:, 1], max_lag=20)
    r_left, r_right = np.linalg.norm(np.asarray(drill_m) - MICS_M, axis=1)
    expected = (r_right - r_left) / SPEED_OF_SOUND_M_S
    assert measured == pytest.approx(expected, abs=4e-6), (measured, expected)


@pytest.mark.parametrize("snr_db", [20.0, 10.0, 0.0, -5.0])
def test_snr_knob_sets_measured_snr(snr_db: float) -> None:
    scene = AudioScene.episode(7, drill_position_m=DRILL_M, snr_db=snr_db)
    assert scene.drill is not None
    scene.drill.set_band("low")  # quietest drill: the knob must raise or lower the rest a lot
    scene.drill.set_load(0.5)
    samples, drill, rest = _heard(scene, 1.2, 0.02)  # streamed in 20 ms reads
    tail = slice(int(0.2 * SAMPLE_RATE_HZ), None)
    measured = 10 * np.log10(np.mean(drill[tail] ** 2) / np.mean(rest[tail] ** 2))
    assert measured == pytest.approx(snr_db, abs=1.0)
    # the components are what the int16 output holds
    expect = np.clip(np.rint((drill + rest) * COUNTS_PER_PA), -32768, 32767)
    assert np.array_equal(samples, expect.astype(np.int16))


def test_blocks_are_phase_continuous() -> None:
    """One long read and many short reads of a static scene render the same sound."""
    scene_a = AudioScene.episode(11, drill_position_m=DRILL_M)
    scene_b = AudioScene.episode(11, drill_position_m=DRILL_M)
    for s in (scene_a, scene_b):
        assert s.drill is not None
        s.drill.set_rpm(1500.0)
    mics = [Microphones(s, delay_s=0.0) for s in (scene_a, scene_b)]
    one = mics[0].read(0.4, MICS_M).samples
    many = np.concatenate([mics[1].read(t, MICS_M).samples for t in np.arange(1, 41) * 0.01])
    assert one.shape == many.shape == (17640, 2)
    assert np.max(np.abs(one.astype(int) - many.astype(int))) <= 1  # rounding only
    assert np.std(one) > 100  # and it is not silence


def test_speed_change_glides_and_drill_off_is_silent() -> None:
    scene = AudioScene.episode(3, drill_position_m=DRILL_M, snr_db=None)
    assert scene.drill is not None
    mics = Microphones(scene, delay_s=0.0)
    scene.drill.set_band("high")
    mics.read(0.5, MICS_M)
    scene.drill.set_band("off")
    mics.read(2.0, MICS_M)  # spun down
    c = mics.last_components
    assert c is not None and np.sqrt(np.mean(c.drill_pa[-4410:] ** 2)) < 1e-6
    scene.drill.set_band("medium")
    block = mics.read(2.6, MICS_M)
    assert block.t_s == pytest.approx(2.0) and block.samples.shape == (26460, 2)


def test_trigger_map_and_bands() -> None:
    assert trigger_to_rpm(0.05) == 0.0 and speed_band(0.0) == "off"
    assert speed_band(trigger_to_rpm(0.2)) == "low"
    assert speed_band(trigger_to_rpm(0.5)) == "medium"
    assert speed_band(trigger_to_rpm(0.95)) == "high" and trigger_to_rpm(1.0) == 2000.0
    with pytest.raises(AudioError, match="trigger travel"):
        trigger_to_rpm(1.5)


def test_bad_geometry_and_settings_are_refused_without_state_change() -> None:
    scene = AudioScene.episode(1, drill_position_m=DRILL_M)
    mics = Microphones(scene)
    with pytest.raises(AudioError, match=r"mic_positions_m must be finite with shape \(2, 3\)"):
        mics.read(0.5, np.full((2, 3), np.nan))
    assert mics.t_next_s == 0.0
    mics.read(0.5, MICS_M)
    with pytest.raises(AudioError, match="clock went back"):
        mics.read(0.2, MICS_M)
    assert mics.t_next_s == pytest.approx(0.48)
    with pytest.raises(AudioError, match="snr_db"):
        scene.set_snr_db(float("nan"))
    assert scene.drill is not None
    with pytest.raises(AudioError, match="drill load"):
        scene.drill.set_load(2.0)
    with pytest.raises(AudioError, match="seed"):
        AudioScene.episode(-1)


def test_a_late_reader_gets_only_the_history() -> None:
    scene = AudioScene.episode(2, drill_position_m=DRILL_M)
    mics = Microphones(scene, delay_s=0.0, history_s=1.0)
    block = mics.read(30.0, MICS_M)  # 30 s unread: only the last second is rendered
    assert block.t_s == pytest.approx(29.0) and block.samples.shape == (44100, 2)
    assert mics.heard_s == pytest.approx(1.0)
