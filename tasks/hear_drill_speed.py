"""Task `hear_drill_speed`: listen to the drill and say its speed band (ARM-S II-D, Fig. 6).

Failure reasons: `no_microphones` (the robot has none), `wrong_band` (with `expect`: another
band was heard), `short_window` / `not_enough_audio` (the window can't hold one FFT window).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from behaviors import Announce, Node

from ._catalog import Task
from ._context import TaskContext
from ._params import Finite, Params
from .skills import hear_drill_speed_skill
from .skills._audio import WINDOW_S


class HearDrillSpeedParams(Params):
    window_s: Finite = Field(
        WINDOW_S, ge=WINDOW_S, le=5.0, description="how long to listen [s] (one FFT window or more)"
    )
    expect: Literal["low", "medium", "high"] | None = Field(
        None, description="succeed only when this band is heard"
    )


def build(p: HearDrillSpeedParams, ctx: TaskContext) -> Node:
    return Announce(hear_drill_speed_skill(ctx, p.window_s, p.expect), "listening to the drill")


TASK = Task(
    "hear_drill_speed",
    "Hear the drill's speed",
    "Listen with the neck's microphones and classify the drill's speed band (low, medium, "
    "high) with pairwise SVMs combined by a decision DAG.",
    HearDrillSpeedParams,
    build,
    requires=frozenset({"microphones"}),
)
