"""Hearing the drill (paper II-D): stereo sound synthesis and drill-speed classification.

Synthesis: an `AudioScene` (the episode's sources: the drill at a speed and load and position,
the robot's joint motors, the room; the SNR knob) heard by `Microphones`, a streaming 44.1 kHz
int16 stereo sensor (`read` → `AudioBlock`). `WorldMicrophones` reads the geometry (the neck's
``mic_left``/``mic_right`` sites, joint velocities, the clock) from a World.

Classification: `features` (documented in _features.py), a `DrillSpeedModel` of pairwise RBF
SVMs combined by a decision DAG (`ddag`) or one-vs-one voting (`ovo`), the shipped model
(`load_model`, `default_model`), `classify` a block, `listen` to a world. Speed bands and the
trigger map: _bands.py. Errors: `AudioError` with a `reason`.
"""

from ._bands import (
    BAND_EDGES_RPM,
    BAND_RPM,
    BANDS,
    CLASSES,
    GEAR_RATIO,
    MIN_RUN_RPM,
    NOMINAL_MAX_RPM,
    band_rpm_range,
    speed_band,
    trigger_to_rpm,
)
from ._classifier import (
    MODEL_FILE,
    MODEL_FORMAT,
    MODEL_VERSION,
    BinarySVM,
    DagDecision,
    DrillSpeedModel,
    Hearing,
    OvoDecision,
    classify,
    default_model,
    load_model,
    parse_model,
)
from ._errors import AudioError
from ._features import FEATURE_NAMES, N_FFT, features, harmonic_peak_hz
from ._listen import MIC_SITES, WorldMicrophones, audio_event, listen
from ._microphones import (
    COUNTS_PER_PA,
    SAMPLE_RATE_HZ,
    SPEED_OF_SOUND_M_S,
    AudioBlock,
    Components,
    Microphones,
)
from ._scene import AudioScene, DrillSource
from ._sources import JOINT_GROUPS, DrillParams, JointMotorParams, RoomParams
from ._trials import Trial, render_trial, trial_seed, trials

__all__ = [
    "BANDS",
    "BAND_EDGES_RPM",
    "BAND_RPM",
    "CLASSES",
    "COUNTS_PER_PA",
    "FEATURE_NAMES",
    "GEAR_RATIO",
    "JOINT_GROUPS",
    "MIC_SITES",
    "MIN_RUN_RPM",
    "MODEL_FILE",
    "MODEL_FORMAT",
    "MODEL_VERSION",
    "NOMINAL_MAX_RPM",
    "N_FFT",
    "SAMPLE_RATE_HZ",
    "SPEED_OF_SOUND_M_S",
    "AudioBlock",
    "AudioError",
    "AudioScene",
    "BinarySVM",
    "Components",
    "DagDecision",
    "DrillParams",
    "DrillSource",
    "DrillSpeedModel",
    "Hearing",
    "JointMotorParams",
    "Microphones",
    "OvoDecision",
    "RoomParams",
    "Trial",
    "WorldMicrophones",
    "audio_event",
    "band_rpm_range",
    "classify",
    "default_model",
    "features",
    "harmonic_peak_hz",
    "listen",
    "load_model",
    "parse_model",
    "render_trial",
    "speed_band",
    "trial_seed",
    "trials",
    "trigger_to_rpm",
]
