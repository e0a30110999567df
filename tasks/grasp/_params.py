"""The params models of `grasp` and `grasp_and_place`."""

from __future__ import annotations

from typing import Literal, get_args

from pydantic import Field

from robot import BENCH_OBJECTS, BenchObject

from .._params import Finite, Params


class GraspParams(Params):
    object: BenchObject = Field(..., description="which Table I object to grasp")
    approach: Literal["planned", "reactive"] = Field(
        "planned", description="planned: three-layer planner; reactive: envelope + SoT QP"
    )
    localize: Literal["perception", "ground_truth"] = Field(
        "perception", description="where the object pose comes from (ground_truth: tests)"
    )
    servo_hand: bool = Field(
        False,
        description="after the descent, servo the hand the stereo cameras see onto the "
        "pre-grasp position (hand tracking, ARM-S II-C)",
    )


class GraspAndPlaceParams(GraspParams):
    target: str = Field("target_paper", description="a body to place on (default the sheet)")
    target_xy: list[Finite] | None = Field(
        None, min_length=2, max_length=2, description="place at this table point instead [m]"
    )


assert set(get_args(BenchObject)) == set(BENCH_OBJECTS), "keep the object list in step"
