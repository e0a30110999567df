"""AudioScene: what sounds in the scene this episode and its commanded state (drill speed, load).

The scene is plain state that a World-level sensor can hold: the drill's position [m, world
frame], commanded no-load chuck speed [rpm] and load, the SNR knob, and the per-episode
constants of every source, drawn from one seed. Rendering state (phases, filters, delay lines)
lives in the `Microphones` that listen to it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._errors import UnknownNameError
from ._bands import BAND_RPM, BANDS, speed_band, trigger_to_rpm
from ._errors import AudioError
from ._sources import DrillParams, FloatArray, JointMotorParams, RoomParams


def _position(p: object, what: str) -> FloatArray:
    a = np.asarray(p, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise AudioError("bad_input", f"{what} must be a finite (3,) position in metres, got {p!r}")
    return a.copy()


@dataclass
class DrillSource:
    """The drill as a sound source. Set its state through the methods (they validate)."""

    params: DrillParams
    position_m: FloatArray = field(default_factory=lambda: np.zeros(3))
    rpm: float = 0.0  # commanded no-load chuck speed
    load: float = 0.0  # 0 free-running … 1 the bit fully biting

    def set_rpm(self, rpm: float) -> None:
        if not (np.isfinite(rpm) and 0.0 <= rpm <= 1.2 * self.params.max_rpm):
            raise AudioError(
                "bad_input",
                f"drill speed must be in [0, {1.2 * self.params.max_rpm:.0f}] rpm, got {rpm!r}",
            )
        self.rpm = float(rpm)

    def set_band(self, band: str) -> None:
        """Command a representative speed of a band ("off", "low", "medium", "high")."""
        if band not in BAND_RPM:
            raise UnknownNameError("speed band", band, BANDS)
        self.rpm = min(BAND_RPM[band], self.params.max_rpm)

    def set_trigger(self, travel: float) -> None:
        """Command the speed a trigger travel fraction in [0, 1] gives (see `trigger_to_rpm`)."""
        self.rpm = trigger_to_rpm(travel, self.params.max_rpm)

    def set_load(self, load: float) -> None:
        if not (np.isfinite(load) and 0.0 <= load <= 1.0):
            raise AudioError("bad_input", f"drill load must be in [0, 1], got {load!r}")
        self.load = float(load)

    def set_position(self, position_m: object) -> None:
        self.position_m = _position(position_m, "drill position")

    @property
    def loaded_rpm(self) -> float:
        """The steady chuck speed under the current load (what a listener should hear)."""
        return self.rpm * (1.0 - self.params.droop * self.load)

    @property
    def band(self) -> str:
        """Ground-truth band of the steady loaded speed."""
        return speed_band(self.loaded_rpm)


@dataclass
class AudioScene:
    """The sound sources of one episode and the SNR knob.

    `snr_db` None: physical levels (drill ~84–92 dB SPL at 1 m, room 35–50 dB SPL, joint motors
    ~50–58 dB SPL at 1 m and 1 rad/s). A number: everything that is not the drill (joint
    motors, room, microphone self-noise) is scaled so that the drill's signal power over the
    power of everything else, both measured at the microphones (mean over the two channels),
    is `snr_db` decibels. The scale follows a running power estimate (time constant
    `Microphones.SNR_TAU_S`); while the drill is silent it holds its last value.
    """

    seed: int
    drill: DrillSource | None
    motors: JointMotorParams
    room: RoomParams
    snr_db: float | None = None
    drill_params: DrillParams | None = None  # this episode's drill, placed or not

    def place_drill(self, position_m: object) -> DrillSource:
        """Put this episode's drill (stopped) at a world position [m], or move it there."""
        if self.drill is None:
            if self.drill_params is None:
                raise AudioError("bad_input", "this audio scene has no drill to place")
            self.drill = DrillSource(self.drill_params, _position(position_m, "drill position"))
        else:
            self.drill.set_position(position_m)
        return self.drill

    @classmethod
    def episode(
        cls,
        seed: int,
        drill_position_m: object | None = None,
        snr_db: float | None = None,
    ) -> AudioScene:
        """Draw one episode's sources from `seed`; a drill (stopped) only if it has a position."""
        if not (isinstance(seed, int | np.integer) and 0 <= int(seed) < 2**63):
            raise AudioError("bad_input", f"seed must be an integer in [0, 2**63), got {seed!r}")
        rng = np.random.default_rng([int(seed), 0x5011D])
        drill_p, motors, room = (
            DrillParams.draw(rng),
            JointMotorParams.draw(rng),
            RoomParams.draw(rng),
        )
        drill = None
        if drill_position_m is not None:
            drill = DrillSource(drill_p, _position(drill_position_m, "drill position"))
        scene = cls(int(seed), drill, motors, room, drill_params=drill_p)
        scene.set_snr_db(snr_db)
        return scene

    def set_snr_db(self, snr_db: float | None) -> None:
        if snr_db is not None and not (np.isfinite(snr_db) and -40.0 <= snr_db <= 80.0):
            raise AudioError("bad_input", f"snr_db must be None or in [-40, 80] dB, got {snr_db!r}")
        self.snr_db = None if snr_db is None else float(snr_db)
