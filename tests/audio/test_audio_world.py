"""Listening in a World: the bench scene with a drill sound source on the table."""

from __future__ import annotations

import json

import numpy as np
import pytest

from robot import World
from robot.audio import (
    AudioError,
    AudioScene,
    WorldMicrophones,
    audio_event,
    listen,
)

DRILL_ON_TABLE_M = np.array([0.55, 0.25, 0.80])  # on the bench table (top at z 0.75)


@pytest.fixture(scope="module")
def world() -> World:
    return World("bench", seed=0, use_gl=False)


def _run(world: World, mics: WorldMicrophones, seconds: float) -> None:
    """Step the world, reading the microphones every 0.1 s as a sensor would."""
    for _ in range(round(seconds / 0.1)):
        world.run_for(0.1)
        mics.read()


@pytest.mark.parametrize("snr_db", [None, 10.0])
def test_listening_to_each_band_returns_it(world: World, snr_db: float | None) -> None:
    scene = AudioScene.episode(4, drill_position_m=DRILL_ON_TABLE_M, snr_db=snr_db)
    mics = WorldMicrophones(world, scene)
    assert scene.drill is not None
    with pytest.raises(AudioError, match="heard so far") as e:
        listen(mics, 0.5)
    assert e.value.reason == "not_enough_audio"
    for band in ("low", "medium", "high", "medium"):
        scene.drill.set_band(band)
        _run(world, mics, 0.9)  # spin-up, then a clean window
        band_heard, margin = listen(mics, 0.5)
        assert band_heard == band, (band, band_heard, margin)
        assert margin > 0


def test_world_microphones_use_the_neck_sites(world: World) -> None:
    scene = AudioScene.episode(4, drill_position_m=DRILL_ON_TABLE_M, snr_db=30.0)
    mics = WorldMicrophones(world, scene)
    left, right = (world.site_pose(s)[:3, 3] for s in ("mic_left", "mic_right"))
    assert np.linalg.norm(left - right) == pytest.approx(0.23, abs=1e-6)
    assert mics.rate_hz == 44100 and mics.delay_s == 0.02
    assert scene.drill is not None
    scene.drill.set_band("high")
    _run(world, mics, 0.6)
    block = mics.recent(0.5)
    assert block.samples.dtype == np.int16 and block.samples.shape == (22050, 2)
    assert block.t_s + block.duration_s == pytest.approx(world.now() - 0.02, abs=1 / 44100)
    with pytest.raises(AudioError, match="shorter than the FFT length"):
        listen(mics, 0.2)


def test_audio_event_payload(world: World) -> None:
    scene = AudioScene.episode(8, drill_position_m=DRILL_ON_TABLE_M)
    mics = WorldMicrophones(world, scene)
    assert scene.drill is not None
    scene.drill.set_band("high")
    _run(world, mics, 0.6)
    event = audio_event(mics.recent(0.5))
    assert event["band"] == "high" and event["margin"] > 0
    assert len(event["spectrum_db"]) == 64 and len(event["spectrum_edges_hz"]) == 65
    # the bands' mean squares add up to the window's level (Parseval, Hann-corrected)
    total_db = 10 * np.log10(np.sum(10 ** (np.array(event["spectrum_db"]) / 10)))
    assert total_db == pytest.approx(event["level_dbfs"], abs=1.0)
    json.dumps(event)
