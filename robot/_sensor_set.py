"""Sensors behind one protocol: a rate, a delay, noise, and `read(ctx) -> typed sample`.

The World keeps one `SensorSet` of its robot's sensors (joint encoders, the wrist F/T sensor,
the tactile pads; cameras and microphones are instances too) and publishes their samples in
RobotState. A sensor with `rate_hz` samples at most that often and holds its last sample in
between; one with `delay_s` answers with the newest sample at least that old (a real F/T
sensor's filter, a camera's exposure-to-host latency). Rates of 0 mean every control period.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Protocol

import mujoco
import numpy as np

from ._errors import ConfigurationError, UnknownNameError
from ._names import sensor_id
from ._realism import EpisodeErrors, Realism
from ._spatial import FloatArray
from ._spec import ForceTorqueSpec, TactileSpec


@dataclass
class SensorContext:
    """What a sensor reads from: the simulation (robot/ only), noise and this episode's errors."""

    model: mujoco.MjModel
    data: mujoco.MjData
    realism: Realism
    errors: EpisodeErrors
    rng: np.random.Generator
    qpos_adr: np.ndarray
    qvel_adr: np.ndarray


class Sensor(Protocol):
    name: str
    rate_hz: float
    delay_s: float

    def read(self, ctx: SensorContext) -> Any: ...


@dataclass(frozen=True)
class WrenchSample:
    force_N: FloatArray  # what the hand exerts on the wrist, sensor frame
    torque_Nm: FloatArray


@dataclass(frozen=True)
class EncoderSample:
    q: FloatArray  # measured joint positions (with the episode's offsets) [rad | m]
    v: FloatArray  # joint velocities [rad/s | m/s]


def _addresses(model: mujoco.MjModel, name: str) -> np.ndarray:
    sid = sensor_id(model, name)
    a, n = model.sensor_adr[sid], model.sensor_dim[sid]
    return np.arange(a, a + n)


class JointEncoders:
    """Joint positions with this episode's encoder offsets, and velocities."""

    name = "encoders"

    def __init__(self, rate_hz: float = 0.0, delay_s: float = 0.0) -> None:
        self.rate_hz, self.delay_s = rate_hz, delay_s

    def read(self, ctx: SensorContext) -> EncoderSample:
        q = ctx.data.qpos[ctx.qpos_adr] + ctx.errors.encoder_offsets_rad
        return EncoderSample(q, ctx.data.qvel[ctx.qvel_adr].copy())


class ForceTorqueSensor:
    """A 6-axis wrist F/T sensor. MuJoCo reports what the wrist exerts on the sensor body; we
    publish the reaction, what the hand (and anything it holds) exerts on the wrist, as a real
    F/T sensor reads, with the realism preset's noise."""

    name = "ft"

    def __init__(
        self,
        spec: ForceTorqueSpec,
        model: mujoco.MjModel,
        rate_hz: float = 0.0,
        delay_s: float = 0.0,
    ) -> None:
        self.rate_hz, self.delay_s = rate_hz, delay_s
        self._force = _addresses(model, spec.force)
        self._torque = _addresses(model, spec.torque)

    def read(self, ctx: SensorContext) -> WrenchSample:
        r, rng = ctx.realism, ctx.rng
        force = -ctx.data.sensordata[self._force]
        torque = -ctx.data.sensordata[self._torque]
        if r.ft_noise_N > 0:
            force = force + rng.normal(0, r.ft_noise_N, 3)
        if r.ft_noise_Nm > 0:
            torque = torque + rng.normal(0, r.ft_noise_Nm, 3)
        return WrenchSample(force, torque)


class TactilePads:
    """Pressure pads of touch-sensor cells [N], with non-negative noise."""

    name = "tactile"

    def __init__(
        self, spec: TactileSpec, model: mujoco.MjModel, rate_hz: float = 0.0, delay_s: float = 0.0
    ) -> None:
        self.rate_hz, self.delay_s = rate_hz, delay_s
        self._cells = {
            pad: np.concatenate([_addresses(model, n) for n in spec.sensor_names(pad)])
            for pad in spec.pads
        }

    def read(self, ctx: SensorContext) -> dict[str, FloatArray]:
        r, rng = ctx.realism, ctx.rng
        out = {}
        for pad, adr in self._cells.items():
            cells = ctx.data.sensordata[adr].copy()
            if r.tactile_noise_N > 0:
                cells = np.maximum(cells + rng.normal(0, r.tactile_noise_N, cells.shape), 0.0)
            out[pad] = cells
        return out


class SensorSet:
    """A robot's sensors by name, sampled at their rates and answered with their delays."""

    def __init__(self, sensors: list[Sensor]) -> None:
        self._sensors: dict[str, Sensor] = {}
        self._history: dict[str, deque[tuple[float, Any]]] = {}
        for s in sensors:
            self.add(s)

    def add(self, sensor: Sensor) -> None:
        if sensor.name in self._sensors:
            raise ConfigurationError(f"a sensor named {sensor.name!r} exists already")
        self._sensors[sensor.name] = sensor
        # Keep just enough samples to answer with the delay (one without a delay); a sensor
        # of rate 0 samples every control period (at most 500 Hz at dt 2 ms).
        rate = sensor.rate_hz if sensor.rate_hz > 0 else 500.0
        n = 1 if sensor.delay_s <= 0 else math.ceil(sensor.delay_s * rate) + 2
        self._history[sensor.name] = deque(maxlen=n)

    def names(self) -> list[str]:
        return list(self._sensors)

    def __contains__(self, name: object) -> bool:
        return name in self._sensors

    def get(self, name: str) -> Sensor:
        if name not in self._sensors:
            raise UnknownNameError("sensor", name, self._sensors)
        return self._sensors[name]

    def read(self, name: str, ctx: SensorContext) -> Any:
        """The sample this sensor reports at the simulation's current time."""
        s = self.get(name)
        hist = self._history[name]
        t = float(ctx.data.time)
        if hist and hist[-1][0] > t:  # the world was reset: time went back
            hist.clear()
        due = not hist or s.rate_hz <= 0 or t - hist[-1][0] >= 1.0 / s.rate_hz - 1e-12
        if due and (not hist or hist[-1][0] != t):
            hist.append((t, s.read(ctx)))
        if s.delay_s <= 0:
            return hist[-1][1]
        for t_k, sample in reversed(hist):
            if t - t_k >= s.delay_s - 1e-12:
                return sample
        return hist[0][1]  # not yet that old: the first sample stands in
