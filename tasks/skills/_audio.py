"""Hearing skill: listen to the drill for a window and classify its speed (ARM-S II-D)."""

from __future__ import annotations

from collections.abc import Generator

from behaviors import Behavior
from robot.audio import N_FFT, SAMPLE_RATE_HZ, AudioError, listen

from .._context import TaskContext

WINDOW_S = N_FFT / SAMPLE_RATE_HZ  # one FFT window (0.46 s)


def hear_drill_speed_skill(
    ctx: TaskContext,
    window_s: float = WINDOW_S,
    expect: str | None = None,
    name: str = "hear_drill_speed",
) -> Behavior:
    """Listen for `window_s` of simulated time, then classify the drill's speed band.

    Records `heard_band` and `heard_margin` (the decision DAG's smallest margin) in the result
    and the blackboard; with `expect`, succeeds only when that band is heard (the drill task
    squeezes the trigger until it hears "high"), else fails `wrong_band`.
    """

    def run() -> Generator[None, None, bool]:
        world = ctx.world
        mics = world.microphones
        if mics is None:
            return ctx.fail("no_microphones", f"robot {world.robot_spec.name!r} has no microphones")
        with ctx.phase("perception"):
            start = world.now()
            # Fresh audio only: what the microphones hear from now on, for the whole window.
            mics.read()
            while world.now() - start < window_s + mics.delay_s:
                mics.read()  # stream as time passes, so the geometry follows the robot
                yield
            try:
                hearing = listen(mics, window_s)
            except AudioError as exc:
                return ctx.fail(exc.reason, str(exc))
        ctx.result.update(heard_band=hearing.band, heard_margin=float(hearing.margin))
        ctx.blackboard["heard_band"] = hearing.band
        if expect is not None and hearing.band != expect:
            return ctx.fail(
                "wrong_band", f"heard the drill at {hearing.band} speed, expected {expect}"
            )
        return True

    return Behavior(run, name=name)
