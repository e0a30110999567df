"""Task `home`: move the arm to its home pose, opening the hand on the way."""

from __future__ import annotations

from pydantic import Field

from behaviors import Node

from ._catalog import Task
from ._context import TaskContext
from ._params import Params
from .skills import hand_skill, move_joints_skill


class HomeParams(Params):
    open_hand: bool = Field(True, description="open the fingers on the way")


def build(p: HomeParams, ctx: TaskContext) -> Node:
    move = move_joints_skill(ctx, ctx.world.home_configuration(), "move_home")
    return move * hand_skill(ctx, 0.0, 0.0, "open_hand") if p.open_hand else move


TASK = Task(
    "home",
    "Home",
    "Move the arm to its home pose and open the hand.",
    HomeParams,
    build,
    requires=frozenset({"arm", "hand"}),
)
