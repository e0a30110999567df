"""Leaf skill `reach_envelope`: the reactive stack-of-tasks controller drives the palm into a
grasp envelope (APPLE III-B), with no planning step.

Each tick (50 Hz of simulated time) it solves the hierarchy at the measured joint state and
sends the joint-velocity reference to the arm's impedance servo; between ticks the servo keeps
integrating that reference. It succeeds once the palm has stayed inside the envelope and the
arm has slowed, then holds; it fails with `infeasible` (bad or unreachable envelope, solver
failure: the arm holds) or `timeout`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from behaviors import Behavior
from robot import RobotState
from robot.grasping import Envelope, ReactiveCommand, ReactiveConfig, ReactiveController
from robot.manipulation import Command

from .._context import TaskContext
from ._controller import controller_leaf

REACH_TIMEOUT_S = 8.0
DWELL_TICKS = 3  # consecutive ticks inside the envelope
SETTLED_RAD_S = 0.25  # joint speed below which the arm counts as settled
STUCK_RAD_S = 2e-3  # commanded speed below which an outside palm is not getting anywhere
STUCK_S = 0.6

EnvelopeSource = Envelope | Callable[[], Envelope]


class EnvelopeReach:
    """A `ReactiveController` as a `LeafController`: done after DWELL_TICKS inside the
    envelope with the arm slowed; failed (``infeasible``) on a solver hold or when the palm,
    outside, stops getting closer for STUCK_S."""

    def __init__(self, ctl: ReactiveController, envelope: Envelope, timeout_s: float) -> None:
        self.ctl, self.envelope, self.timeout_s = ctl, envelope, timeout_s
        self.done = False
        self.failed: str | None = None
        self.detail = ""
        self.last: ReactiveCommand | None = None
        self.t_start_s: float | None = None
        self.reach_s = 0.0
        self._inside = 0
        self._stuck_since: float | None = None

    def step(self, state: RobotState) -> Command:
        t = state.t_s
        if self.t_start_s is None:
            self.t_start_s = t
        s = state
        cmd = self.last = self.ctl.step(s.q_rad)
        if not cmd.ok:
            return self._fail(cmd.status)
        self._inside = self._inside + 1 if cmd.contained else 0
        if self._inside >= DWELL_TICKS and np.abs(s.dq_arm_rad_s).max() < SETTLED_RAD_S:
            self.done = True
            # The leaf's time so far, as timeout minus the time left before its deadline.
            self.reach_s = self.timeout_s - (self.t_start_s + self.timeout_s - t)
            return Command(None)
        if not cmd.contained and np.abs(cmd.qd_arm).max() < STUCK_RAD_S:
            self._stuck_since = t if self._stuck_since is None else self._stuck_since
            if t - self._stuck_since > STUCK_S:
                return self._fail(
                    f"the arm cannot get closer to the {self.envelope.kind} envelope "
                    f"(violation {cmd.violation:.3f}, envelope slack {cmd.envelope_slack:.3f})"
                )
        else:
            self._stuck_since = None
        return Command(cmd.qd_arm, stiffness_scale=cmd.stiffness_scale)

    def _fail(self, detail: str) -> Command:
        self.failed, self.detail = "infeasible", detail
        return Command(None)

    def status(self) -> str:
        v = np.inf if self.last is None else self.last.violation
        return f"palm not in the {self.envelope.kind} envelope, violation {v:.3f}"

    def resume(self) -> None:
        self.ctl.reset()


def reach_envelope(
    ctx: TaskContext,
    envelope: EnvelopeSource,
    *,
    target: str | Callable[[], str | None] | None = None,
    config: ReactiveConfig | None = None,
    posture: Callable[[], np.ndarray] | None = None,
    joint_bounds: Callable[[], tuple[np.ndarray, np.ndarray]] | None = None,
    timeout_s: float = REACH_TIMEOUT_S,
    name: str = "reach_envelope",
) -> Behavior:
    """Reach a grasp envelope reactively. `envelope` may be a function giving one when the leaf
    starts (from perception on the blackboard); `target` names the object the hand may touch
    (or a function giving it when the leaf starts);
    `posture` gives the arm configuration the lowest level pulls toward (default: where the
    arm starts) — it picks the elbow branch the 7-DOF arm ends on; `joint_bounds` gives task
    bounds (lower, upper) inside the hardware limits for this reach."""

    def make() -> EnvelopeReach:
        world = ctx.world
        env = envelope() if callable(envelope) else envelope
        lo, hi = joint_bounds() if joint_bounds is not None else (None, None)
        exempt = target() if callable(target) else target
        ctl = ReactiveController.for_world(
            world, env, target=exempt, config=config, q_lower_arm=lo, q_upper_arm=hi
        )
        if posture is not None:
            ctl.reset(q_ref_arm=posture())
        ctx.blackboard["envelope_segments"] = env.wire().tolist()  # the console draws it
        return EnvelopeReach(ctl, env, timeout_s)

    def reached(reach: EnvelopeReach) -> bool:
        assert reach.last is not None
        ctx.result.update(
            envelope=reach.envelope.kind,
            reach_s=reach.reach_s,
            min_distance_mm=reach.last.min_distance_m * 1e3,
        )
        return True

    return controller_leaf(ctx, name, make, timeout_s, on_done=reached, make_failure="infeasible")


def check_in_envelope_skill(
    ctx: TaskContext, envelope: EnvelopeSource, tol: float = 2e-3, name: str = "check_envelope"
) -> Behavior:
    """Ground-truth success check: the true tool pose lies in the envelope (within `tol`)."""

    def run() -> bool:
        env = envelope() if callable(envelope) else envelope
        v = env.violation(ctx.world.site_pose(env.frame))
        ctx.result["envelope_violation"] = float(v.max())
        if v.max() > tol:
            worst = env.terms[int(np.argmax(v))].name
            return ctx.fail("off_target", f"true palm pose violates {worst} by {v.max():.4f}")
        return True

    return Behavior(run, name=name)
