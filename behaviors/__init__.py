"""BART behavior trees: leaves, binary composites by operator, decorators and an Executor.

A behavior is a function object returning success or failure; composites are binary and built
with operators; trees are data, inspectable and changeable while they run (paper section II-A).
Python cannot overload ``and``/``or``, so (full guide: docs/behaviors.md):

=========================  =======  ============  =============================================
BART                       Python   node          meaning
=========================  =======  ============  =============================================
``a && b``                 ``a & b``  Sequence    run a; if it succeeds run b
``a || b``                 ``a | b``  Selector    run a; if it fails run b
``a * b``                  ``a * b``  Parallel    tick both; fail (halting the other) if one fails
non-short-circuit and      ``a >> b`` AllOf       run a, then b regardless; succeed iff both
non-short-circuit or       ``a + b``  AnyOf       run a, then b regardless; succeed iff either
(not)                      ``~a``     Invert      swap success and failure
=========================  =======  ============  =============================================

Precedence is Python's: ``~`` then ``*`` > ``+`` > ``>>`` > ``&`` > ``|``. So ``a | b & c`` is
``a | (b & c)`` and ``a * b & c`` is ``(a * b) & c``, as in C++; but ``a & b >> c`` is
``a & (b >> c)``: parenthesise mixed ``>>``/``+`` chains. ``bool(behavior)`` raises TypeError,
so ``a and b`` cannot silently mean ``b``.

The paper's hammer example::

    find_hammer_and_ready_arm = (
        Announce(Behavior(find_hammer), "Search for Hammer") * Behavior(move_to_wing)
    )
    find_and_grasp_hammer = (
        Loop(find_hammer_and_ready_arm)
        & Behavior(plan_grasp)
        & Announce(Behavior(grasp_hammer), "Caution, moving arm")
    )
    find_and_grasp_hammer.execute()
"""

from behaviors._blackboard import Blackboard
from behaviors._composites import AllOf, AnyOf, Composite, Parallel, Selector, Sequence
from behaviors._core import Node
from behaviors._decorators import (
    Announce,
    Decorator,
    ForceSuccess,
    Invert,
    Log,
    Loop,
    Repeat,
    Timeout,
)
from behaviors._events import Subscription
from behaviors._executor import Clock, Executor, ManualClock
from behaviors._introspection import flatten_snapshot, render_text
from behaviors._leaves import Behavior
from behaviors._status import BehaviorError, Status

__all__ = [
    "AllOf",
    "Announce",
    "AnyOf",
    "Behavior",
    "BehaviorError",
    "Blackboard",
    "Clock",
    "Composite",
    "Decorator",
    "Executor",
    "ForceSuccess",
    "Invert",
    "Log",
    "Loop",
    "ManualClock",
    "Node",
    "Parallel",
    "Repeat",
    "Selector",
    "Sequence",
    "Status",
    "Subscription",
    "Timeout",
    "flatten_snapshot",
    "render_text",
]
