"""Grasp candidates for a localised object, ranked by how the arm reaches them.

`natural_ik` solves a tool pose on the arm's natural (shoulder-forward) branch;
`grasp_candidates` lists the strategy's (pre-grasp, grasp) pose pairs best first;
`reachable_above` says whether the hand can get above a table point (a place target);
`unreachable_objects` checks a whole layout.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .._ik import solve_ik
from .._names import joint_id
from .._spatial import FloatArray, make_transform, quat_wxyz_to_matrix, yaw_matrix
from ._strategies import GraspStrategy, grasp_frame, strategy_for

if TYPE_CHECKING:
    from .._world import World

ABOVE_M = 0.30  # reachable_above: palm-down tool this high above the table


def natural_ik(world: World, T_world_tool: FloatArray) -> FloatArray | None:
    """An arm configuration for a tool pose on the arm's natural branch, or None.

    The WAM reaches most table poses two ways: shoulder forward (q2 > 0) or bent back over
    the top with the base turned ~pi further (q2 < 0). From the ready pose (arm turned to the
    side) IK and the planner's nearest-in-C-space ranking often picked the second, which
    leaves the base joint at its limit, so the carry toward the target stalled (4 % of the
    planned trials). Seeding at the ready pose turned to face the target finds the first.
    """
    s = world.state()
    q_home = world.home_configuration()
    q = np.concatenate([q_home, s.q_hand_rad, s.q_neck])
    p_home = world.robot.frame_pose(q, world.robot_spec.ee_site)[:3, 3]
    p = np.asarray(T_world_tool)[:3, 3]
    seed = q.copy()
    seed[0] = q_home[0] + np.arctan2(p[1], p[0]) - np.arctan2(p_home[1], p_home[0])
    lo, hi = world.limits.q_lower[0], world.limits.q_upper[0]
    seed[0] = float(np.clip(np.angle(np.exp(1j * seed[0])), lo, hi))
    best: FloatArray | None = None
    for restarts in (0, 6):
        res = solve_ik(
            world.robot, T_world_tool, seed, restarts=restarts, rng=np.random.default_rng(0)
        )
        if res.success:
            q_arm = np.asarray(res.q_arm_rad, dtype=float)
            if q_arm[1] > 0.0:
                return q_arm
            best = q_arm if best is None else best
    return best


def grasp_candidates(
    world: World, strategy: GraspStrategy, T_world_object: FloatArray, height_m: float
) -> list[tuple[FloatArray, FloatArray]]:
    """(T_pre, T_grasp) choices, best first: the strategy's hand yaw nearest the arm's
    neutral wrist, then turned by pi where the hand's symmetry allows it; a choice reached only
    on the bent-back branch (see `natural_ik`) goes after those, one the arm cannot reach last."""

    def rank(c: tuple[FloatArray, FloatArray]) -> int:
        q = natural_ik(world, c[0])
        return 2 if q is None else (0 if q[1] > 0.0 else 1)

    # stable: the preference order within a rank
    return sorted(_candidate_frames(world, strategy, T_world_object, height_m), key=rank)


def _candidate_frames(
    world: World, strategy: GraspStrategy, T_world_object: FloatArray, height_m: float
) -> list[tuple[FloatArray, FloatArray]]:
    """The strategy's (T_pre, T_grasp) choices in its preference order, unranked."""
    table_z = world.table_height_m()
    if strategy.yaw_free:
        # Round about its vertical axis: the hand may take any yaw; every 20 deg is tried
        # (with the tripod's 120 deg symmetry that covers all distinct grasps).
        cands = []
        for yaw in np.deg2rad(np.arange(0.0, 120.0, 20.0)):
            T = np.array(T_world_object, dtype=float)
            T[:3, :3] = T[:3, :3] @ yaw_matrix(yaw)
            cands.append(grasp_frame(strategy, T, table_z, height_m, None))
    else:
        refs = [0.0, np.pi] if strategy.yaw_flips else [0.0]
        cands = [grasp_frame(strategy, T_world_object, table_z, height_m, r) for r in refs]
    return cands


def reachable_above(world: World, xy: FloatArray) -> bool:
    """Whether IK (from the arm's current pose) gets the palm-down tool ABOVE_M above a table
    point, within 1 cm."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [xy[0], xy[1], world.table_height_m() + ABOVE_M]
    s = world.state()
    q = s.q_rad
    res = solve_ik(world.robot, T, q, rng=np.random.default_rng(0))
    return bool(res.success or res.pos_err_m < 0.01)


def unreachable_objects(world: World) -> dict[str, float]:
    """The objects of the world's current layout that the arm cannot grasp: no candidate of
    their strategy has both its pre-grasp and its grasp pose solved by `natural_ik`. Checked
    on the true poses, by IK, not by trial. Each maps to its grasp point's horizontal distance
    from the shoulder [m]; empty when every object is reachable."""
    model = world.mj_model
    shoulder_body = model.jnt_bodyid[joint_id(model, world.robot_spec.arm.joints[0])]
    shoulder_xy = world.body_poses()[0][shoulder_body, :2]
    out: dict[str, float] = {}
    for info in world.objects_info():
        pos, quat = world.object_pose(info.name)
        T = make_transform(quat_wxyz_to_matrix(quat), pos)
        cands = _candidate_frames(world, strategy_for(info.name), T, float(info.size_m[2]))
        if not any(
            natural_ik(world, pre) is not None and natural_ik(world, at) is not None
            for pre, at in cands
        ):
            out[info.name] = float(np.linalg.norm(cands[0][1][:2, 3] - shoulder_xy))
    return out
