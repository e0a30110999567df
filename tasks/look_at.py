"""Task `look_at`: pan and tilt the neck to centre a world point in a camera."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, field_validator

from behaviors import Node

from ._catalog import Task
from ._context import TaskContext
from ._params import Params, Vec3, in_workspace
from .skills import look_at_skill


class LookAtParams(Params):
    point: Vec3 = Field(..., description="world point to centre in the camera [m]")
    camera: Literal["tof", "head_rgb", "stereo_left", "stereo_right"] = "tof"

    @field_validator("point")
    @classmethod
    def _point(cls, p: list[float]) -> list[float]:
        return in_workspace(p)


def build(p: LookAtParams, ctx: TaskContext) -> Node:
    return look_at_skill(ctx, np.array(p.point), p.camera)


TASK = Task(
    "look_at",
    "Look at",
    "Pan and tilt the neck to centre a world point in a camera.",
    LookAtParams,
    build,
    requires=frozenset({"neck", "camera"}),
)
