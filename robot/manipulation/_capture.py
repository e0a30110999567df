"""The drill capture by guarded moves (ARM-S II-F, Fig. 8): touch the shaft, touch the base,
capture the shaft; the trigger is then pulled by finger 1 (`TriggerSqueeze`).

The drill stands on its battery, the grip (the "shaft") upright. The hand comes from behind
the grip, palm facing it, palm y up (finger 1 above finger 2, finger 3 opposite them), fingers
open. Each step is a guarded move that replaces a perceived coordinate by a felt one:

1. ``touch_shaft``: the open hand moves along the approach direction until the wrist F/T
   feels the grip push back (`contact_N`): the drill's position along the approach (in the
   table plane) is now known to the contact, not to perception's centimetre;
2. ``touch_sides``: the hand backs off the grip by `backoff_m` (its knuckles, proud of the
   palm, then clear the grip's sides) and moves sideways (across the approach, in the table
   plane) until the open fingers on one side touch the grip's side (the lateral F/T force
   rises), then back the other way until the opposite finger touches the grip's other side;
   the open fingers stand symmetrically about the palm's centre, so the grip's centre lies
   midway between the two hand positions, and the hand moves there (``centre``): the
   drill's position across the approach is now known to the contacts too (a perception
   error of several mm there used to be carried into the press: the palm off the grip's
   middle turned the drill in the grasp);
3. ``touch_base``: finger 2 (the bottom finger) curls to lie over the battery beside the
   grip, and the hand moves down until the finger lands on the battery's top (the vertical
   F/T force rises): the trigger's height relative to the hand is now known — it is where
   finger 1 lies;
4. ``capture``: the palm goes back onto the grip (``press_back``, a guarded move again) and
   the fingers close (finger 3 and 2 with the squeeze torque, finger 1 short of the trigger);
   done once every finger has stopped.

Failures: ``no_contact`` (the approach went `max_approach_m` without touching), ``no_side``
(a sideways move went `side_gap_m` + `side_search_m` without touching the grip), ``no_base``
(the descent went `max_descent_m` without the finger landing), ``empty`` (a finger closed on
nothing: the grip was not between the fingers).
"""

from __future__ import annotations

import numpy as np

from .._spatial import FloatArray
from .._state import RobotState
from ..planning import ResolvedRate
from ._compliant import DOWN, Command, HandCommand, _Primitive, _prox, tool_force_world

F1, F2, F3 = 0, 1, 2  # HandCommand.prox_rad order
BASELINE_TICKS = 6
FORCE_ALPHA = 0.4  # low-pass weight of the newest F/T sample
HOLD_GAIN_1_S = 3.0  # position hold across the motion (see DrillCapture._move)
# A located tip further than this from where the grasp put it is a bad measurement (a window
# averaged before the push built up: 1 N of press against torque noise put a tip 83 cm off and
# the shift's goal out of reach), not a turned drill (5 deg of twist at the bit: ~2 cm).
MAX_LOCATE_SHIFT_M = 0.025
LOCATE_WINDOWS = 3  # windows averaged before an implausible tip is given up (no shift)
SENSOR_TO_TOOL_M = 0.0975  # the F/T sensor's origin lies this far behind the tool frame (ee_site)


