"""The Runtime owns the World, the job queue and the event hub, and runs the simulation loop
thread: the only place bartop starts threads.

Loop order, every 20 ms of simulated time: (1) in fast mode, wait while a worker leaf computes
(simulated time stands still for it); (2) step physics and control; (3) tick the running job's
behavior tree; (4) let the recorder take what is due (30 Hz of simulated time; it never waits);
(5) publish the robot state (at most 30 Hz of wall time); (6) pace to the wall clock in
realtime mode.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from typing import Any

from console import ConsoleScene
from robot import Pacer, RobotError, World
from robot.audio import audio_event

from .auth import Authenticator
from .base_feed import BASE_PERIOD_S, BaseFeed, MapCache
from .console_feed import ConsoleFeeder
from .events import EventHub
from .jobs import JobError, JobManager
from .recording import Recorder
from .settings import Settings
from .store import Store
from .viser_guard import build_guarded, new_secret

log = logging.getLogger(__name__)

TICK_PERIOD_S = 0.02  # the behavior tree's 50 Hz, in simulated time
STATE_PERIOD_S = 1.0 / 30.0  # state events, in wall time
AUDIO_PERIOD_S = 0.25  # audio events (spectrum and drill class), in wall time, while watched
AUDIO_WINDOW_S = 0.5  # the audio each event summarises
STOP_BUDGET_S = 5.0  # wall time the loop threads get to finish on stop, all together


def published_state(world: World) -> dict[str, Any]:
    """The robot's published state (GET /api/robot and the `state` event's data): RobotState
    plus `fixtures`, each scene fixture's ground truth by name (empty for a scene without).
    Read under the World's lock in one go, so the fixtures and the joints agree in time."""
    with world.lock:
        state = world.state()
        fixtures = {name: world.fixture_state(name) for name in world.fixtures}
    return {**state.to_dict(), "fixtures": fixtures}


