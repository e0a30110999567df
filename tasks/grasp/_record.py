"""What one grasp (or grasp-and-place) run shares between its leaves: the typed record."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robot import World
from robot.manipulation import GraspStrategy, HandCommand
from robot.planning import ResolvedRate, arm_chain

from .._context import TaskContext

Pose = np.ndarray  # 4×4 homogeneous transform
Candidate = tuple[Pose, Pose]  # (T_pre, T_grasp)


@dataclass
class GraspRecord:
    """Filled in as the tree runs, in this order (None/NaN: not reached yet)."""

    z0_m: float = float("nan")  # the object's true height when the task started
    t0_s: float = 0.0  # simulated time the task started
    target_xy: np.ndarray | None = None  # where to place (grasp_and_place)
    loc_err_m: float = 0.0  # localised vs true object position
    candidates: list[Candidate] = field(default_factory=list)  # best first
    T_pre: Pose | None = None  # the chosen pre-grasp tool pose
    T_grasp: Pose | None = None  # where the grasp primitive should end up
    # Reactive approach: the column the envelope is built on, whether it clears the object's
    # top, and its IK solution on the natural branch (the posture the lowest level pulls to).
    T_column: Pose | None = None
    column_clear: bool = False
    q_column: np.ndarray | None = None
    free_f_z_N: float | None = None  # the free hand's F/T baseline, measured by the landing
    z_grasp_m: float = float("nan")  # tool height once the fingers closed
    hand_dist_m: float | None = None  # carry: hand-object distance at its start
    carry_from: np.ndarray | None = None  # carry: where the tool started
    rest_z_m: float = float("nan")  # retreat: the object's height after release

    def pre(self) -> Pose:
        assert self.T_pre is not None, "the pre-grasp pose is chosen by plan_grasp"
        return self.T_pre

    def grasp(self) -> Pose:
        assert self.T_grasp is not None, "the grasp pose is chosen by plan_grasp"
        return self.T_grasp


@dataclass
class GraspRun:
    """The handles every grasp leaf works with: the task context, the object and its strategy,
    the hand commands, and the record."""

    ctx: TaskContext
    obj: str
    strategy: GraspStrategy
    rec: GraspRecord = field(default_factory=GraspRecord)

    @property
    def world(self) -> World:
        return self.ctx.world

    @property
    def hand_open(self) -> HandCommand:
        st = self.strategy
        return HandCommand(np.array(st.pre_close_rad), st.spread_rad, st.torque_scale)

    @property
    def hand_closed(self) -> HandCommand:
        st = self.strategy
        return HandCommand(np.array(st.prox_max_rad), st.spread_rad, st.torque_scale)

    def rr(self) -> ResolvedRate:
        return ResolvedRate(arm_chain(self.world))

    def object_height_m(self) -> float:
        for o in self.world.objects_info():
            if o.name == self.obj:
                return float(o.size_m[2])
        return 0.0

    @property
    def label(self) -> str:
        """The object's name as an announcement says it."""
        return self.obj.replace("_", " ")
