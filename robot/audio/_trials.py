"""Labelled simulated trials: one drill window per trial, for training, tests and the benchmark.

A trial draws (from its seed) an episode's sources, a drill position on the bench table, a
head pose near the ARM-S neck's, a loaded chuck speed inside a band (away from its edges by
EDGE_GUARD: the label of a speed on an edge is a coin toss), a load (half the trials free-running),
robot motion (half the trials with the joints moving), and renders a lead-in then one window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._bands import BAND_EDGES_RPM, CLASSES, MIN_RUN_RPM, band_rpm_range
from ._features import N_FFT
from ._microphones import SAMPLE_RATE_HZ, Microphones
from ._scene import AudioScene
from ._sources import JOINT_GROUPS, N_JOINTS

EDGE_GUARD = 0.03  # fractional distance kept from band edges
LEAD_IN_S = 0.05  # rendered and dropped: fills the delay lines and the SNR estimate
MIC_HALF_BASELINE_M = 0.115  # the neck's mic sites are ±0.115 m along the head's y axis
HEAD_M = np.array([-0.19, 0.0, 1.72])  # head centre at the neck's zero pose (bench scene)


@dataclass(frozen=True)
class Trial:
    seed: int
    band: str
    snr_db: float | None
    loaded_rpm: float
    samples: NDArray[np.int16]  # (N_FFT, 2)


def trial_seed(master: int, index: int) -> int:
    """A trial's 63-bit seed from a master seed (hashed, never truncated)."""
    return int(
        np.random.SeedSequence([master, index]).generate_state(2, np.uint32).view(np.uint64)[0] >> 1
    )


def render_trial(seed: int, band: str, snr_db: float | None) -> Trial:
    """One labelled window of `band` at `snr_db` (None: physical levels)."""
    rng = np.random.default_rng([seed, 0x7121A1])
    scene = AudioScene.episode(
        seed,
        drill_position_m=[rng.uniform(0.3, 0.9), rng.uniform(-0.5, 0.5), rng.uniform(0.76, 0.95)],
        snr_db=snr_db,
    )
    drill = scene.drill
    assert drill is not None
    load = 0.0 if rng.random() < 0.5 else rng.uniform(0.0, 1.0)
    keep = 1.0 - drill.params.droop * load
    lo, hi = band_rpm_range(band, drill.params.max_rpm * keep)
    lo = max(lo, MIN_RUN_RPM * keep, BAND_EDGES_RPM["low"]) * (1 + EDGE_GUARD)
    hi = hi * (1 - EDGE_GUARD) if band != CLASSES[-1] else hi
    loaded = rng.uniform(lo, hi)
    drill.set_rpm(loaded / keep)
    drill.set_load(load)
    yaw = rng.uniform(-0.8, 0.8)
    centre = HEAD_M + rng.uniform(-0.05, 0.05, 3)
    left = np.array([-np.sin(yaw), np.cos(yaw), 0.0]) * MIC_HALF_BASELINE_M
    mics_m = np.stack([centre + left, centre - left])
    qd = None
    motors = None
    if rng.random() < 0.5:
        qd = rng.normal(0.0, 0.4, N_JOINTS) * (rng.random(N_JOINTS) < 0.5)
        motors = centre + rng.uniform(-0.6, 0.6, (len(JOINT_GROUPS), 3))
        motors[-1] = centre  # the neck's servos sit under the microphones
    mics = Microphones(scene, delay_s=0.0)
    mics.read(LEAD_IN_S, mics_m, qd, motors)
    block = mics.read(LEAD_IN_S + N_FFT / SAMPLE_RATE_HZ + 1e-9, mics_m, qd, motors)
    return Trial(seed, band, snr_db, loaded, block.samples[-N_FFT:])


def trials(master: int, n: int, snrs_db: tuple[float | None, ...]) -> list[Trial]:
    """n trials cycling through the classes and the SNRs, seeds hashed from `master`."""
    out = []
    for i in range(n):
        band = CLASSES[i % len(CLASSES)]
        snr = snrs_db[(i // len(CLASSES)) % len(snrs_db)]
        out.append(render_trial(trial_seed(master, i), band, snr))
    return out
