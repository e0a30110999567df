"""Drill speed bands and the trigger-travel → chuck-speed map the drill fixture drives.

Speeds are chuck (output shaft) speeds in rpm. The motor turns `GEAR_RATIO` times faster, so
its fundamental is ``rpm * GEAR_RATIO / 60`` Hz (65–470 Hz over the running range).

======  ===================  =========================  ==========================
band    chuck speed [rpm]    trigger travel (nominal)   motor fundamental [Hz]
======  ===================  =========================  ==========================
off     < 150                < 0.10 (switch dead zone)  —
low     150 – 900            0.10 – 0.38                32 – 195
medium  900 – 1600           0.38 – 0.71                195 – 347
high    ≥ 1600               ≥ 0.71 (full: ≥ 0.90)      347 – 470
======  ===================  =========================  ==========================

The classifier knows three classes (low, medium, high), as the paper discretises; "off" is
what `speed_band` calls a stopped drill. The band is that of the *actual* speed, so a bit that
bites (load) can pull a speed near a band edge into the band below. A full trigger gives the
episode's no-load speed (1850–2150 rpm), which stays ≥ 1600 rpm under full load.
"""

from __future__ import annotations

from .._errors import UnknownNameError
from ._errors import AudioError

CLASSES: tuple[str, ...] = ("low", "medium", "high")
BANDS: tuple[str, ...] = ("off", *CLASSES)
GEAR_RATIO = 13.0  # motor revolutions per chuck revolution (one planetary stage + pinion)
NOMINAL_MAX_RPM = 2000.0  # no-load chuck speed at full trigger; per episode ×U(0.925, 1.075)
MIN_RUN_RPM = 300.0  # speed just past the trigger's dead zone
TRIGGER_DEAD_ZONE = 0.10  # travel fraction before the switch closes
TRIGGER_FULL = 0.90  # travel fraction at which the speed saturates
# Lower rpm edge of each band (upper edge: the next band's lower edge).
BAND_EDGES_RPM: dict[str, float] = {"off": 0.0, "low": 150.0, "medium": 900.0, "high": 1600.0}
# Representative speeds (band interiors, reachable in every episode): what set_band uses.
BAND_RPM: dict[str, float] = {"off": 0.0, "low": 600.0, "medium": 1250.0, "high": 1900.0}


def speed_band(rpm: float) -> str:
    """The band of a chuck speed [rpm]."""
    if not rpm >= 0.0:
        raise AudioError("bad_input", f"chuck speed must be a finite rpm ≥ 0, got {rpm!r}")
    band = "off"
    for name in BANDS:
        if rpm >= BAND_EDGES_RPM[name]:
            band = name
    return band


def band_rpm_range(band: str, max_rpm: float = NOMINAL_MAX_RPM) -> tuple[float, float]:
    """[lo, hi) chuck speeds of a band; the high band ends at the drill's no-load speed."""
    if band not in BAND_EDGES_RPM:
        raise UnknownNameError("speed band", band, BANDS)
    i = BANDS.index(band)
    lo = BAND_EDGES_RPM[band]
    hi = BAND_EDGES_RPM[BANDS[i + 1]] if i + 1 < len(BANDS) else max_rpm
    return lo, hi


def trigger_to_rpm(travel: float, max_rpm: float = NOMINAL_MAX_RPM) -> float:
    """No-load chuck speed [rpm] for a trigger travel fraction in [0, 1].

    Off inside the dead zone, then linear from MIN_RUN_RPM to `max_rpm` at TRIGGER_FULL, flat
    beyond (a variable-speed switch: a resistor track, then the bypass contact).
    """
    if not 0.0 <= travel <= 1.0:
        raise AudioError("bad_input", f"trigger travel must be in [0, 1], got {travel!r}")
    if travel < TRIGGER_DEAD_ZONE:
        return 0.0
    frac = min(1.0, (travel - TRIGGER_DEAD_ZONE) / (TRIGGER_FULL - TRIGGER_DEAD_ZONE))
    return MIN_RUN_RPM + (max_rpm - MIN_RUN_RPM) * frac
