"""Pacing of simulated time against the wall clock: `realtime` (× rtf) or `fast` (unpaced)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from ._errors import ConfigurationError

PACING_MODES = ("realtime", "fast")


@dataclass
class Pacer:
    """Says how long to wait so simulated time runs at `rtf` × wall time; fast mode never waits.

    It measures the achieved real-time factor too. The caller does the waiting (the runtime
    owns threads), so one code path serves both modes.
    """

    mode: str = "realtime"
    rtf: float = 1.0
    _wall0: float = field(default=0.0, init=False)
    _sim0: float = field(default=0.0, init=False)

    def __post_init__(self) -> None:
        if self.mode not in PACING_MODES:
            raise ConfigurationError(
                f"pacing mode must be one of {PACING_MODES}, got {self.mode!r}"
            )
        if not self.rtf > 0:
            raise ConfigurationError(f"rtf must be > 0, got {self.rtf}")

    def start(self, sim_time_s: float) -> None:
        self._wall0, self._sim0 = time.perf_counter(), sim_time_s

    def wait_s(self, sim_time_s: float) -> float:
        """Seconds to wait before stepping past sim_time_s (0 when behind or in fast mode)."""
        if self.mode == "fast":
            return 0.0
        due = self._wall0 + (sim_time_s - self._sim0) / self.rtf
        lag = due - time.perf_counter()
        if lag < -0.25:  # far behind (a long compute): re-anchor instead of racing to catch up
            self.start(sim_time_s)
            return 0.0
        return max(lag, 0.0)

    def achieved_rtf(self, sim_time_s: float) -> float:
        wall = time.perf_counter() - self._wall0
        return (sim_time_s - self._sim0) / wall if wall > 0 else 0.0
