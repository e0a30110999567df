"""What every task's params model shares: strictness and the bounded number types."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

Finite = Annotated[float, Field(allow_inf_nan=False)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
# Reachable-workspace box around the robot [m]: anything else is a typo, not a target.
WORKSPACE_M = 2.0


class Params(BaseModel):
    """Task parameters are strict: no coercion (false is not a number), no unknown fields."""

    model_config = ConfigDict(strict=True, extra="forbid")


def in_workspace(p: list[float]) -> list[float]:
    if max(abs(c) for c in p) > WORKSPACE_M:
        raise ValueError(f"point {p} is outside the ±{WORKSPACE_M} m workspace around the robot")
    return p
