"""Hearing the drill (paper II-D): stereo sound synthesis and drill-speed classification."""

from ._bands import BAND_EDGES_RPM, BAND_RPM, BANDS, CLASSES, GEAR_RATIO, band_rpm_range, speed_band, trigger_to_rpm
from ._errors import AudioError
from ._microphones import COUNTS_PER_PA, SAMPLE_RATE_HZ, SPEED_OF_SOUND_M_S, AudioBlock, Components, Microphones
from ._scene import AudioScene, DrillSource
