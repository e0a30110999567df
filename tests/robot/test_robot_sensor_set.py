"""The sensor protocol: rates hold samples, delays answer with older ones, every robot sensor
is an instance (encoders, F/T, tactile, cameras)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from robot import ARMS, ImageSample, SensorSet, UnknownNameError, World, WrenchSample


@dataclass
class _Clock:
    time: float = 0.0


@dataclass
class _Ctx:
    data: _Clock


class _TimeSensor:
    """Reports the simulated time it was sampled at."""

    def __init__(self, name: str, rate_hz: float, delay_s: float) -> None:
        self.name, self.rate_hz, self.delay_s = name, rate_hz, delay_s
        self.reads = 0

    def read(self, ctx: Any) -> float:
        self.reads += 1
        return float(ctx.data.time)


def test_rate_holds_and_delay_answers_older_samples() -> None:
    held, late = _TimeSensor("held", 10.0, 0.0), _TimeSensor("late", 0.0, 0.05)
    sensors = SensorSet([held, late])
    ctx = _Ctx(_Clock())
    seen_held, seen_late = [], []
    for k in range(60):  # 2 ms steps over 0.12 s
        ctx.data.time = 0.002 * k
        seen_held.append(sensors.read("held", ctx))
        seen_late.append(sensors.read("late", ctx))
    assert sorted(set(np.round(seen_held, 6))) == [0.0, 0.1]  # 10 Hz: two samples in 0.118 s
    assert held.reads == 2
    lag = np.array([0.002 * k for k in range(60)]) - np.array(seen_late)
    assert np.allclose(lag[30:], 0.05)  # once old enough, exactly the delay behind
    with pytest.raises(UnknownNameError, match="known: held, late"):
        sensors.read("nope", ctx)


def test_arms_sensors_are_instances_of_the_protocol() -> None:
    w = World("bench", seed=0, objects=["rock"], use_gl=False)
    w.run_for(0.5)
    names = set(w.sensor_names())
    assert {"encoders", "ft", "tactile"} | set(ARMS.camera_names) <= names
    ft = w.read_sensor("ft")
    assert isinstance(ft, WrenchSample)
    # At rest the wrist carries the hand's weight: the F/T magnitude is the tool mass times g.
    assert 5.0 < np.linalg.norm(ft.force_N) < 40.0
    assert np.array_equal(w.state().ft_force_N, ft.force_N)
    depth = w.read_sensor("tof")
    assert isinstance(depth, ImageSample) and depth.kind == "depth"
    assert depth.image.shape == (ARMS.camera("tof").height, ARMS.camera("tof").width)
    assert np.isfinite(depth.image).mean() > 0.5
