"""The safety layer's configuration: field sizing, braking, resume timing, arm limits.

Every number is a constant of the (simulated) certified safety function, not a tuning knob of
navigation; each one says where it comes from. A bad value raises `SafetyConfigError` naming
the field and what was expected, before anything is built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from .._errors import ConfigurationError


class SafetyConfigError(ConfigurationError):
    """A safety configuration value out of its range (names the field and the range)."""


@dataclass(frozen=True)
class SafetyConfig:
    """EN 1525-style vehicle fields and ISO/TS 15066-style arm limits (SI units).

    Protective field length along the swept path = stopping distance + margin, with the
    stopping distance s(v) = v * reaction_s + v² / (2 * brake_decel_m_s2): the distance the
    vehicle covers from the moment an intrusion happens (one scan period to see it, the brake
    latency to act) until braking at `brake_decel_m_s2` ends. The warning field adds
    `warning_time_s` of travel and `warning_extra_m` ahead of it.
    """

    # -- scanners -------------------------------------------------------------------------------
    scan_rate_hz: float = 25.0  # a safety laser scanner's ~40 ms scan cycle
    brake_latency_s: float = 0.06  # decision to brake torque: relay + drive controller
    scanner_height_m: float = 0.2  # over floor-standing pallets (0.144 m), under a person's knee
    scanner_fov_deg: float = 270.0  # each of two scanners at diagonal corners: 360° around
    scanner_rays: int = 136  # 2° steps: a person (0.45 m) at 6 m still spans two beams
    scanner_range_m: float = 10.0
    # -- braking and fields ----------------------------------------------------------------------
    # A protective stop brakes harder than the drive's service acceleration (0.8 m/s²): 1.5
    # m/s² is a usual emergency deceleration of an electric truck on a dry floor.
    brake_decel_m_s2: float = 1.5
    margin_m: float = 0.06  # protective field beyond the stopping distance (scanner tolerance)
    lateral_margin_m: float = 0.1  # protective field beside the vehicle's contour
    warning_time_s: float = 1.0  # the warning field reaches a second of travel further ...
    warning_extra_m: float = 0.3  # ... and this much more
    warning_lateral_m: float = 0.3
    warning_speed_m_s: float = 0.3  # the speed cap while the warning field is occupied
    clear_time_s: float = 1.0  # a field must stay clear this long before its limit lifts
    # -- people and the arm (ISO/TS 15066-style speed and separation / power and force) ------
    person_radius_m: float = 2.0  # a person this close to the arm's base limits the arm
    static_tolerance_m: float = 0.15  # a return this close to a mapped rack or wall is the map
    arm_speed_scale: float = 0.3  # joint speed limits scaled by this while a person is near
    # ISO 10218-1's reduced speed for collaborative operation: 250 mm/s at the tool.
    tcp_speed_max_m_s: float = 0.25
    # ISO/TS 15066 Table A.2: 140 N quasi-static contact force for the hand and fingers (the
    # lowest limit of the body regions a gripper at working height can meet, the face aside).
    tcp_force_max_N: float = 140.0
    arm_scale_rate_1_s: float = 2.0  # how fast the arm's speed scale ramps between limits
    # -- the vest camera (APPLE II-B's human detection), run by the World as a people monitor --
    # Frames per simulated second (0: off). One frame (51k rays, blobs, the Kalman tracker)
    # costs ~0.1 s of wall time here, so the rate is what fast mode pays per simulated second;
    # 2 Hz (bench/safety.py --monitor-cost) keeps a tracked walker within 0.8 m of its
    # reported place between frames, and the reported tracks are extrapolated by their
    # velocity up to the next frame.
    camera_rate_hz: float = 2.0

    def __post_init__(self) -> None:
        ranges: dict[str, tuple[float, float]] = {
            "scan_rate_hz": (1.0, 500.0),
            "brake_latency_s": (0.0, 1.0),
            "scanner_height_m": (0.01, 2.0),
            "scanner_fov_deg": (10.0, 360.0),
            "scanner_rays": (3, 3600),
            "scanner_range_m": (0.5, 50.0),
            "brake_decel_m_s2": (0.1, 10.0),
            "margin_m": (0.0, 2.0),
            "lateral_margin_m": (0.0, 2.0),
            "warning_time_s": (0.0, 10.0),
            "warning_extra_m": (0.0, 5.0),
            "warning_lateral_m": (0.0, 5.0),
            "warning_speed_m_s": (0.0, 5.0),
            "clear_time_s": (0.0, 60.0),
            "person_radius_m": (0.0, 20.0),
            "static_tolerance_m": (0.0, 1.0),
            "arm_speed_scale": (0.01, 1.0),
            "tcp_speed_max_m_s": (0.01, 5.0),
            "tcp_force_max_N": (1.0, 1000.0),
            "arm_scale_rate_1_s": (0.1, 100.0),
            "camera_rate_hz": (0.0, 30.0),
        }
        for f in fields(self):
            v = getattr(self, f.name)
            lo, hi = ranges[f.name]
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise SafetyConfigError(f"safety {f.name} must be a number, got {v!r}")
            if f.name == "scanner_rays" and not isinstance(v, int):
                raise SafetyConfigError(f"safety scanner_rays must be an integer, got {v!r}")
            if not (math.isfinite(v) and lo <= v <= hi):
                raise SafetyConfigError(f"safety {f.name} must be in [{lo}, {hi}], got {v!r}")
        if self.warning_lateral_m < self.lateral_margin_m:
            raise SafetyConfigError(
                "safety warning_lateral_m must be >= lateral_margin_m (the warning field "
                f"contains the protective one), got {self.warning_lateral_m} < "
                f"{self.lateral_margin_m}"
            )

    @property
    def reaction_s(self) -> float:
        """Intrusion to braking: one scan period to see it, then the brake latency."""
        return 1.0 / self.scan_rate_hz + self.brake_latency_s

    def stopping_distance_m(self, speed_m_s: float) -> float:
        """Distance covered from an intrusion until standstill at `speed_m_s` [m]."""
        v = abs(float(speed_m_s))
        return v * self.reaction_s + v * v / (2.0 * self.brake_decel_m_s2)

    def protective_length_m(self, speed_m_s: float) -> float:
        return self.stopping_distance_m(speed_m_s) + self.margin_m

    def warning_length_m(self, speed_m_s: float) -> float:
        v = abs(float(speed_m_s))
        return self.protective_length_m(v) + v * self.warning_time_s + self.warning_extra_m


DEFAULT_SAFETY = SafetyConfig()