class DrillCapture(_Primitive):
    """Fig. 8's three guarded moves; then the drill is held with finger 1 on the trigger.

    `approach_world` is the horizontal unit vector from the palm toward the grip (the drill's
    forward axis); the first `fast_for_m` of the approach (clear of the grip whatever the
    perception error) go at `fast_m_s`, the rest at `speed_m_s`. `bottom_close_rad` is finger
    2's curl over the battery for the base touch,
    `capture_rad` the targets the fingers close toward (they stop on contact: a finger whose
    angle stops advancing or whose pad feels > 1 N); finger 1's is short of the trigger's
    travel (it would stall only once the trigger bottoms out): it rests at the trigger and
    `TriggerSqueeze` pulls it from there.
    """

    def __init__(
        self,
        rr: ResolvedRate,
        approach_world: FloatArray,
        *,
        speed_m_s: float = 0.02,
        fast_m_s: float = 0.06,
        fast_for_m: float = 0.0,
        contact_N: float = 3.0,
        base_contact_N: float = 2.5,
        max_approach_m: float = 0.08,
        max_descent_m: float = 0.05,
        min_descent_m: float = 0.004,
        backoff_m: float = 0.01,
        bottom_close_rad: float = 0.4,
        capture_rad: tuple[float, float, float] = (0.3, 1.6, 1.6),
        close_rate_rad_s: float = 1.2,
        press_back_N: float = 3.0,
        torque_scale: float = 1.0,
        settle_s: float = 0.4,
        tick_s: float = 0.02,
        side_gap_m: float | None = 0.03,
        side_search_m: float = 0.02,
        side_guard_m: float = 0.012,
        side_contact_N: float = 2.5,
    ) -> None:
        super().__init__(rr)
        a = np.asarray(approach_world, dtype=float)
        a = np.array([a[0], a[1], 0.0])
        if not (np.all(np.isfinite(a)) and np.linalg.norm(a) > 1e-6):
            raise ValueError(f"approach_world must be a finite horizontal direction, got {a}")
        self.a = a / np.linalg.norm(a)
        # Across the approach in the table plane (the tool's x for the capture rotation).
        self.side = np.array([-self.a[1], self.a[0], 0.0])
        if side_gap_m is not None and not (np.isfinite(side_gap_m) and side_gap_m > 0):
            raise ValueError(f"side_gap_m must be None or finite and > 0, got {side_gap_m}")
        self.side_gap_m, self.side_search_m = side_gap_m, side_search_m
        self.side_guard_m, self.side_contact_N = side_guard_m, side_contact_N
        self.side_contacts_m: list[float] = []  # hand positions along `side` at the touches
        self.side_shift_m: float | None = None  # how far the hand moved to the grip's middle
        self._side0 = self._s_start = 0.0
        self._side_goal = 0.0
        self.speed_m_s, self.contact_N, self.base_contact_N = speed_m_s, contact_N, base_contact_N
        self.fast_m_s, self.fast_for_m = fast_m_s, fast_for_m
        self.max_approach_m, self.max_descent_m = max_approach_m, max_descent_m
        self.min_descent_m, self.backoff_m = min_descent_m, backoff_m
        self.bottom_close_rad = bottom_close_rad
        self.capture_rad = np.asarray(capture_rad, dtype=float)
        self.close_rate, self.press_back_N = close_rate_rad_s, press_back_N
        self.torque_scale = torque_scale
        self.settle_ticks = max(1, round(settle_s / tick_s))
        self.tick_s = tick_s
        self.phase = "touch_shaft"
        self.shaft_contact_m: FloatArray | None = None  # tool position at the shaft touch
        self.base_contact_z_m: float | None = None  # tool height at the base touch
        self.prox_at_contact = np.zeros(3)
        self._fv = np.zeros(3)
        self._fv0: list[FloatArray] = []
        self._phase_ticks = 0
        self._p_phase: FloatArray | None = None
        self._target = np.zeros(3)
        self._prev_q: FloatArray | None = None
        self.stopped = np.zeros(3, dtype=bool)
        self._lift0 = self._push0 = 0.0
        self._p_ref: FloatArray | None = None
        self._closed_at = 0
        self._landed = 0

    # -- sensing ------------------------------------------------------------------------------
    def _force(self, state: RobotState) -> FloatArray:
        """The F/T force change since the free hand's baseline, world axes, low-passed [N]."""
        f = tool_force_world(state)
        if len(self._fv0) < BASELINE_TICKS:
            self._fv0.append(f)
        f0 = np.mean(self._fv0, axis=0)
        self._fv += FORCE_ALPHA * ((f - f0) - self._fv)
        return self._fv

    @property
    def push_back_N(self) -> float:
        """How hard the grip pushes the palm back (against the approach) [N]."""
        return float(-self._fv @ self.a)

    @property
    def lift_N(self) -> float:
        """How hard something pushes the hand up (the battery under finger 2) [N]."""
        return float(-self._fv @ DOWN)

    def status(self) -> str:
        return f"{self.phase}: push {self.push_back_N:.1f} N, lift {self.lift_N:.1f} N"

    def _hand(self, prox: FloatArray) -> HandCommand:
        # Measured angles seed the targets: clip them into the joints' range (encoder offsets).
        return HandCommand(
            np.clip(np.asarray(prox, dtype=float), 0.0, 2.44), 0.0, self.torque_scale
        )

    def _next(self, phase: str, T: FloatArray) -> None:
        self.phase, self._phase_ticks, self._p_phase = phase, 0, T[:3, 3].copy()
        self._p_ref = T[:3, 3].copy()

    def _move(self, state: RobotState, T: FloatArray, v: FloatArray) -> FloatArray:
        """Joint velocities for a tool velocity `v` [m/s] that also holds the tool on its line:
        the finger forces push the hand about, and a pure velocity command would drift with
        them. The reference advances with `v`; the error across `v` is corrected."""
        p = T[:3, 3]
        if self._p_ref is None:
            self._p_ref = p.copy()
        self._p_ref = self._p_ref + v * self.tick_s
        e = self._p_ref - p
        n = float(np.linalg.norm(v))
        if n > 1e-9:  # along a guarded move the contact decides, not the reference
            u = v / n
            e = e - (e @ u) * u
            self._p_ref = p + e  # keep the reference level with the hand along the motion
        return self._qd(state, T, v + HOLD_GAIN_1_S * e)

    # -- the sequence -------------------------------------------------------------------------
    def step(self, state: RobotState) -> Command:
        T = self._begin(state)
        f = self._force(state)
        del f
        q = _prox(state)
        if self._p_phase is None:
            self._p_phase = T[:3, 3].copy()
        self._phase_ticks += 1
        travelled = float(np.linalg.norm(T[:3, 3] - self._p_phase))
        if self.ticks <= BASELINE_TICKS:
            return Command(np.zeros(7), self._hand(np.zeros(3)))
        if self.phase == "touch_shaft":
            if self.push_back_N > self.contact_N:
                self.shaft_contact_m = T[:3, 3].copy()
                self._target = np.clip(q, 0.0, None)
                self._next("back_off", T)
                return Command(np.zeros(7), self._hand(self._target))
            if travelled > self.max_approach_m:
                return self._fail(
                    "no_contact", f"moved {travelled:.3f} m toward the grip without touching it"
                )
            # Fast over the first `fast_for_m` (short of where the grip can be), then slowly.
            v = self.fast_m_s if travelled < self.fast_for_m else self.speed_m_s
            return Command(self._move(state, T, v * self.a), self._hand(np.zeros(3)))
        if self.phase == "back_off":
            # Off the grip by `backoff_m`: the knuckles, proud of the palm, then clear the
            # grip's sides, so nothing rubs on the drill on the way down but finger 2.
            if travelled >= self.backoff_m:
                self._next("side_a" if self.side_gap_m is not None else "close_bottom", T)
                self._side0 = self._side_push(self.side)
                self._s_start = float(T[:3, 3] @ self.side)
                return Command(np.zeros(7), self._hand(self._target))
            return Command(
                self._move(state, T, -0.5 * self.speed_m_s * self.a), self._hand(self._target)
            )
        if self.phase in ("side_a", "side_b", "centre"):
            return self._sides(state, T, travelled)
        if self.phase == "close_bottom":
            # Finger 2 curls to lie over the battery, beside the grip (it does not touch it).
            self._target[F2] = min(
                self.bottom_close_rad, self._target[F2] + self.close_rate * self.tick_s
            )
            if self._target[F2] < self.bottom_close_rad:
                self._closed_at = self._phase_ticks
            elif self._phase_ticks - self._closed_at > self.settle_ticks:  # finger transients
                self._next("touch_base", T)
                self._lift0 = self.lift_N  # the descent's reference: only the base adds to it
            return Command(self._move(state, T, np.zeros(3)), self._hand(self._target))
        if self.phase == "touch_base":
            # The approach height puts finger 2 above the battery: a rise before the hand has
            # come down `min_descent_m` is the start of the motion, not the base.
            landed = self.lift_N - self._lift0 > self.base_contact_N
            self._landed = self._landed + 1 if landed and travelled > self.min_descent_m else 0
            if self._landed >= 3:
                self.base_contact_z_m = float(T[2, 3])
                self._next("press_back", T)
                self._push0 = self.push_back_N
                return Command(np.zeros(7), self._hand(self._target))
            if travelled > self.max_descent_m:
                return self._fail(
                    "no_base", f"lowered {travelled:.3f} m without finger 2 landing on the base"
                )
            v_down = 0.5 * self.speed_m_s * DOWN
            return Command(self._move(state, T, v_down), self._hand(self._target))
        if self.phase == "press_back":
            # Back onto the grip (finger 2 slides on the battery's top), then the capture.
            if self.push_back_N - self._push0 > self.contact_N:
                self._prev_q = q.copy()
                self._next("capture", T)
                return Command(np.zeros(7), self._hand(self._target))
            if travelled > self.backoff_m + 0.03:
                return self._fail("no_contact", "the grip was not there after the base touch")
            return Command(
                self._move(state, T, 0.5 * self.speed_m_s * self.a), self._hand(self._target)
            )
        if self.phase == "capture":
            return self._capture(state, T, q)
        return Command(np.zeros(7), self._hand(self._target))

    def _side_push(self, direction: FloatArray) -> float:
        """How hard something pushes the hand back against a sideways move [N]."""
        return float(-self._fv @ direction)

    def _sides(self, state: RobotState, T: FloatArray, travelled: float) -> Command:
        """The two sideways touches (`side_a` along +side, `side_b` back along -side, twice as
        far) and the move to the middle between them (`centre`)."""
        assert self.side_gap_m is not None
        hand = self._hand(self._target)
        s_now = float(T[:3, 3] @ self.side)
        if self.phase == "centre":
            e = self._side_goal - s_now
            if abs(e) < 5e-4:
                self._next("close_bottom", T)
                return Command(np.zeros(7), hand)
            v = float(np.clip(3.0 * e, -self.fast_m_s, self.fast_m_s))
            return Command(self._move(state, T, v * self.side), hand)
        sign = 1.0 if self.phase == "side_a" else -1.0
        d = sign * self.side
        # The first touch is expected one gap away, the second two gaps back from it.
        expect = self.side_gap_m * (1.0 if self.phase == "side_a" else 2.0)
        if self._side_push(d) - self._side0 > self.side_contact_N and travelled > 0.002:
            self.side_contacts_m.append(s_now)
            if self.phase == "side_a":
                # The free hand's lateral reading before the touch, seen the other way
                # (not the loaded one now: its release would read as the second touch).
                self._next("side_b", T)
                self._side0 = -self._side0
                return Command(np.zeros(7), hand)
            s_mid = 0.5 * (self.side_contacts_m[0] + self.side_contacts_m[1])
            self._side_goal = s_mid
            self.side_shift_m = s_mid - self._s_start
            self._next("centre", T)
            return Command(np.zeros(7), hand)
        if travelled > expect + self.side_search_m:
            return self._fail(
                "no_side", f"moved {travelled:.3f} m sideways without touching the grip"
            )
        fast = travelled < expect - self.side_guard_m
        v = self.fast_m_s if fast else self.speed_m_s
        return Command(self._move(state, T, v * d), hand)

    def _capture(self, state: RobotState, T: FloatArray, q: FloatArray) -> Command:
        """Palm back onto the grip (a light push), fingers 3, 1 and 2 close until they stop."""
        assert self._prev_q is not None
        advancing = q - self._prev_q > 0.2 * self.close_rate * self.tick_s
        self._prev_q = q.copy()
        press = np.array([float(np.sum(state.tactile_N[k])) for k in ("f1", "f2", "f3")])
        for i in range(3):
            if self.stopped[i]:
                continue
            goal = self.capture_rad[i]
            if q[i] >= goal - 0.03 and self._target[i] >= goal:
                self.stopped[i] = True
                continue
            stalled = self._target[i] - q[i] > 0.12 and not advancing[i]
            if stalled or press[i] > 1.0:
                self.stopped[i] = True
                self.prox_at_contact[i] = q[i]
                continue
            self._target[i] = min(goal, self._target[i] + self.close_rate * self.tick_s)
        # The palm keeps a light push on the grip while the fingers close around it.
        v = float(np.clip(0.004 * (self.press_back_N - self.push_back_N), -0.01, 0.01)) * self.a
        if self.stopped.all():
            if not np.any(self.prox_at_contact > 0):
                return self._fail("empty", "the fingers closed on nothing")
            self._phase_ticks_settled = getattr(self, "_phase_ticks_settled", 0) + 1
            if self._phase_ticks_settled >= self.settle_ticks:
                self.done = True
                return Command(np.zeros(7), self._hand(self.hold_targets))
            return Command(np.zeros(7), self._hand(self.hold_targets))
        return Command(self._move(state, T, v), self._hand(self._target))

    @property
    def hold_targets(self) -> FloatArray:
        """The finger targets that hold the drill: fingers 2 and 3 squeeze past their contact
        (the torque limit sets the grip), finger 1 rests on the trigger without pulling it."""
        out = self._target.copy()
        out[F2] = self.prox_at_contact[F2] + 0.4 if self.prox_at_contact[F2] > 0 else out[F2]
        out[F3] = self.prox_at_contact[F3] + 0.4 if self.prox_at_contact[F3] > 0 else out[F3]
        out[F1] = self.prox_at_contact[F1] if self.prox_at_contact[F1] > 0 else out[F1]
        return out


