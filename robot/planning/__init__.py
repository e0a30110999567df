"""Motion planning and operational-space control: the paper's three-layer planner (II-E, II-F.1)."""

from ._chain import ArmChain, ChainFrames
from ._chomp import ChompCost, ChompOutcome, ChompParams, ChompProblem, WorkspaceBound, resample
from ._collision import (
    CollisionChecker,
    Contact,
    Environment,
    PlanningScene,
    Primitive,
    RobotSpheres,
    obstacle_cost,
    sdf_box,
    sdf_capsule,
    sdf_cylinder,
    sdf_halfspace,
    sdf_sphere,
)
from ._constraints import AxisConstraint
from ._errors import PlanningError
from ._hierarchy import LAYERS, Planner, PlannerConfig, PlanResult
from ._ik_layer import IKCandidate, UtilityWeights, batch_ik, ik_solutions
from ._osc import (
    GuardedMove,
    PoseServo,
    ResolvedRate,
    damped_pinv,
    joint_limit_utility,
)
from ._rrt import RRTConnect, RRTOutcome, RRTParams
from ._seeds import DEFAULT_RANKING_PATH, SEED_NAMES, SeedRanking

__all__ = [
    "DEFAULT_RANKING_PATH",
    "LAYERS",
    "SEED_NAMES",
    "ArmChain",
    "AxisConstraint",
    "ChainFrames",
    "ChompCost",
    "ChompOutcome",
    "ChompParams",
    "ChompProblem",
    "CollisionChecker",
    "Contact",
    "Environment",
    "GuardedMove",
    "IKCandidate",
    "PlanResult",
    "Planner",
    "PlannerConfig",
    "PlanningError",
    "PlanningScene",
    "PoseServo",
    "Primitive",
    "RRTConnect",
    "RRTOutcome",
    "RRTParams",
    "ResolvedRate",
    "RobotSpheres",
    "SeedRanking",
    "UtilityWeights",
    "WorkspaceBound",
    "arm_chain",
    "batch_ik",
    "damped_pinv",
    "ik_solutions",
    "joint_limit_utility",
    "obstacle_cost",
    "resample",
    "sdf_box",
    "sdf_capsule",
    "sdf_cylinder",
    "sdf_halfspace",
    "sdf_sphere",
]


def arm_chain(world: object) -> ArmChain:
    """The batched arm chain of a World's current state (hand frozen as it is now)."""
    w = world
    return ArmChain(
        w.mj_model,  # type: ignore[attr-defined]
        w.clone_data(),  # type: ignore[attr-defined]
        w.robot_spec.arm.joints,  # type: ignore[attr-defined]
        w.robot_spec.ee_site,  # type: ignore[attr-defined]
    )
