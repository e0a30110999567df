"""The Runtime owns the World and runs its loop thread: the only place bartop starts threads."""

from __future__ import annotations

import logging
import threading

from robot import Pacer, RobotState, World

from .settings import Settings

log = logging.getLogger(__name__)

TICK_PERIOD_S = 0.02  # the behavior tree's 50 Hz, in simulated time


class Runtime:
    """Steps the simulation in `realtime` (paced) or `fast` mode and keeps the latest state."""

    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.world = World(scene=settings.scene, seed=settings.seed, realism=settings.realism)
        self._pacer = Pacer(settings.pacing, settings.rtf)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.latest_state: RobotState = self.world.state()
        self.rtf = 0.0

    def start(self) -> None:
        if self._thread is not None:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._loop, name="bartop-sim", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _loop(self) -> None:
        world = self.world
        self._pacer.start(world.sim_time_s)
        try:
            while not self._stop.is_set():
                world.run_for(TICK_PERIOD_S)
                self.latest_state = world.state()
                self.rtf = self._pacer.achieved_rtf(world.sim_time_s)
                wait = self._pacer.wait_s(world.sim_time_s)
                if wait > 0:
                    self._stop.wait(wait)
        except Exception:
            log.exception("simulation loop stopped by an error")
            raise