class TriggerSqueeze:
    """Finger 1's pull on the trigger, one step at a time (the task listens between steps).

    `start` are the holding finger targets after the capture; each `squeeze()` moves finger 1's
    target `step_rad` further (the finger's servo pushes the trigger harder), up to `max_rad`.
    `release()` brings finger 1 back to where it touched the trigger.
    """

    def __init__(self, start: FloatArray, step_rad: float = 0.05, max_rad: float = 1.8) -> None:
        if not (np.isfinite(step_rad) and step_rad > 0):
            raise ValueError(f"step_rad must be finite and > 0, got {step_rad}")
        self.start = np.asarray(start, dtype=float).copy()
        self.targets = self.start.copy()
        self.step_rad, self.max_rad = step_rad, max_rad
        self.steps = 0

    def squeeze(self) -> bool:
        """One step further; False when finger 1 is already at `max_rad` (nothing more)."""
        if self.targets[F1] >= self.max_rad:
            return False
        self.targets[F1] = min(self.max_rad, self.targets[F1] + self.step_rad)
        self.steps += 1
        return True

    def release(self) -> FloatArray:
        self.targets[F1] = self.start[F1]
        return self.targets.copy()


class DrillPress(_Primitive):
    """Press a held drill's bit down into the work and feed it `depth_m` past the first touch.

    "descend" at `speed_m_s` until the vertical F/T force rises `contact_N` above the baseline
    (the bit touched). With `tip_sensor_z_m` and `target_xy_m` given, a "locate" follows: the
    push is held at `locate_N` (below what cuts) while the F/T wrench is averaged; the torque
    of the contact force says where the tip really is in the hand's xy (``tau = r x f`` about
    the sensor, the tip `tip_sensor_z_m` along the sensor's z: the grasp may have turned the
    drill a few degrees; `tip_prior_y_m` keeps a y known better otherwise), the hand lifts
    `relift_m`, shifts so the tip is over the target (`locate_rounds` touches in all: the
    second measures the twist the first shift left),
    and descends again. Then "feed": the push is regulated to `press_N` by an admittance law,
    and the tool's advance below the (last) contact (`advance_m`: the robot's own measure of
    the hole, by its kinematics) is tracked; done at `depth_m`. The horizontal position is held
    where it touched (a bit moved sideways in its hole binds).

    Failures: ``no_contact`` (lowered `max_distance_m` without touching); ``stalled`` (pressing
    at the set force without advancing `stall_m` for `stall_s`: the bit does not cut).
    """

    def __init__(
        self,
        rr: ResolvedRate,
        hand: HandCommand | None,
        depth_m: float,
        press_N: float,
        *,
        speed_m_s: float = 0.01,
        contact_N: float = 3.0,
        max_distance_m: float = 0.06,
        admittance_m_s_N: float = 0.0008,
        max_feed_m_s: float = 0.008,
        ramp_N_s: float = 30.0,
        stall_m: float = 0.001,
        stall_s: float = 3.0,
        tick_s: float = 0.02,
        k_xy_1_s: float = 3.0,
        tip_sensor_z_m: float | None = None,
        target_xy_m: FloatArray | None = None,
        locate_N: float = 10.0,
        locate_ticks: int = 20,
        relift_m: float = 0.004,
        tip_prior_y_m: float | None = None,
        locate_rounds: int = 2,
    ) -> None:
        super().__init__(rr)
        for name, v in (("depth_m", depth_m), ("press_N", press_N)):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v}")
        self.hand = hand
        self.depth_m, self.press_N = float(depth_m), float(press_N)
        self.speed_m_s, self.contact_N = speed_m_s, contact_N
        self.max_distance_m = max_distance_m
        self.admittance, self.max_feed = admittance_m_s_N, max_feed_m_s
        self.ramp_N_s, self.tick_s = ramp_N_s, tick_s
        self.stall_m, self.stall_ticks = stall_m, max(1, round(stall_s / tick_s))
        self.k_xy = k_xy_1_s
        self.tip_z = tip_sensor_z_m
        self.target_xy = None if target_xy_m is None else np.asarray(target_xy_m, float)[:2]
        self.locate_N, self.locate_ticks, self.relift_m = locate_N, locate_ticks, relift_m
        self.locating = self.tip_z is not None and self.target_xy is not None
        self.tip_prior_y = tip_prior_y_m
        self._rounds_left = locate_rounds
        self._windows = 0  # locate windows rejected this round
        self.phase = "descend"
        self.contact_z_m: float | None = None
        self.contact_xy_m: FloatArray | None = None
        self.tip_xy_sensor_m: FloatArray | None = None  # where the touch said the tip is
        self.shift_m: FloatArray | None = None
        self.advance_m = 0.0
        self.peak_force_N = 0.0
        self.set_force_N = 0.0
        self._bias: list[float] = []
        self._w0: list[FloatArray] = []
        self._w: list[FloatArray] = []
        self._best = 0.0
        self._since_best = 0
        self._goal: FloatArray | None = None
        self._z_start = 0.0

    @property
    def force_N(self) -> float:
        return self.f_up_N - (float(np.mean(self._bias)) if self._bias else 0.0)

    def status(self) -> str:
        return f"{self.phase}: {self.force_N:.1f} N, advanced {self.advance_m * 1e3:.1f} mm"

    @staticmethod
    def _wrench(state: RobotState) -> FloatArray:
        return np.concatenate(
            [np.asarray(state.ft_force_N, float), np.asarray(state.ft_torque_Nm, float)]
        )

    def _hold_xy(self, T: FloatArray, xy: FloatArray) -> FloatArray:
        return np.array([*(self.k_xy * (xy - T[:2, 3])), 0.0])

    def step(self, state: RobotState) -> Command:
        T = self._begin(state)
        assert self._T0 is not None
        z = float(T[2, 3])
        if self.ticks <= BASELINE_TICKS:
            if self.ticks >= 3:
                self._bias.append(self.f_up_N)
                self._w0.append(self._wrench(state))
            self._z_start = z
            return Command(np.zeros(7), self.hand)
        f = self.force_N
        self.peak_force_N = max(self.peak_force_N, f)
        if self.phase == "descend":
            if f > self.contact_N:
                self.contact_z_m, self.contact_xy_m = z, T[:2, 3].copy()
                self.phase = "locate" if self.locating else "feed"
                self.set_force_N = f
            elif self._z_start - z > self.max_distance_m:
                return self._fail(
                    "no_contact", f"lowered {self._z_start - z:.3f} m without the bit touching"
                )
            else:
                return Command(self._qd(state, T, self.speed_m_s * DOWN), self.hand)
        assert self.contact_z_m is not None and self.contact_xy_m is not None
        if self.phase == "locate":
            return self._locate(state, T, f)
        if self.phase == "shift":
            assert self._goal is not None
            e = self._goal - T[:3, 3]
            if float(np.linalg.norm(e)) < 5e-4:
                self._rounds_left -= 1
                self.locating = self._rounds_left > 0
                self._w, self._windows = [], 0
                self.phase, self._z_start = "descend", z
                return Command(np.zeros(7), self.hand)
            v = 2.0 * e
            v *= min(1.0, 0.01 / max(float(np.linalg.norm(v)), 1e-9))
            return Command(self._qd(state, T, v), self.hand)
        self.advance_m = max(self.advance_m, self.contact_z_m - z)
        if self.advance_m >= self.depth_m:
            self.done = True
            return Command(np.zeros(7), self.hand)
        if self.advance_m > self._best + self.stall_m:
            self._best, self._since_best = self.advance_m, 0
        elif f > 0.8 * self.press_N:
            self._since_best += 1
            if self._since_best >= self.stall_ticks:
                return self._fail(
                    "stalled",
                    f"pressing {f:.0f} N without advancing (at {self.advance_m * 1e3:.1f} mm)",
                )
        self.set_force_N = min(self.press_N, self.set_force_N + self.ramp_N_s * self.tick_s)
        vz = float(np.clip(self.admittance * (self.set_force_N - f), -self.max_feed, self.max_feed))
        v = self._hold_xy(T, self.contact_xy_m) + vz * DOWN
        return Command(self._qd(state, T, v), self.hand)

    def _locate(self, state: RobotState, T: FloatArray, f: float) -> Command:
        """Hold a light push, average the wrench, then shift the tip over the target."""
        assert self.contact_xy_m is not None and self.tip_z is not None
        assert self.target_xy is not None
        self._w.append(self._wrench(state) - np.mean(self._w0, axis=0))
        if len(self._w) >= self.locate_ticks:
            w = np.mean(self._w[len(self._w) // 2 :], axis=0)  # past the touch transient
            F, tau = w[:3], w[3:]
            if abs(F[2]) > 1.0:
                # tau = r x F about the sensor, r = (x, y, tip_z): solve for the tip's x, y.
                rz = self.tip_z
                x = (rz * F[0] - tau[1]) / F[2]
                y = (tau[0] + rz * F[1]) / F[2]
                if self.tip_prior_y is not None:
                    # Along y (the drill's long axis) a few tenths of a degree of tilt in the
                    # grasp move its heavy body's moment more than the push does: the touch
                    # that found the battery knows y better; the twist shows in x.
                    y = self.tip_prior_y
                tip_world = T[:3, :3] @ np.array([x, y, rz - SENSOR_TO_TOOL_M]) + T[:3, 3]
                shift = self.target_xy - tip_world[:2]
            else:
                x = y = 0.0
                shift = np.full(2, np.inf)
            if float(np.linalg.norm(shift)) > MAX_LOCATE_SHIFT_M:
                self._windows += 1
                if self._windows < LOCATE_WINDOWS:  # keep pushing and average a new window
                    self._w = []
                    return self._push_at(state, T, self.locate_N)
                shift = np.zeros(2)  # no trustworthy tip: drill where it touched
            else:
                self.tip_xy_sensor_m = np.array([x, y])
            self.shift_m = shift
            self._goal = T[:3, 3] + np.array([*self.shift_m, self.relift_m])
            self.phase = "shift"
            return Command(np.zeros(7), self.hand)
        return self._push_at(state, T, self.locate_N)

    def _push_at(self, state: RobotState, T: FloatArray, force_N: float) -> Command:
        assert self.contact_xy_m is not None
        vz = float(
            np.clip(self.admittance * (force_N - self.force_N), -self.max_feed, self.max_feed)
        )
        v = self._hold_xy(T, self.contact_xy_m) + vz * DOWN
        return Command(self._qd(state, T, v), self.hand)
