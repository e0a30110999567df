"""Leaf skills bound to the robot, for composing task trees (and for benches and tests).

Every skill returns a `Behavior` built against a `TaskContext`. Controllers stepped every tick
(resolved-rate servos, compliant primitives, the reactive envelope reach) run in the one
`controller_leaf`; joint trajectories settle in the one `follow_trajectory`.
"""

from ._audio import hear_drill_speed_skill
from ._cluster import (
    GraspSettings,
    LinearMoveController,
    approach_and_grasp_skill,
    approach_cluster_skill,
    belt_gripper,
    cluster_envelopes,
    detect_cluster_skill,
    grasp_sequence_skill,
    lift_skill,
    linear_move_skill,
    sense_cluster_skill,
)
from ._controller import MAX_STRETCH, ArmDeadline, LeafController, controller_leaf
from ._hands import capture_stereo_skill, servo_hand_skill, track_hand_skill
from ._motion import check_pose_skill, follow_trajectory, hand_skill, move_joints_skill
from ._nav import fork_lift_skill, nav_step_skill, plan_route_skill, safety_hold
from ._neck import aim_neck_skill, look_at_skill
from ._palletize import (
    CLEARANCE_M,
    MAX_ITEMS,
    PALLET_CENTRE_X_M,
    TRANSFER_BAND_M,
    TRANSFER_LIFT_M,
    PhaseClock,
    PlaceController,
    base_to_world_xy,
    carry_configuration,
    deck_top_z,
    extraction_envelope,
    pallet_on_forks,
    pallet_slots,
    place_skill,
    reach_over_pallet_skill,
    slot_in_base,
    transfer_envelope,
)
from ._perception import (
    MAX_CANDIDATES,
    capture_skill,
    detect_objects_skill,
    localize_skill,
    verify_skill,
)
from ._planning import execute, guarded_move, plan_to, servo_to
from ._reactive import REACH_TIMEOUT_S, EnvelopeReach, check_in_envelope_skill, reach_envelope

__all__ = [
    "CLEARANCE_M",
    "MAX_CANDIDATES",
    "MAX_ITEMS",
    "MAX_STRETCH",
    "PALLET_CENTRE_X_M",
    "REACH_TIMEOUT_S",
    "TRANSFER_BAND_M",
    "TRANSFER_LIFT_M",
    "ArmDeadline",
    "EnvelopeReach",
    "GraspSettings",
    "LeafController",
    "LinearMoveController",
    "PhaseClock",
    "PlaceController",
    "aim_neck_skill",
    "approach_and_grasp_skill",
    "approach_cluster_skill",
    "base_to_world_xy",
    "belt_gripper",
    "capture_skill",
    "capture_stereo_skill",
    "carry_configuration",
    "check_in_envelope_skill",
    "check_pose_skill",
    "cluster_envelopes",
    "controller_leaf",
    "deck_top_z",
    "detect_cluster_skill",
    "detect_objects_skill",
    "execute",
    "extraction_envelope",
    "follow_trajectory",
    "fork_lift_skill",
    "grasp_sequence_skill",
    "guarded_move",
    "hand_skill",
    "hear_drill_speed_skill",
    "lift_skill",
    "linear_move_skill",
    "localize_skill",
    "look_at_skill",
    "move_joints_skill",
    "nav_step_skill",
    "pallet_on_forks",
    "pallet_slots",
    "place_skill",
    "plan_route_skill",
    "plan_to",
    "reach_envelope",
    "reach_over_pallet_skill",
    "safety_hold",
    "sense_cluster_skill",
    "servo_hand_skill",
    "servo_to",
    "slot_in_base",
    "track_hand_skill",
    "transfer_envelope",
    "verify_skill",
]
