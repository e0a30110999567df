"""Force-compliant grasp primitives (ARM-S II-F.2): landing, grasping, release.

Each primitive is a small controller object: a leaf skill calls `step(state)` every tick
(50 Hz of simulated time) and applies the returned `Command` (arm joint velocities for the
resolved-rate servo, and finger targets). The arm is made compliant to fingertip forces by an
admittance law on the vertical contact force measured by the wrist F/T sensor: the hand moves
down while the fingertips press less than the set force, and backs off when they press more.

Force convention: the F/T sensor reports what the hand exerts on the wrist in the sensor frame
(= the tool frame's axes); rotated to the world and referenced to the first reading, a support
pushing up on the fingertips shows as a positive vertical change `f_up`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .._ik import pose_error
from .._spatial import FloatArray
from .._state import RobotState
from ..planning import ResolvedRate

PROX_OPEN_RAD = 0.0
PROX_CLOSED_RAD = 2.44
DOWN = np.array([0.0, 0.0, -1.0])
BASELINE_TICKS = 6  # CompliantPlacement: ticks 3..6 give the force baseline
HOOK_CHECK_M = 0.04  # CompliantRetreat: lift before a load on the wrist means a hooked object
PRESS_LIMIT_N = 3.0  # CompliantRetreat: the most it pushes down on a placed object
FAST_HIT_N = 4.0  # CompliantRelease: touch-down force that counts while still descending fast


@dataclass
class HandCommand:
    """Finger targets: proximal angles of fingers 1-3, the spread angle, a grip-torque scale."""

    prox_rad: FloatArray
    spread_rad: float
    torque_scale: float = 1.0


@dataclass
class Command:
    """What a controller wants this tick: arm joint velocities (None: hold), finger targets
    (None: leave the hand as it is) and the velocity servo's compliance (`stiffness_scale`, see
    RobotController.set_arm_velocity; None: stiff)."""

    qd_arm: FloatArray | None
    hand: HandCommand | None = None
    stiffness_scale: FloatArray | None = None


def tool_force_world(state: RobotState) -> FloatArray:
    """The F/T force (hand on wrist) in world axes [N]."""
    R = np.asarray(state.T_world_ee)[:3, :3]
    return R @ np.asarray(state.ft_force_N, dtype=float)


def finger_pressure(state: RobotState) -> FloatArray:
    """Total tactile force per finger pad [N] (f1, f2, f3)."""
    t = state.tactile_N
    return np.array([float(np.sum(t[k])) for k in ("f1", "f2", "f3")])


class _Primitive:
    """Shared state: a resolved-rate servo, the force baseline, and the outcome flags."""

    def __init__(self, rr: ResolvedRate, k_rot_1_s: float = 2.0) -> None:
        self.rr = rr
        self.k_rot_1_s = k_rot_1_s
        self.done = False
        self.failed: str | None = None
        self.detail = ""
        self._f0: FloatArray | None = None
        self._T0: FloatArray | None = None
        self._f_filt = 0.0
        self.ticks = 0

    def _begin(self, state: RobotState) -> FloatArray:
        T = self.rr.chain.ee_pose(np.asarray(state.q_arm_rad, dtype=float))[0]
        f = tool_force_world(state)
        if self._f0 is None:
            self._f0, self._T0 = f.copy(), T.copy()
        assert self._f0 is not None
        # First-order low-pass on the vertical force change (F/T noise in the realistic preset).
        self._f_filt += 0.5 * ((f[2] - self._f0[2]) - self._f_filt)
        self.ticks += 1
        return T

    @property
    def f_up_N(self) -> float:
        return float(self._f_filt)

    def _twist(self, T: FloatArray, v_world: FloatArray) -> FloatArray:
        assert self._T0 is not None
        w = self.k_rot_1_s * pose_error(T, self._T0)[3:]
        return np.concatenate([v_world, w])

    def _qd(self, state: RobotState, T: FloatArray, v_world: FloatArray) -> FloatArray:
        return self.rr.joint_velocity(np.asarray(state.q_arm_rad), self._twist(T, v_world))

    def _fail(self, reason: str, detail: str) -> Command:
        self.failed, self.detail = reason, detail
        return Command(None)


class CompliantPlacement(_Primitive):
    """Compliant finger placement: lower the open hand until the fingertips touch the support,
    then settle on a small contact force (admittance on the vertical F/T force).

    Contact is the filtered vertical force rising above `contact_N`, or tactile pressure on at
    least two fingertips; `max_distance_m` without contact fails with ``no_contact``. Given
    `expected_z_m` (the tool height at which the tips should meet the support, known from the
    table or object model), the hand comes down at `fast_m_s` to `guard_m` above it and only a
    force of `far_contact_N` counts as contact up there (F/T noise and the start transient
    stopped the hand centimetres short).
    """

    def __init__(
        self,
        rr: ResolvedRate,
        hand: HandCommand,
        *,
        speed_m_s: float = 0.04,
        contact_N: float = 1.5,
        hold_N: float = 2.0,
        max_distance_m: float = 0.15,
        settle_ticks: int = 10,
        admittance_m_s_N: float = 0.006,
        expected_z_m: float | None = None,
        guard_m: float = 0.025,
        fast_m_s: float = 0.10,
        far_contact_N: float = 5.0,
    ) -> None:
        super().__init__(rr)
        self.hand = hand
        self.expected_z = expected_z_m
        self.guard_m = guard_m
        self.fast_m_s = fast_m_s
        self.far_contact_N = far_contact_N
        self.speed_m_s = speed_m_s
        self.contact_N = contact_N
        self.hold_N = hold_N
        self.max_distance_m = max_distance_m
        self.settle_ticks = settle_ticks
        self.admittance = admittance_m_s_N
        self.contact = False
        self.travelled_m = 0.0
        self.contact_z_m: float | None = None
        self._settled = 0
        self._bias: list[float] = []

    @property
    def free_force_z_N(self) -> float | None:
        """The world-vertical F/T force of the free hand before it touched anything [N] (the
        baseline a later retreat compares with); None until the baseline is taken."""
        if self._f0 is None or not self._bias:
            return None
        return float(self._f0[2]) + float(np.mean(self._bias))

    @property
    def f_rel_N(self) -> float:
        """The vertical fingertip force above the baseline [N]."""
        return self.f_up_N - (float(np.mean(self._bias)) if self._bias else 0.0)

    def step(self, state: RobotState) -> Command:
        T = self._begin(state)
        assert self._T0 is not None
        self.travelled_m = float(self._T0[2, 3] - T[2, 3])
        z = float(T[2, 3])
        far = self.expected_z is not None and z > self.expected_z + self.guard_m
        if self.ticks <= BASELINE_TICKS:
            # The force baseline: the mean over ticks 3..6, past the mode-switch transient (the
            # first reading of a hand just stopped by the tracker is several newtons off).
            if self.ticks >= 3:
                self._bias.append(self.f_up_N)
            touching = False
        elif far:
            touching = self.f_rel_N > self.far_contact_N
        else:
            press = finger_pressure(state)
            touching = self.f_rel_N > self.contact_N or int(np.sum(press > 0.3)) >= 2
        if not self.contact and touching:
            self.contact, self.contact_z_m = True, z
        if not self.contact:
            if self.travelled_m > self.max_distance_m:
                return self._fail(
                    "no_contact", f"lowered {self.travelled_m:.3f} m without touching the support"
                )
            v = self.speed_m_s
            if far:
                assert self.expected_z is not None
                gap = z - self.expected_z - self.guard_m
                v = min(self.fast_m_s, self.speed_m_s + 3.0 * gap)
            return Command(self._qd(state, T, v * DOWN), self.hand)
        # Compliant: regulate the fingertip force to hold_N.
        vz = np.clip(self.admittance * (self.hold_N - self.f_rel_N), -0.02, 0.02)
        self._settled += 1
        if self._settled >= self.settle_ticks:
            self.done = True
            return Command(np.zeros(7), self.hand)
        return Command(self._qd(state, T, vz * DOWN), self.hand)


class CompliantGrasp(_Primitive):
    """Compliant object grasping: close the fingers while the hand keeps its fingertips on the
    support (admittance on the vertical force: the hand sinks as the closing tips rise), each
    finger stopping on contact and then squeezing with its torque limit.

    Fingers close at `close_rate_rad_s` (targets ramp, so a finger meets the object slowly); a
    finger whose angle stops advancing with its target ahead is in contact. Done when every
    finger has stopped (contact or its `prox_max_rad`) and the grip has had `squeeze_s`.
    Fails ``empty`` when all fingers reach `prox_max_rad` (closed on nothing).
    """

    def __init__(
        self,
        rr: ResolvedRate,
        spread_rad: float,
        *,
        torque_scale: float = 1.0,
        close_rate_rad_s: float = 1.5,
        hold_N: float = 2.0,
        admittance_m_s_N: float = 0.006,
        keep_contact: bool = True,
        prox_max_rad: FloatArray | None = None,
        squeeze_s: float = 0.4,
        dt_s: float = 0.02,
        prox_start_rad: FloatArray | None = None,
    ) -> None:
        super().__init__(rr)
        self.spread_rad = spread_rad
        self.torque_scale = torque_scale
        self.close_rate = close_rate_rad_s
        self.hold_N = hold_N
        self.admittance = admittance_m_s_N
        self.keep_contact = keep_contact
        self.prox_max = (
            np.full(3, PROX_CLOSED_RAD) if prox_max_rad is None else np.asarray(prox_max_rad)
        )
        self.squeeze_ticks = max(1, round(squeeze_s / dt_s))
        self.dt_s = dt_s
        self._target = None if prox_start_rad is None else np.asarray(prox_start_rad, float)
        self._prev_q: FloatArray | None = None
        self.stopped = np.zeros(3, dtype=bool)
        self.contact = np.zeros(3, dtype=bool)
        self._stall = np.zeros(3, dtype=int)
        self._squeezed = 0
        self.prox_at_contact = np.zeros(3)

    def _prox(self, state: RobotState) -> FloatArray:
        return _prox(state)

    def step(self, state: RobotState) -> Command:
        T = self._begin(state)
        q = self._prox(state)
        if self._target is None:
            self._target = q.copy()
        if self._prev_q is None:
            self._prev_q = q.copy()
        advancing = q - self._prev_q > 0.2 * self.close_rate * self.dt_s
        self._prev_q = q.copy()
        press = finger_pressure(state)
        for i in range(3):
            if self.stopped[i]:
                continue
            if q[i] >= self.prox_max[i] - 0.03:
                self.stopped[i] = True
                continue
            lag = self._target[i] - q[i]
            self._stall[i] = self._stall[i] + 1 if (lag > 0.12 and not advancing[i]) else 0
            if self._stall[i] >= 3 or press[i] > 1.0:
                self.stopped[i] = self.contact[i] = True
                self.prox_at_contact[i] = q[i]
                continue
            self._target[i] = min(self._target[i] + self.close_rate * self.dt_s, self.prox_max[i])
        # Contacting fingers squeeze through their torque limit; the others keep closing.
        cmd_prox = np.where(self.contact, self.prox_max, self._target)
        hand = HandCommand(cmd_prox, self.spread_rad, self.torque_scale)
        if self.stopped.all():
            if not self.contact.any():
                return self._fail("empty", "the fingers closed on nothing")
            self._squeezed += 1
            if self._squeezed >= self.squeeze_ticks:
                self.done = True
            return Command(np.zeros(7), hand)
        if not self.keep_contact:
            return Command(np.zeros(7), hand)
        vz = float(np.clip(self.admittance * (self.hold_N - self.f_up_N), -0.02, 0.03))
        return Command(self._qd(state, T, vz * DOWN), hand)


class CompliantRelease(_Primitive):
    """Compliant object release: lower the held object onto the target surface and open gently.

    The hand first descends at `fast_m_s` to `margin_m` above where the object is expected to
    touch (`expected_palm_z_m`: the palm height at which the object's bottom meets the surface,
    known from the grasp), then continues as a guarded move at `speed_m_s` against a force
    baseline taken there (FACTS: an open-loop lower squeezes a slipped tool out of the hand).
    Touch-down is the vertical force rising by `contact_N` (the support taking the object's
    weight); then the fingers open at `open_rate_rad_s` with the arm holding still. Going
    `max_below_m` below the expected height without touch-down fails with ``no_contact``.
    """

    def __init__(
        self,
        rr: ResolvedRate,
        hand_open: HandCommand,
        *,
        contact_N: float,
        expected_palm_z_m: float,
        margin_m: float = 0.03,
        fast_m_s: float = 0.10,
        speed_m_s: float = 0.025,
        max_below_m: float = 0.05,
        open_rate_rad_s: float = 1.0,
        dt_s: float = 0.02,
        baseline_ticks: int = 5,
        sink_m: float = 0.0,
    ) -> None:
        super().__init__(rr)
        self.sink_m = sink_m
        self._sunk = False
        self._f_sink0: float | None = None
        self.hand_open = hand_open
        self.contact_N = contact_N
        self.expected_z = expected_palm_z_m
        self.margin_m = margin_m
        self.fast_m_s = fast_m_s
        self.speed_m_s = speed_m_s
        self.max_below_m = max_below_m
        self.open_rate = open_rate_rad_s
        self.dt_s = dt_s
        self.baseline_ticks = baseline_ticks
        self.contact = False
        self.contact_z_m: float | None = None
        self._guard_ticks = 0
        self._base: list[float] = []
        self._base0: list[float] = []
        self._f_touch: float | None = None
        self._open_ticks = 0
        self._prox: FloatArray | None = None

    def step(self, state: RobotState) -> Command:
        T = self._begin(state)
        z = float(T[2, 3])
        if self._prox is None:
            self._prox = _prox(state).copy()
        if self.ticks in (3, 4, 5):  # skip the mode-switch transient of the first ticks
            self._base0.append(self.f_up_N)
        if not self.contact:
            # Above the guard band only a hard hit counts: braking from the fast descent alone
            # swings the reading by ~2 N, which released a 60 g ball 4 cm up.
            fast_hit = self.ticks > 5 and self.f_up_N - float(np.mean(self._base0)) > max(
                2.0 * self.contact_N, FAST_HIT_N
            )
            if fast_hit:
                self.contact, self.contact_z_m = True, z
            elif z > self.expected_z + self.margin_m:
                v = min(self.fast_m_s, 3.0 * (z - self.expected_z - self.margin_m) + 0.02)
                return Command(self._qd(state, T, v * DOWN))
        if not self.contact:
            self._guard_ticks += 1
            if self._guard_ticks <= self.baseline_ticks:
                self._base.append(self.f_up_N)
            elif self.f_up_N - float(np.mean(self._base)) > self.contact_N:
                self.contact, self.contact_z_m = True, z
            if not self.contact:
                if z < self.expected_z - self.max_below_m:
                    return self._fail(
                        "no_contact",
                        f"{self.expected_z - z:.3f} m below the expected touch-down, no contact",
                    )
                return Command(self._qd(state, T, self.speed_m_s * DOWN))
        # Touched down. A handle hooked over a finger (`sink_m` > 0) first gets slack: the hand
        # goes down by sink_m, off the underside of the bar, so the finger can swing open.
        if self.sink_m > 0.0 and not self._sunk:
            assert self.contact_z_m is not None
            if self._f_sink0 is None:
                self._f_sink0 = self.f_up_N
            pressing = self.f_up_N - self._f_sink0 > PRESS_LIMIT_N  # blocked: no slack there
            if z > self.contact_z_m - self.sink_m and not pressing:
                return Command(self._qd(state, T, 0.03 * DOWN))
            self._sunk = True
        # Open gently; the hand yields upward to the fingertip force (the tips push on the
        # surface as they open), so the object is set down, not squeezed.
        if self._f_touch is None:
            self._f_touch = self.f_up_N
        target = np.asarray(self.hand_open.prox_rad, dtype=float)
        self._prox = np.maximum(self._prox - self.open_rate * self.dt_s, target)
        # Full torque: the fingers only move away from the object here, and at half torque a
        # distal link loaded by a handle stayed curled under it.
        hand = HandCommand(self._prox.copy(), self.hand_open.spread_rad, 0.5)
        q = _prox(state)
        self._open_ticks += 1
        opened = np.all(self._prox <= target + 1e-9)
        if opened and (np.all(q - target < 0.15) or self._open_ticks > 100):
            self.done = True
            return Command(np.zeros(7), hand)
        v_up = float(np.clip(0.01 * (self.f_up_N - self._f_touch - 1.0), 0.0, 0.03))
        if self.sink_m > 0.0:
            v_up = 0.0  # a handle: rising while the fingers open hooks the bar again
        return Command(self._qd(state, T, -v_up * DOWN), hand)


class CompliantRetreat(_Primitive):
    """Lift the opened hand off a placed object, and free it if the object comes along.

    A handle can stay hooked on a finger that the shell keeps from opening fully (the pelican
    case's finger 3 in the bar-shell gap). Sensed on the F/T sensor: the wrist starts carrying
    weight (the vertical force falls by `load_N` below the baseline taken while the hand was
    free: `free_f_z_N` when the caller measured the free hand before the grasp, else a baseline
    held still at the start). Then the hand sets the object back down, shifts `shift_m` along
    the tool x axis toward finger 3 (further each try) to unhook, and lifts again; after
    `max_tries` it fails ``not_released``.
    """

    def __init__(
        self,
        rr: ResolvedRate,
        hand: HandCommand,
        *,
        load_N: float,
        free_f_z_N: float | None = None,
        rise_m: float = 0.10,
        speed_m_s: float = 0.12,
        shift_m: float = 0.015,
        max_tries: int = 3,
        baseline_ticks: int = 5,
    ) -> None:
        super().__init__(rr)
        self.hand = hand
        self.load_N = load_N
        self.free_f_z_N = free_f_z_N
        self.rise_m = rise_m
        self.speed_m_s = speed_m_s
        self.shift_m = shift_m
        self.max_tries = max_tries
        self.baseline_ticks = baseline_ticks
        self.tries = 0
        self.phase = "baseline"
        self._base: list[float] = []
        self._p0: FloatArray | None = None  # where the lift starts (the hand at release)
        self._goal: FloatArray | None = None
        self._progress: list[float] = []  # the quantity the current phase drives down

    @property
    def load_on_wrist_N(self) -> float:
        """How much more the wrist carries than when the hand was free [N]."""
        if self.free_f_z_N is not None and self._f0 is not None:
            return self.free_f_z_N - (float(self._f0[2]) + self.f_up_N)  # filtered, absolute
        return float(np.mean(self._base)) - self.f_up_N if self._base else 0.0

    def _toward(self, state: RobotState, T: FloatArray, goal: FloatArray, v_max: float) -> Command:
        v = _capped_velocity(goal - T[:3, 3], 3.0, v_max)
        return Command(self._qd(state, T, v), self.hand)

    def _stalled(self, value: float, window: int) -> bool:
        """Record `value`; True once it fell by less than 1 mm over the last `window` ticks."""
        h = self._progress
        h.append(value)
        return len(h) > window and h[-window - 1] - value < 1e-3

    def step(self, state: RobotState) -> Command:
        T = self._begin(state)
        p = T[:3, 3]
        if self._p0 is None:
            self._p0 = p.copy()
        if self.phase == "baseline":  # hold still: the hand alone, the object on the table
            if self.ticks >= 2:
                self._base.append(self.f_up_N)
            if len(self._base) >= self.baseline_ticks:
                self.phase = "lift"
                self._goal = self._p0 + np.array([0.0, 0.0, self.rise_m])
            return Command(np.zeros(7), self.hand)
        assert self._goal is not None
        if self.phase == "lift":
            # Judged once the tips are surely off the surface they pressed on as they opened.
            if self.load_on_wrist_N > self.load_N and p[2] - self._p0[2] > HOOK_CHECK_M:
                self.tries += 1
                if self.tries > self.max_tries:
                    return self._fail(
                        "not_released",
                        f"the object still hangs on the hand after {self.max_tries} tries "
                        f"({self.load_on_wrist_N:.1f} N on the wrist)",
                    )
                self.phase = "lower"
                self._goal = self._p0.copy()
            elif abs(self._goal[2] - p[2]) < 3e-3:
                self.done = True
                return Command(np.zeros(7), self.hand)
            return self._toward(state, T, self._goal, self.speed_m_s)
        if self.phase == "lower":
            # Back down: at the release height, or resting on the object again (blocked, the
            # wrist unloaded) a little above it.
            stalled = self._stalled(float(p[2]), 10)
            unloaded = self.load_on_wrist_N < 0.3 * self.load_N
            pressing = self.load_on_wrist_N < -PRESS_LIMIT_N  # the fingers push on the object
            if p[2] - self._goal[2] < 2e-3 or (stalled and unloaded) or pressing:
                self._progress.clear()
                x_tool = T[:3, 0] * np.array([1.0, 1.0, 0.0])
                # Toward finger 3, a step further each try: its tip curls toward the palm's
                # centre, so that draws it out from under a handle bar.
                shift = self.shift_m * x_tool / max(float(np.linalg.norm(x_tool)), 1e-9)
                self._p0 = np.array([p[0], p[1], p[2]]) + shift  # at the height reached
                self._goal = self._p0.copy()
                self.phase = "shift"
                return Command(np.zeros(7), self.hand)
            return self._toward(state, T, self._goal, 0.05)
        # shift: along the tool x at the release height, then lift again (a shift the object
        # blocks ends where it is)
        gap = float(np.linalg.norm(self._goal - p))
        blocked = self._stalled(gap, 15)
        blocked = blocked or abs(self.load_on_wrist_N) > max(2.0 * self.load_N, 10.0)
        if gap < 2e-3 or blocked:
            self._progress.clear()
            self.phase = "lift"
            self._goal = self._p0 + np.array([0.0, 0.0, self.rise_m])
        return self._toward(state, T, self._goal, 0.03)


class LinearMove(_Primitive):
    """Move the tool in a straight line to a world position, orientation held (or turned to
    `R_goal`) by a capped proportional law. Used for lifting, carrying at height, retreating
    and the descent onto a pre-grasp pose."""

    def __init__(
        self,
        rr: ResolvedRate,
        goal_m: FloatArray,
        *,
        speed_m_s: float = 0.12,
        gain_1_s: float = 3.0,
        tol_m: float = 3e-3,
        accept_m: float = 0.02,
        hand: HandCommand | None = None,
        R_goal: FloatArray | None = None,
    ) -> None:
        super().__init__(rr)
        self.R_goal = None if R_goal is None else np.asarray(R_goal, dtype=float)
        self._rot_best, self._rot_stalled = float("inf"), 0
        if self.R_goal is not None:
            self.k_rot_1_s = 4.0  # turning to a new orientation, not just holding one
        self.accept_m = accept_m  # a stalled move this close (a joint limit, say) counts as done
        self._best = float("inf")
        self._stalled = 0
        self.goal_m = np.asarray(goal_m, dtype=float)
        self.speed_m_s = speed_m_s
        self.gain_1_s = gain_1_s
        self.tol_m = tol_m
        self.hand = hand
        self.error_m = float("nan")

    def status(self) -> str:
        turn = "" if self.R_goal is None else f", {np.degrees(self._rot_best):.1f} deg to turn"
        return f"{self.error_m * 1e3:.1f} mm from the goal{turn}"

    def step(self, state: RobotState) -> Command:
        T = self._begin(state)
        if self.R_goal is not None and self.ticks == 1:
            assert self._T0 is not None
            self._T0[:3, :3] = self.R_goal  # the orientation servo's target (default: hold)
        e = self.goal_m - T[:3, 3]
        self.error_m = float(np.linalg.norm(e))
        self._stalled = self._stalled + 1 if self.error_m > self._best - 1e-4 else 0
        self._best = min(self._best, self.error_m)
        assert self._T0 is not None
        rot_err = 0.0 if self.R_goal is None else float(np.linalg.norm(pose_error(T, self._T0)[3:]))
        self._rot_stalled = self._rot_stalled + 1 if rot_err > self._rot_best - 1e-4 else 0
        self._rot_best = min(self._rot_best, rot_err)
        # Turned: within 1 deg, or within 3 deg and no longer improving (a wrist near a limit).
        turned = rot_err < 0.02 or (rot_err < 0.05 and self._rot_stalled > 15)
        if turned and (
            self.error_m < self.tol_m or (self.error_m < self.accept_m and self._stalled > 15)
        ):
            self.done = True
            return Command(np.zeros(7), self.hand)
        v = _capped_velocity(e, self.gain_1_s, self.speed_m_s)
        return Command(self._qd(state, T, v), self.hand)


def _capped_velocity(error_m: FloatArray, gain_1_s: float, v_max_m_s: float) -> FloatArray:
    """Proportional Cartesian velocity toward a goal, its norm capped at `v_max_m_s`."""
    v = gain_1_s * error_m
    return v * min(1.0, v_max_m_s / max(float(np.linalg.norm(v)), 1e-12))


def _prox(state: RobotState) -> FloatArray:
    """The proximal finger angles (fingers 1-3) inside RobotState.q_hand_rad."""
    return np.asarray(state.q_hand_rad, dtype=float)[
        prox_indices(state.joint_names.get("gripper", ()))
    ]


@lru_cache(maxsize=4)
def prox_indices(gripper_joints: tuple[str, ...]) -> np.ndarray:
    """Where a BarrettHand-like hand's proximal joints sit in its joint vector."""
    return np.array([gripper_joints.index(f"hand_f{i}_prox") for i in (1, 2, 3)])
