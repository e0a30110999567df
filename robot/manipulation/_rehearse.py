"""Kinematic dry runs of straight tool moves: will the arm follow them from a configuration?

An IK solution for a move's start and one for its end do not make the move possible: the
resolved-rate servo that drives a guarded move follows the tool's line from where the arm is,
and the arm's redundancy takes it where its null-space drift goes. Started near a wrist limit,
the drill's capture ran joint 5 into its stop halfway to the grip; the hand then turned off
its line and finger 2 landed on the grip instead of the battery. `rehearse_moves` runs the
same resolved-rate law on the arm's kinematics alone (no physics, no contacts) along the
moves, so a task can pick, of several IK solutions, one from which its moves stay clear of the
limits, before it commits the arm.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from numpy.typing import NDArray

from .._ik import pose_error
from .._spatial import FloatArray
from ..planning import Planner, ResolvedRate, ik_solutions
from ._candidates import natural_ik

if TYPE_CHECKING:
    from .._world import World

CLEARANCE_M = (
    0.01  # the arm kept this far from the scene at a chosen configuration and along its moves
)


@dataclass(frozen=True)
class Rehearsal:
    """The outcome of a dry run: the smallest distance of any joint from its limits along the
    way [rad] (negative: a joint would have been driven past its stop), the largest position
    and orientation error from the moves' lines [m, rad], the final configuration and the
    path to it."""

    margin_rad: float
    off_line_m: float
    off_rot_rad: float
    q_end_rad: FloatArray
    path_rad: FloatArray  # (N, 7): the configurations along the way, one per step

    def ok(self, margin_rad: float = 0.05, line_m: float = 0.003, rot_rad: float = 0.03) -> bool:
        return (
            self.margin_rad >= margin_rad
            and self.off_line_m <= line_m
            and self.off_rot_rad <= rot_rad
        )


def rehearse_moves(
    rr: ResolvedRate,
    q_start_rad: FloatArray,
    moves_m: Sequence[FloatArray],
    *,
    speed_m_s: float = 0.03,
    tick_s: float = 0.1,
    k_pos_1_s: float = 3.0,
    k_rot_1_s: float = 2.0,
) -> Rehearsal:
    """Move the tool from its pose at `q_start_rad` along each displacement of `moves_m` in turn
    (world frame [m]; the orientation held as it starts) at `speed_m_s`, by `rr`'s law, the
    joints stopped at their limits as the real ones are. The null-space drift per metre is the
    servo's at that speed whatever `tick_s`: a coarser tick than the primitives' 0.02 s
    (3 mm steps at 0.1 s) keeps a rehearsal to a fifth of a second."""
    chain = rr.chain
    lo, hi = np.asarray(chain.q_lower, float), np.asarray(chain.q_upper, float)
    q = np.clip(np.asarray(q_start_rad, dtype=float).copy(), lo, hi)
    T0 = chain.ee_pose(q)[0]
    p_ref = T0[:3, 3].copy()
    margin = float(np.min(np.minimum(q - lo, hi - q)))
    off_line = off_rot = 0.0
    path = [q.copy()]
    for d in moves_m:
        d = np.asarray(d, dtype=float)
        n = max(1, int(np.ceil(float(np.linalg.norm(d)) / (speed_m_s * tick_s))))
        # The commanded joint velocity can drive a joint into its stop: measure how far past
        # before clipping, as the real joint's limit would stop it there.
        for _ in range(n):
            p_ref = p_ref + d / n
            T = chain.ee_pose(q)[0]
            e = pose_error(T, T0)
            e[:3] = p_ref - T[:3, 3]
            twist = np.concatenate([d / n / tick_s + k_pos_1_s * e[:3], k_rot_1_s * e[3:]])
            q_next = q + rr.joint_velocity(q, twist) * tick_s
            margin = min(margin, float(np.min(np.minimum(q_next - lo, hi - q_next))))
            q = np.clip(q_next, lo, hi)
            path.append(q.copy())
        # Settle on the move's end before measuring how far off its line the tool ended.
        for _ in range(10):
            T = chain.ee_pose(q)[0]
            e = pose_error(T, T0)
            e[:3] = p_ref - T[:3, 3]
            q_next = (
                q
                + rr.joint_velocity(q, np.concatenate([k_pos_1_s * e[:3], k_rot_1_s * e[3:]]))
                * tick_s
            )
            margin = min(margin, float(np.min(np.minimum(q_next - lo, hi - q_next))))
            q = np.clip(q_next, lo, hi)
        T = chain.ee_pose(q)[0]
        e = pose_error(T, T0)
        off_line = max(off_line, float(np.linalg.norm(p_ref - T[:3, 3])))
        off_rot = max(off_rot, float(np.linalg.norm(e[3:])))
    return Rehearsal(margin, off_line, off_rot, q, np.array(path))


def rehearsed_configuration(
    world: World,
    T_world_tool: FloatArray,
    moves_m: Sequence[FloatArray],
    *,
    ignore: Sequence[str] = (),
    margin_rad: float = 0.05,
    n_seeds: int = 96,
) -> tuple[FloatArray | None, Rehearsal | None]:
    """An arm configuration at `T_world_tool`, free of the scene (`ignore`: bodies that do not
    count, e.g. a held tool or the one the moves touch), from which `moves_m` rehearse clear
    of the joint limits by `margin_rad` (`Rehearsal.ok`) and of the scene; and its rehearsal.
    Tried in order: the natural branch (`natural_ik`), then the planner's IK solutions nearest
    the arm's configuration first (a far one swings the wrist through turns the tracking may
    not follow near the table). None (and the best rehearsal seen, by its margin) when no
    candidate passes."""
    planner = Planner.from_world(world, ignore=tuple(ignore), rng=world.seed)
    sc = planner.scene
    rr = ResolvedRate(sc.chain)
    q_now = np.clip(world.state().q_arm_rad, sc.q_lower, sc.q_upper)
    cands: list[FloatArray] = []
    q_nat = natural_ik(world, T_world_tool)
    if q_nat is not None and not sc.checker.in_collision(q_nat):
        cands.append(np.asarray(q_nat, dtype=float))
    goals, _ = ik_solutions(sc, np.asarray(T_world_tool, float), q_now, planner.rng, n_seeds)
    cands += sorted((g.q_arm_rad for g in goals), key=lambda q: float(np.max(np.abs(q - q_now))))
    touches = _SceneTouch(world, sc.checker.robot_geoms, ignore)
    best: Rehearsal | None = None
    for q in cands:
        if touches(q):
            continue
        r = rehearse_moves(rr, q, moves_m)
        # The moves themselves clear of the scene too: an elbow held low by the redundancy
        # swept the flashlight on the drill's approach, which stopped short on that touch.
        if r.ok(margin_rad) and not any(
            sc.checker.in_collision(qp) or touches(qp) for qp in r.path_rad[::3]
        ):
            return q, r
        if best is None or r.margin_rad > best.margin_rad:
            best = r
    return None, best


class _SceneTouch:
    """Whether the arm at a configuration comes within `clearance_m` of anything in the scene
    as the simulation collides it, with the model's own collision pairs. The planner's checker
    now includes the fixture parts only the robot touches (the stapler's arm, the door's
    lever); this check stays the one that sees everything the simulation would, at a
    clearance that covers the encoder offsets and the tracking's lag."""

    def __init__(
        self,
        world: World,
        robot_geoms: NDArray[np.int_],
        ignore: Sequence[str],
        clearance_m: float = CLEARANCE_M,
    ) -> None:
        self.m = copy.deepcopy(world.mj_model)
        self.d = world.clone_data()
        self.clearance_m = clearance_m
        self.adr = world.robot_qpos_addresses[world.robot_spec.arm_slice]
        self.robot = np.zeros(self.m.ngeom, dtype=bool)
        self.robot[np.asarray(robot_geoms, dtype=int)] = True
        skip = {mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_BODY, n) for n in ignore}
        self.skip = np.isin(self.m.geom_bodyid, sorted(skip))
        self.m.geom_margin[self.robot] = clearance_m

    def __call__(self, q_arm_rad: FloatArray) -> bool:
        m, d = self.m, self.d
        d.qpos[self.adr] = q_arm_rad
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if self.robot[g1] == self.robot[g2] or self.skip[g1] or self.skip[g2]:
                continue
            if float(c.dist) < self.clearance_m:
                return True
        return False
