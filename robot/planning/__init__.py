"""Motion planning and operational-space control: the paper's three-layer planner (II-E, II-F.1)."""

from ._chain import ArmChain, ChainFrames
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
from ._errors import PlanningError

__all__ = [
    "ArmChain",
    "ChainFrames",
    "CollisionChecker",
    "Contact",
    "Environment",
    "PlanningError",
    "PlanningScene",
    "Primitive",
    "RobotSpheres",
    "obstacle_cost",
    "sdf_box",
    "sdf_capsule",
    "sdf_cylinder",
    "sdf_halfspace",
    "sdf_sphere",
]