class Runtime:
    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.store = Store(settings.data_dir)
        unclean = self.store.get_flag("clean_shutdown", "1") == "0"
        interrupted = self.store.interrupt_running()
        if interrupted:
            log.warning("jobs %s were interrupted by the last stop", interrupted)
        self.store.set_flag("clean_shutdown", "0")
        self.auth = Authenticator(self.store, settings.token)
        self.world = World(scene=settings.scene, seed=settings.seed, realism=settings.realism)
        self.hub = EventHub()
        self.recorder: Recorder | None = None
        if settings.record:
            self.recorder = Recorder(
                self.world,
                settings.data_dir / "jobs",
                cap_bytes=settings.recordings_cap_mb * 1024 * 1024,
                cameras=None if settings.record_frames else (),
                point_cloud=settings.record_frames,
            )
            self.hub.add_tap(self.recorder.observe)
        self.jobs = JobManager(self.store, self.world, self.hub.publish, queue_paused=unclean)
        if self.store.get_flag("estop", "0") == "1":
            self.world.estop()  # the latch survives restarts until someone releases it
        self.console: ConsoleScene | None = None
        # Per run: the relay proves itself to viser with it; nobody else ever sees it.
        self.viser_secret = new_secret()
        if settings.console:
            world = self.world
            self.console = build_guarded(
                lambda: ConsoleScene(
                    world.geom_specs(),
                    world.body_names(),
                    host="127.0.0.1",
                    port=settings.viser_port,
                ),
                self.viser_secret,
            )
        self._pacer = Pacer(settings.pacing, settings.rtf)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._console_thread: threading.Thread | None = None
        self._watchdog_thread: threading.Thread | None = None
        self.watchdog_trips = 0
        self.rtf = 0.0  # achieved real-time factor over the last ~2 s
        self._rtf_window: deque[tuple[float, float]] = deque(maxlen=60)
        self._next_state_wall = 0.0
        self._next_audio_wall = 0.0
        self._next_base_wall = 0.0
        self.base_feed = BaseFeed()  # `base` events and GET /api/base
        self.map_cache = MapCache()  # GET /api/map
        self.error: str | None = None

    # -- lifecycle ------------------------------------------------------------------------------
    def start(self) -> None:
        if self._thread is not None:
            return
        self._stop.clear()
        if self.recorder is not None:
            self.recorder.start()
        self._thread = threading.Thread(target=self._loop, name="bartop-sim", daemon=True)
        self._thread.start()
        if self.console is not None:
            self._console_thread = threading.Thread(
                target=self._console_loop, name="bartop-console", daemon=True
            )
            self._console_thread.start()
        if self.settings.watchdog_budget_s() > 0:
            self._watchdog_thread = threading.Thread(
                target=self._watchdog_loop, name="bartop-watchdog", daemon=True
            )
            self._watchdog_thread.start()

    def stop(self) -> None:
        """Stop the loops, interrupt the running job, close the store. Bounded: the threads
        share one STOP_BUDGET_S. One still busy past it (a leaf stuck in its tick, a slow
        drawing step) is named in the log and dies with the process (daemon); the store is
        then left as after a crash, so the next start marks the job interrupted and holds the
        queue, rather than this stop waiting on a lock that thread holds."""
        self._stop.set()
        deadline = time.monotonic() + STOP_BUDGET_S
        stuck: list[str] = []
        for attr in ("_watchdog_thread", "_thread", "_console_thread"):
            thread: threading.Thread | None = getattr(self, attr)
            if thread is None:
                continue
            thread.join(timeout=max(0.0, deadline - time.monotonic()))
            if thread.is_alive():
                stuck.append(thread.name)
            setattr(self, attr, None)
        if stuck:
            log.error(
                "stop: threads %s did not finish within %.0f s; the next start will find the "
                "running job interrupted",
                ", ".join(stuck),
                STOP_BUDGET_S,
            )
        if self.console is not None:
            self.console.close()
        if stuck:
            return
        self.jobs.shutdown()
        if self.recorder is not None:  # after the shutdown's `interrupted` event closed the file
            self.recorder.stop(max(0.5, deadline - time.monotonic()))
        self.store.set_flag("clean_shutdown", "1")
        self.store.close()

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _publish_audio(self) -> None:
        """The console's `audio` event: the last half second's spectrum (64 log bands) and the
        drill-speed class with its margin, from the robot's microphones; never raw audio."""
        mics = self.world.microphones
        if mics is None or mics.heard_s() < AUDIO_WINDOW_S:
            return
        self.hub.publish("audio", self.world.now(), audio_event(mics.recent(AUDIO_WINDOW_S)))

    def _loop(self) -> None:
        world, jobs = self.world, self.jobs
        fast = self.settings.pacing == "fast"
        self._pacer.start(world.sim_time_s)
        try:
            while not self._stop.is_set():
                if fast and jobs.waiting_on_workers:
                    jobs.wait_for_workers(0.05)
                    continue
                world.run_for(TICK_PERIOD_S)
                jobs.tick()
                if self.recorder is not None:
                    active = jobs.active
                    self.recorder.sample(
                        None if active is None else active.ctx.blackboard,
                        self._pacer.wait_s(world.sim_time_s),
                    )
                now = time.perf_counter()
                if now >= self._next_state_wall:
                    # A schedule, not a minimum gap: at 50 Hz ticks a 33 ms gap gave 25 Hz.
                    self._next_state_wall = max(
                        self._next_state_wall + STATE_PERIOD_S, now - STATE_PERIOD_S
                    )
                    state = published_state(world)
                    # wall_s lets same-host clients measure delivery latency.
                    self.hub.publish("state", state["t"], {**state, "wall_s": time.time()})
                    self._rtf_window.append((now, world.sim_time_s))
                    w0, s0 = self._rtf_window[0]
                    self.rtf = (world.sim_time_s - s0) / (now - w0) if now > w0 else 0.0
                if now >= self._next_audio_wall and self.hub.clients > 0:
                    self._next_audio_wall = now + AUDIO_PERIOD_S
                    self._publish_audio()
                if now >= self._next_base_wall and self.hub.clients > 0:
                    self._next_base_wall = now + BASE_PERIOD_S
                    base = self.base_feed.event(world, jobs.active)
                    if base is not None:
                        self.hub.publish("base", world.now(), base)
                wait = self._pacer.wait_s(world.sim_time_s)
                if wait > 0:
                    self._stop.wait(wait)
        except Exception as exc:  # keep the API up and say what stopped the robot
            log.exception("simulation loop stopped by an error")
            self.error = f"{type(exc).__name__}: {exc}"

    def _watchdog_loop(self) -> None:
        """Trips once per stuck tick: a tree tick that overruns its wall budget (a leaf that
        blocks the loop thread) gets a protective stop: the arm holds, the job pauses with
        reason `watchdog`, an `executor` event with that reason and an audit entry. Its own
        thread, so it runs while the loop thread is stuck; the API's threads never wait on it."""
        budget_s = self.settings.watchdog_budget_s()
        poll_s = min(0.02, budget_s / 4.0)
        tripped: float | None = None  # the start time of the tick already stopped for
        while not self._stop.wait(poll_s):
            started = self.jobs.tick_started_s
            if started is None or started == tripped:
                continue
            stuck_s = time.perf_counter() - started
            if stuck_s <= budget_s:
                continue
            tripped = started
            self.watchdog_trips += 1
            detail = (
                f"a behavior-tree tick ran {stuck_s * 1e3:.0f} ms of wall time, over its "
                f"{budget_s * 1e3:.0f} ms budget (a leaf is blocking the loop thread): the arm "
                "holds; resume the job once the cause is fixed"
            )
            log.error("watchdog: %s", detail)
            try:
                self.jobs.protective_stop("watchdog", detail)
            except Exception:  # the stop itself failed: say so loudly, keep watching
                log.exception("watchdog: the protective stop failed")

    def _console_loop(self) -> None:
        """Feeds the 3-D scene: body poses at 30 Hz, the depth cloud at 5 Hz, overlays at 2 Hz.
        Its own thread, so drawing never slows the simulation loop's ticks."""
        console = self.console
        assert console is not None
        feeder = ConsoleFeeder(console, self.world, lambda: self.jobs.active)
        period = 1.0 / 30.0
        next_t = time.perf_counter()
        while not self._stop.is_set():
            try:
                feeder.step()
            except Exception:  # a drawing error must never take the robot down
                log.exception("console update failed")
            next_t = max(next_t + period, time.perf_counter() - period)
            self._stop.wait(max(0.0, next_t - time.perf_counter()))

    # -- operator actions that are not job commands ---------------------------------------------
    def estop(self, role: str) -> float:
        """Latch the e-stop; returns the simulated time it took effect."""
        self.world.estop()
        t = self.world.now()
        self.store.set_flag("estop", "1")
        self.jobs.on_estop()
        self.store.audit(role, "estop", "robot")
        self.hub.publish("estop", t, {"estop": True})
        return t

    def release(self, role: str) -> float:
        self.world.release()
        t = self.world.now()
        self.store.set_flag("estop", "0")
        self.store.audit(role, "release", "robot")
        self.hub.publish("estop", t, {"estop": False})
        return t

    def reset_scene(self, scene: str, seed: int, role: str) -> None:
        with self.jobs.lock:
            if self.jobs.active is not None:
                raise JobError(
                    409,
                    f"job {self.jobs.active.id} is running: cancel it or wait "
                    "before resetting the scene",
                )
            try:
                self.world.reset(scene=scene, seed=seed)
            except RobotError as exc:
                raise JobError(422, str(exc)) from None
            if self.store.get_flag("estop", "0") == "1":
                self.world.estop()
            self.store.audit(role, "scene_reset", "scene", {"scene": scene, "seed": seed})

    def scene(self) -> dict[str, Any]:
        return {
            "scene": self.world.scene,
            "seed": self.world.seed,
            "objects": [o.to_dict() for o in self.world.objects_info()],
        }
