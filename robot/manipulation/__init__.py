"""Compliant manipulation (ARM-S II-F.2): grasp primitives, per-object strategies, outcomes.

Primitives are controller objects stepped every tick by a leaf skill (tasks.skills'
`controller_leaf`; composed in tasks/grasp/): `CompliantPlacement` (fingertips brought onto
the support, the hand compliant to their force), `CompliantGrasp` (fingers close while the
tips keep touching the support; per-finger stop on contact, then a torque-limited squeeze),
`CompliantRelease` (guarded lowering until the support takes the object, then a gentle
opening), `CompliantPress` (a guarded descent onto a fixture's pad, then a force-controlled
press), `LinearMove`; the drill's Fig. 8 capture (`DrillCapture`: touch the shaft, touch
the base, capture the shaft), `TriggerSqueeze` and `DrillPress` (feed the bit a depth past contact);
`FaceTouch` (guarded touches that fix a face's depth and tilt) and
`CompliantInsert` (peg-in-hole: guarded approach, spiral search, compliant push to depth),
`CompliantTurn` (a held key turned about its hole's axis, soft sideways).
`rehearse_moves` dry-runs straight tool moves on the arm's kinematics (will the servo follow
them from this configuration?); `rehearsed_configuration` picks an IK solution that passes.
`STRATEGIES` holds one `GraspStrategy` per bench object; `grasp_frame` turns a localised pose
into pre-grasp and grasp tool poses; `grasp_candidates` ranks them by how the arm reaches them
(`natural_ik`: the shoulder-forward branch).
"""

from ._candidates import grasp_candidates, natural_ik, reachable_above, unreachable_objects
from ._capture import SENSOR_TO_TOOL_M, DrillCapture, DrillPress, TriggerSqueeze
from ._compliant import (
    PROX_CLOSED_RAD,
    PROX_OPEN_RAD,
    Command,
    CompliantGrasp,
    CompliantPlacement,
    CompliantRelease,
    CompliantRetreat,
    HandCommand,
    LinearMove,
    finger_pressure,
    tool_force_world,
)
from ._insert import CompliantInsert, CompliantTurn, FaceTouch, face_basis
from ._press import CompliantPress
from ._rehearse import Rehearsal, rehearse_moves, rehearsed_configuration
from ._strategies import (
    FINGER_REACH_M,
    STRATEGIES,
    GraspStrategy,
    grasp_frame,
    object_mass_kg,
    strategy_for,
    top_hand_rotation,
)

__all__ = [
    "FINGER_REACH_M",
    "PROX_CLOSED_RAD",
    "PROX_OPEN_RAD",
    "SENSOR_TO_TOOL_M",
    "STRATEGIES",
    "Command",
    "CompliantGrasp",
    "CompliantInsert",
    "CompliantPlacement",
    "CompliantPress",
    "CompliantRelease",
    "CompliantRetreat",
    "CompliantTurn",
    "DrillCapture",
    "DrillPress",
    "FaceTouch",
    "GraspStrategy",
    "HandCommand",
    "LinearMove",
    "Rehearsal",
    "TriggerSqueeze",
    "face_basis",
    "finger_pressure",
    "grasp_candidates",
    "grasp_frame",
    "natural_ik",
    "object_mass_kg",
    "reachable_above",
    "rehearse_moves",
    "rehearsed_configuration",
    "strategy_for",
    "tool_force_world",
    "top_hand_rotation",
    "unreachable_objects",
]
