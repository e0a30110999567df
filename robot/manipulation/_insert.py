"""Compliant peg-in-hole insertion with search, and guarded touches that find a face (ARM-S II-F.3).

A held peg (a key, a bit) has its tip at `tip_tool_m` in the tool frame; the hole is given by
its believed entry point on the face and its axis (world, pointing into the hole). Perception
knows both to a centimetre; the slot leaves a millimetre. So, as the paper does with guarded
moves: `FaceTouch` touches the face beside the hole to fix its depth (two touches: also its
tilt), then `CompliantInsert` comes onto the face, searches the face plane along a spiral
under a constant axial force until the tip drops into the hole, and pushes it to depth with
the wrist soft sideways so the hole's walls centre it.

Force convention as in _compliant.py: the F/T change rotated to the world is what the
environment pushes on the hand with, so the axial push is `-(f - f0) · axis`.
The lateral compliance is `robot.grasping.compliance_matrix` on the tip point's lateral
Jacobian rows (an operational-space impedance about the tip, not the tool origin).
"""

from __future__ import annotations

import numpy as np

from .._spatial import FloatArray, rotation_about_axis, rotation_log
from .._state import RobotState
from ..grasping import compliance_matrix
from ..planning import ResolvedRate
from ._compliant import Command, HandCommand, _Primitive, tool_force_world

BASELINE_FROM, BASELINE_TO = 3, 6  # ticks averaged for the free hand's force baseline


class _Progress:
    """A stall counter: ticks since a value last rose by more than `step` above its best."""

    def __init__(self, step: float, best: float = -np.inf) -> None:
        self.step, self.best, self.ticks = step, best, 0

    def reset(self, best: float = -np.inf) -> None:
        self.best, self.ticks = best, 0

    def update(self, value: float) -> int:
        if value > self.best + self.step:
            self.best, self.ticks = value, 0
        else:
            self.ticks += 1
        return self.ticks


def _unit(v: FloatArray, what: str) -> FloatArray:
    a = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(a)) if a.shape == (3,) else 0.0
    if not (np.all(np.isfinite(a)) and n > 1e-9):
        raise ValueError(f"{what} must be a finite non-zero 3-vector, got {np.asarray(v).tolist()}")
    return a / n


def face_basis(axis_world: FloatArray, u_hint: FloatArray | None = None) -> FloatArray:
    """(u, v): two unit vectors spanning the plane normal to `axis_world` (u along the
    hint's part in that plane, else along whichever world axis is least parallel)."""
    a = _unit(axis_world, "axis_world")
    h = None if u_hint is None else np.asarray(u_hint, dtype=float)
    if h is None or np.linalg.norm(h - (h @ a) * a) < 1e-6:
        h = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = h - (h @ a) * a
    u /= np.linalg.norm(u)
    v = np.array([a[1] * u[2] - a[2] * u[1], a[2] * u[0] - a[0] * u[2], a[0] * u[1] - a[1] * u[0]])
    return np.stack([u, v])


class _TipPrimitive(_Primitive):
    """A primitive that moves a held tool's tip: a 3-D force filter and baseline, the tip's
    position, tip velocities turned into tool twists, and the tip's lateral compliance."""

    def __init__(
        self,
        rr: ResolvedRate,
        hand: HandCommand | None,
        axis_world: FloatArray,
        tip_tool_m: FloatArray,
        u_hint: FloatArray | None = None,
    ) -> None:
        super().__init__(rr)
        self.hand = hand
        self.axis = _unit(axis_world, "axis_world")
        self.uv = face_basis(self.axis, u_hint)
        tip = np.asarray(tip_tool_m, dtype=float)
        if tip.shape != (3,) or not np.all(np.isfinite(tip)):
            raise ValueError(f"tip_tool_m must be a finite 3-vector, got {tip.tolist()}")
        self.tip_tool = tip
        self._f3: FloatArray | None = None
        self._bias3: list[FloatArray] = []
        self._base_tick0 = 0  # the baseline is taken over ticks 3..6 after this one

    def _sense(self, state: RobotState) -> tuple[FloatArray, FloatArray]:
        """(T_world_tool, tip position); filters the F/T vector, collects the baseline."""
        T = self._begin(state)
        f = tool_force_world(state)
        self._f3 = f.copy() if self._f3 is None else self._f3 + 0.5 * (f - self._f3)
        if BASELINE_FROM <= self.ticks - self._base_tick0 <= BASELINE_TO:
            self._bias3.append(self._f3.copy())
        return T, T[:3, :3] @ self.tip_tool + T[:3, 3]

    def _rebase(self) -> None:
        """Take a new force baseline over the next ticks (the hand is free again)."""
        self._bias3 = []
        self._base_tick0 = self.ticks

    @property
    def force_on_tip_N(self) -> FloatArray:
        """What the environment pushes the tool with, less the free hand's baseline [N]."""
        if self._f3 is None or not self._bias3:
            return np.zeros(3)
        return self._f3 - np.mean(self._bias3, axis=0)

    @property
    def axial_N(self) -> float:
        """How hard the tip pushes along the axis (into the face) [N]."""
        return float(-self.force_on_tip_N @ self.axis)

    @property
    def lateral_N(self) -> float:
        f = self.force_on_tip_N
        return float(np.linalg.norm(f - (f @ self.axis) * self.axis))

    def _tip_qd(
        self, state: RobotState, T: FloatArray, v_tip: FloatArray, w: FloatArray | None = None
    ) -> FloatArray:
        """Joint velocities moving the tip at `v_tip` while the tool turns at `w` (None: its
        start orientation held)."""
        twist = self._twist(T, np.zeros(3))
        if w is not None:
            twist[3:] = w
        w = twist[3:]
        r = T[:3, :3] @ self.tip_tool
        # v_tool = v_tip - w × r: the tip, not the tool origin, moves at v_tip.
        wxr = np.array(
            [w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]]
        )
        twist[:3] = np.asarray(v_tip, dtype=float) - wxr
        return self.rr.joint_velocity(np.asarray(state.q_arm_rad), twist)

    def _soft(
        self, state: RobotState, T: FloatArray, scale: float, tilt: bool = False
    ) -> FloatArray | None:
        """The servo's stiffness scale softening the tip's motion in the face plane (and with
        `tilt` the tool's rotations about the two face-plane axes: a remote centre of
        compliance at the tip) to `scale` (None: stiff)."""
        if scale >= 1.0:
            return None
        _, J = self.rr.chain.ee_jacobian(np.asarray(state.q_arm_rad, dtype=float))
        Jv, Jw = J[0, :3], J[0, 3:]
        r = T[:3, :3] @ self.tip_tool
        skew = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        J_tip = Jv - skew @ Jw  # the tip point's velocity Jacobian
        rows = self.uv @ J_tip
        if tilt:
            rows = np.vstack([rows, self.uv @ Jw])
        return compliance_matrix(rows, scale)

    def _unwind_tilt(self, state: RobotState, T: FloatArray, gain_1_s: float) -> FloatArray:
        """An angular velocity bringing the reference's tilt (about the face-plane axes) back
        onto the tool's, and holding the roll about the axis at the start's."""
        assert self._T0 is not None
        T_ref = self.rr.chain.ee_pose(np.asarray(state.q_arm_des_rad, dtype=float))[0]
        e = np.asarray(rotation_log(T[:3, :3] @ T_ref[:3, :3].T), dtype=float)
        roll = float(np.asarray(rotation_log(self._T0[:3, :3] @ T[:3, :3].T)) @ self.axis)
        return gain_1_s * (e - (e @ self.axis) * self.axis) + self.k_rot_1_s * roll * self.axis

    def _cmd(
        self,
        state: RobotState,
        T: FloatArray,
        v_tip: FloatArray,
        scale: float = 1.0,
        w: FloatArray | None = None,
        tilt: bool = False,
    ) -> Command:
        return Command(
            self._tip_qd(state, T, v_tip, w), self.hand, self._soft(state, T, scale, tilt)
        )

    def _finish(self, state: RobotState, T: FloatArray, scale: float) -> Command:
        """Done: the hand holds still, soft as it was (the tip stays where the hole put it)."""
        self.done = True
        return Command(np.zeros(7), self.hand, self._soft(state, T, scale))

    def _unwind(self, state: RobotState, T: FloatArray, gain_1_s: float) -> FloatArray:
        """A lateral tip velocity that brings the servo's reference back onto where the tip is
        (a tip held by a wall or by friction leaves the reference ahead of it, pressing)."""
        T_ref = self.rr.chain.ee_pose(np.asarray(state.q_arm_des_rad, dtype=float))[0]
        d = (T[:3, :3] @ self.tip_tool + T[:3, 3]) - (T_ref[:3, :3] @ self.tip_tool + T_ref[:3, 3])
        return gain_1_s * (d - (d @ self.axis) * self.axis)

    def _lateral(self, p: FloatArray, ref: FloatArray) -> FloatArray:
        """The tip's offset from `ref` in the face plane, as (u, v) [m]."""
        return self.uv @ (p - ref)


class FaceTouch(_TipPrimitive):
    """Guarded touches of a face along `axis_world` with the held tip (ARM-S Fig. 8 style).

    For each of `offsets_uv_m` (face-plane offsets (u, v) from the tip's start, see
    `face_basis`) the tip moves there at its start depth, advances along the axis at
    `speed_m_s` until it pushes with `contact_N`, and backs off to the start depth. Results:
    `points_world` (the contacts), `face_s_m` (their mean depth `axis · p`), `normal_world`
    (toward the hand: with one touch -axis; with two the tilt along the line through them;
    with three or more a fitted plane). ``no_contact`` after `max_travel_m` without touching.
    """

    def __init__(
        self,
        rr: ResolvedRate,
        hand: HandCommand | None,
        *,
        axis_world: FloatArray,
        tip_tool_m: FloatArray,
        offsets_uv_m: list[tuple[float, float]] | None = None,
        u_hint: FloatArray | None = None,
        speed_m_s: float = 0.01,
        contact_N: float = 3.0,
        max_travel_m: float = 0.06,
        lateral_m_s: float = 0.03,
    ) -> None:
        super().__init__(rr, hand, axis_world, tip_tool_m, u_hint)
        if not (np.isfinite(contact_N) and contact_N > 0 and speed_m_s > 0 and max_travel_m > 0):
            raise ValueError("contact_N, speed_m_s and max_travel_m must be finite and > 0")
        self.offsets = [np.asarray(o, dtype=float) for o in (offsets_uv_m or [(0.0, 0.0)])]
        if any(o.shape != (2,) or not np.all(np.isfinite(o)) for o in self.offsets):
            raise ValueError(f"offsets_uv_m must be finite (u, v) pairs, got {offsets_uv_m}")
        self.speed_m_s, self.contact_N = speed_m_s, contact_N
        self.max_travel_m, self.lateral_m_s = max_travel_m, lateral_m_s
        self.points_world: list[FloatArray] = []
        self.phase = "move"
        self._i = 0
        self._p0: FloatArray | None = None
        self._touch_ticks = 0
        self._move = _Progress(2e-4)  # on -distance: getting closer by 0.2 mm

    def status(self) -> str:
        return f"touch {self._i + 1}/{len(self.offsets)}: {self.phase}, {self.axial_N:.1f} N"

    @property
    def face_s_m(self) -> float:
        return float(np.mean([p @ self.axis for p in self.points_world]))

    @property
    def normal_world(self) -> FloatArray:
        P = np.asarray(self.points_world)
        if len(P) < 2:
            return -self.axis
        if len(P) == 2:
            e = P[1] - P[0]
            e /= max(float(np.linalg.norm(e)), 1e-12)
            n = -self.axis + (self.axis @ e) * e  # -axis made orthogonal to the touched line
        else:
            n = np.linalg.svd(P - P.mean(axis=0))[2][-1]
        n = n / np.linalg.norm(n)
        return n if n @ self.axis < 0 else -n

    def step(self, state: RobotState) -> Command:
        T, p = self._sense(state)
        if self._p0 is None:
            self._p0 = p.copy()
        p0 = self._p0
        goal = p0 + self.offsets[self._i] @ self.uv
        if self.phase == "move":  # at the start depth, over to the touch point
            e = goal - p
            err = float(np.linalg.norm(e))
            stalled = self._move.update(-err) > 25
            # There, or no longer getting closer within 5 mm (a wrist near a limit): touch here.
            if err < 1e-3 or (err < 5e-3 and stalled):
                self._move.reset()
                self.phase, self._touch_ticks = "touch", 0
                self._rebase()
                return Command(np.zeros(7), self.hand)
            v = 3.0 * e * min(1.0, self.lateral_m_s / max(3.0 * float(np.linalg.norm(e)), 1e-9))
            return self._cmd(state, T, v)
        if self.phase == "touch":
            self._touch_ticks += 1
            if self._touch_ticks > BASELINE_TO and self.axial_N > self.contact_N:
                self.points_world.append(p.copy())
                self.phase = "back"
                return Command(np.zeros(7), self.hand)
            if (p - p0) @ self.axis > self.max_travel_m:
                return self._fail(
                    "no_contact",
                    f"touch {self._i + 1}: advanced {self.max_travel_m * 1e3:.0f} mm, no face",
                )
            lat = goal - p - ((goal - p) @ self.axis) * self.axis
            return self._cmd(state, T, self.speed_m_s * self.axis + 2.0 * lat)
        # back to the start depth
        ds = float((p - p0) @ self.axis)
        if ds < 1e-3:
            self._i += 1
            if self._i >= len(self.offsets):
                self.done = True
                return Command(np.zeros(7), self.hand)
            self.phase = "move"
            return Command(np.zeros(7), self.hand)
        return self._cmd(state, T, -min(0.03, 3.0 * ds + 0.005) * self.axis)


class CompliantInsert(_TipPrimitive):
    """Insert the held tip into a hole: guarded approach, spiral search, compliant push to depth.

    Geometry: `entry_world` is the believed centre of the hole on the face, `axis_world` points
    into it; `face_s_m` (optional) the face's depth `axis · p` as a touch measured it. The
    depth reached is the tip's advance past the face, `axis · p_tip - face_s` (relative to a
    touch, so calibration and encoder errors cancel).

    Phases (`phase`):
      "approach": to the entry line (laterally), then along the axis at `fast_m_s` until
        `guard_m` before the expected face and at `speed_m_s` after, until the tip pushes with
        `contact_N` (the face; it fixes face_s when none was given). A tip that passes the
        known face by `drop_m` without contact went straight in: "insert".
      "search": the axial force is held at `push_N` (admittance along the axis; light: the
        wrist is soft sideways at the tip, ~800 N/m, and at 5 N the face friction made the tip
        stick and then jump over the hole) while the tip
        follows an Archimedean spiral (pitch `search_pitch_m`, at `search_speed_m_s`) in the
        face plane around the contact. Sinking `pause_m` past the face or a lateral force over
        `rim_N` halts the spiral for up to `pause_s` (the rim is caught: the tip is made soft
        sideways and the servo's reference brought back onto it); sinking `drop_m` is the drop
        into the hole: "insert". Without search (`search=False`) the tip only pushes where it
        landed.
      "insert": push at `insert_N` with the tip soft sideways (`insert_scale` of the servo's
        stiffness), no lateral command, so the hole's walls centre it; done at `depth_m` past
        the face (within `depth_tol_m`), or stalled deeper than `bottom_m` (the stroke's
        stop, e.g. a key's shoulder on the face). With `insert_tilt` the tool's tilt about the
        face-plane axes is soft too and its reference follows the walls' push (a remote
        centre of compliance at the tip: a long blade held stiff in tilt wedged).

    Failures: ``no_contact`` (`max_approach_m` past the expected face with neither contact nor
    a known face), ``not_inserted`` (the spiral reached `search_radius_m`, or — without search —
    the tip stalled on the face), ``jammed`` (in the hole but stalled `stall_s` short of
    depth), ``force_limit`` (the axial push passed `max_force_N` or the lateral `max_lateral_N`).
    """

    def __init__(
        self,
        rr: ResolvedRate,
        hand: HandCommand | None,
        *,
        axis_world: FloatArray,
        entry_world: FloatArray,
        tip_tool_m: FloatArray,
        depth_m: float,
        face_s_m: float | None = None,
        u_hint: FloatArray | None = None,
        search: bool = True,
        speed_m_s: float = 0.01,
        fast_m_s: float = 0.04,
        guard_m: float = 0.015,
        max_approach_m: float = 0.03,
        contact_N: float = 2.5,
        push_N: float = 2.0,
        insert_N: float = 5.0,
        max_force_N: float = 40.0,
        max_lateral_N: float = 30.0,
        admittance_m_s_N: float = 0.002,
        max_axial_m_s: float = 0.015,
        search_radius_m: float = 0.006,
        search_pitch_m: float = 0.0012,
        search_speed_m_s: float = 0.005,
        search_gain_1_s: float = 8.0,
        pause_m: float = 0.0006,
        pause_s: float = 0.4,
        rim_N: float = 10.0,
        unwind_above_N: float = 3.0,
        drop_m: float = 0.002,
        insert_scale: float = 0.15,
        depth_tol_m: float = 0.001,
        bottom_m: float | None = None,
        stall_s: float = 2.0,
        insert_tilt: bool = False,
        tick_s: float = 0.02,
    ) -> None:
        super().__init__(rr, hand, axis_world, tip_tool_m, u_hint)
        self.bottom_m = bottom_m
        self.insert_tilt = insert_tilt
        for name, v in (
            ("depth_m", depth_m),
            ("contact_N", contact_N),
            ("push_N", push_N),
            ("insert_N", insert_N),
            ("search_pitch_m", search_pitch_m),
            ("search_speed_m_s", search_speed_m_s),
            ("drop_m", drop_m),
        ):
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be finite and > 0, got {v}")
        if not 0.0 < insert_scale <= 1.0:
            raise ValueError(f"insert_scale must be in (0, 1], got {insert_scale}")
        e = np.asarray(entry_world, dtype=float)
        if e.shape != (3,) or not np.all(np.isfinite(e)):
            raise ValueError(f"entry_world must be a finite 3-vector, got {e.tolist()}")
        self.entry = e
        self.depth_m = float(depth_m)
        self.face_s = None if face_s_m is None else float(face_s_m)
        self.face_known = face_s_m is not None
        self.search = search
        self.speed_m_s, self.fast_m_s, self.guard_m = speed_m_s, fast_m_s, guard_m
        self.max_approach_m = max_approach_m
        self.contact_N, self.push_N, self.insert_N = contact_N, push_N, insert_N
        self.max_force_N, self.max_lateral_N = max_force_N, max_lateral_N
        self.admittance, self.max_axial = admittance_m_s_N, max_axial_m_s
        self.search_radius_m, self.pitch = search_radius_m, search_pitch_m
        self.search_speed, self.search_gain_1_s = search_speed_m_s, search_gain_1_s
        self.pause_m, self.pause_ticks = pause_m, max(1, round(pause_s / tick_s))
        self.rim_N, self.unwind_above_N = rim_N, unwind_above_N
        self.drop_m, self.insert_scale, self.depth_tol = drop_m, insert_scale, depth_tol_m
        self.stall_ticks = max(1, round(stall_s / tick_s))
        self.tick_s = tick_s
        self.phase = "approach"
        self.contact_uv: FloatArray | None = None  # the tip's face-plane position at contact
        self.engaged_uv: FloatArray | None = None  # ... where it dropped in
        self.spiral_m = 0.0  # the search's radius so far
        self.depth_reached_m = 0.0
        self.peak_axial_N = 0.0
        self._theta = 0.0
        self._recent: list[float] = []  # the last `drop_window` sinks while searching
        self.drop_window = max(2, round(0.6 / tick_s))
        self._paused = 0
        self._set_N = 0.0
        self._deeper = _Progress(1e-3)  # the tip's depth s, gaining 1 mm

    def status(self) -> str:
        return (
            f"{self.phase}: {self.axial_N:.1f} N axial, depth {self.depth_reached_m * 1e3:.1f} "
            f"of {self.depth_m * 1e3:.0f} mm, spiral {self.spiral_m * 1e3:.1f} mm"
        )

    @property
    def search_offset_m(self) -> float:
        """How far from the first contact the tip dropped in (0: where it landed) [m]."""
        if self.contact_uv is None or self.engaged_uv is None:
            return 0.0
        return float(np.linalg.norm(self.engaged_uv - self.contact_uv))

    def _axial_v(self, target_N: float) -> float:
        self._set_N = min(target_N, self._set_N + 60.0 * self.tick_s)  # a ramp, not a step
        v = self.admittance * (self._set_N - self.axial_N)
        return float(np.clip(v, -self.max_axial, self.max_axial))

    def step(self, state: RobotState) -> Command:
        T, p = self._sense(state)
        s = float(p @ self.axis)
        s_entry = float(self.entry @ self.axis)
        uv = self._lateral(p, self.entry)
        f_ax = self.axial_N
        self.peak_axial_N = max(self.peak_axial_N, f_ax)
        if self.ticks > BASELINE_TO:
            if f_ax > self.max_force_N:
                return self._fail(
                    "force_limit", f"{self.phase}: pushed {f_ax:.0f} N along the axis"
                )
            if self.lateral_N > self.max_lateral_N:
                return self._fail(
                    "force_limit", f"{self.phase}: {self.lateral_N:.0f} N across the axis"
                )
        if self.face_s is not None:
            self.depth_reached_m = max(self.depth_reached_m, s - self.face_s)
        if self.phase == "approach":
            return self._approach(state, T, s, s_entry, uv)
        assert self.face_s is not None
        sink = s - self.face_s
        if self.phase == "search":
            return self._search(state, T, s, sink, uv)
        return self._insert(state, T, s, sink)

    def _approach(
        self, state: RobotState, T: FloatArray, s: float, s_entry: float, uv: FloatArray
    ) -> Command:
        s_face = self.face_s if self.face_s is not None else s_entry
        if self.ticks > BASELINE_TO and self.axial_N > self.contact_N:
            self.contact_uv = uv.copy()
            if self.face_s is None:
                self.face_s = s
            self._set_N = self.axial_N
            self.phase = "search" if self.search else "insert"
            self._deeper.reset(s)
            return Command(np.zeros(7), self.hand)
        if self.face_known and s > s_face + self.drop_m:
            self.contact_uv = self.engaged_uv = uv.copy()
            self.phase = "insert"
            self._deeper.reset(s)
            return Command(np.zeros(7), self.hand)
        if s > s_face + self.max_approach_m:
            return self._fail(
                "no_contact",
                f"the tip went {(s - s_face) * 1e3:.0f} mm past the expected face, no contact",
            )
        gap = s_face - s
        v = (
            self.speed_m_s
            if gap < self.guard_m
            else min(self.fast_m_s, self.speed_m_s + 3.0 * (gap - self.guard_m))
        )
        v_lat = -3.0 * (uv @ self.uv)  # onto the entry line
        return self._cmd(state, T, v * self.axis + v_lat)

    def _search(
        self, state: RobotState, T: FloatArray, s: float, sink: float, uv: FloatArray
    ) -> Command:
        v_ax = self._axial_v(self.push_N) * self.axis
        # A drop is a quick sink, measured from the lowest of the last ~0.6 s: a held key
        # creeps back in the fingers under the push (a millimetre in ten seconds), which a
        # sink measured from the first contact took for the drop.
        self._recent = [*self._recent, sink][-self.drop_window :]
        sink = sink - min(self._recent)
        if sink > self.drop_m:
            self.engaged_uv = uv.copy()
            self.phase = "insert"
            self._deeper.reset(s)
            return self._insert(state, T, s, sink)
        caught = sink > self.pause_m or self.lateral_N > self.rim_N
        if caught and self._paused < self.pause_ticks:
            # The tip caught a rim: soft sideways, the reference brought back onto the tip so
            # the hole's wall is not pushed on, it may sink before the spiral moves on.
            self._paused += 1
            return self._cmd(state, T, v_ax + self._unwind(state, T, 10.0), self.insert_scale)
        if not caught:
            self._paused = 0
        # Archimedean spiral r = b θ at a constant tip speed: dθ/dt = v / sqrt(r² + b²).
        b = self.pitch / (2.0 * np.pi)
        r = b * self._theta
        if r > self.search_radius_m:
            return self._fail(
                "not_inserted",
                f"searched {self.search_radius_m * 1e3:.0f} mm around the contact, no hole",
            )
        dtheta = self.search_speed / np.hypot(r, b) * self.tick_s
        self._theta += dtheta
        self.spiral_m = b * self._theta
        c, sn = np.cos(self._theta), np.sin(self._theta)
        # d/dt of b θ (cos θ, sin θ) in the face plane, fed forward, plus a pull onto the
        # spiral's point: face friction holds the tip back, and the wrist's lateral stiffness
        # at a tip 0.25 m out is a few hundred N/m, so the feedforward alone left it stuck.
        d_uv = b * np.array([c - self._theta * sn, sn + self._theta * c]) * dtheta / self.tick_s
        assert self.contact_uv is not None
        target = self.contact_uv + self.spiral_m * np.array([c, sn])
        pull = self.search_gain_1_s * (target - uv)
        return self._cmd(state, T, v_ax + (d_uv + pull) @ self.uv)

    def _insert(self, state: RobotState, T: FloatArray, s: float, sink: float) -> Command:
        if sink >= self.depth_m - self.depth_tol:
            return self._finish(state, T, self.insert_scale)
        if self._deeper.update(s) >= self.stall_ticks:
            if self.bottom_m is not None and sink >= self.bottom_m:
                # stopped by what ends the stroke (a key's collar on the face)
                return self._finish(state, T, self.insert_scale)
            if sink < self.drop_m:
                return self._fail(
                    "not_inserted",
                    f"pressed {self.axial_N:.0f} N on the face, {sink * 1e3:.1f} mm in: no hole",
                )
            return self._fail(
                "jammed",
                f"stuck {sink * 1e3:.1f} mm in of {self.depth_m * 1e3:.0f} at {self.axial_N:.0f} N",
            )
        v = self._axial_v(self.insert_N) * self.axis
        w = None
        if self.lateral_N > self.unwind_above_N:
            # The walls press on the tip: let the reference follow it until they don't (always
            # following let a key that pivots in the fingers walk the hand away sideways).
            v = v + self._unwind(state, T, 10.0)
            if self.insert_tilt:
                w = self._unwind_tilt(state, T, 5.0)
        return self._cmd(state, T, v, self.insert_scale, w, self.insert_tilt)


class CompliantTurn(_TipPrimitive):
    """Turn the held tip about the hole's axis (a key in its cylinder) by `angle_rad`.

    The tool turns about `axis_world` through the tip (right-handed: positive turns
    counter-clockwise looking down the axis from its tip), at `speed_rad_s` slowing over the
    last `slow_rad`; the tip is held where it started but soft sideways (`scale` of the
    servo's stiffness, the reference brought back onto it), so the cylinder's bore, not the
    arm, sets the key's axis; a light push of `hold_N` along the axis keeps it seated. The
    angle turned is measured on the tool's orientation (forward kinematics). Done at
    `angle_rad` (within `tol_rad`), or stalled past `stop_rad` (the mechanism's end stop).
    ``not_turned``: no `stall_rad` of progress for `stall_s`
    (the cylinder holds: the key is not in to depth, or the wrong way). ``force_limit``: the
    tip pushed sideways with more than `max_lateral_N`.
    """

    def __init__(
        self,
        rr: ResolvedRate,
        hand: HandCommand | None,
        *,
        axis_world: FloatArray,
        tip_tool_m: FloatArray,
        angle_rad: float,
        speed_rad_s: float = 0.5,
        slow_rad: float = 0.3,
        hold_N: float = 2.0,
        admittance_m_s_N: float = 0.002,
        scale: float = 0.3,
        tol_rad: float = 0.02,
        stall_rad: float = 0.02,
        stall_s: float = 1.5,
        max_lateral_N: float = 40.0,
        stop_rad: float | None = None,
        tick_s: float = 0.02,
    ) -> None:
        super().__init__(rr, hand, axis_world, tip_tool_m)
        self.stop_rad = stop_rad
        if not (np.isfinite(angle_rad) and 0.0 < abs(angle_rad) <= np.pi):
            raise ValueError(f"angle_rad must be in (0, pi] in size, got {angle_rad}")
        if not 0.0 < scale <= 1.0:
            raise ValueError(f"scale must be in (0, 1], got {scale}")
        self.angle_rad, self.speed, self.slow_rad = float(angle_rad), speed_rad_s, slow_rad
        self.hold_N, self.admittance, self.scale = hold_N, admittance_m_s_N, scale
        self.tol_rad, self.stall_rad = tol_rad, stall_rad
        self.stall_ticks = max(1, round(stall_s / tick_s))
        self.max_lateral_N = max_lateral_N
        self.turned_rad = 0.0
        self._R0: FloatArray | None = None
        self._turning = _Progress(stall_rad, 0.0)  # the angle turned the asked way

    def status(self) -> str:
        return (
            f"turned {np.degrees(self.turned_rad):.0f} of {np.degrees(self.angle_rad):.0f} deg, "
            f"{self.lateral_N:.1f} N sideways"
        )

    def step(self, state: RobotState) -> Command:
        T, _p = self._sense(state)
        if self._R0 is None:
            self._R0 = T[:3, :3].copy()
        sign = 1.0 if self.angle_rad > 0 else -1.0
        rot = _rotvec(T[:3, :3] @ self._R0.T)
        self.turned_rad = float(rot @ self.axis)
        left = abs(self.angle_rad) - sign * self.turned_rad
        if left <= self.tol_rad:
            return self._finish(state, T, self.scale)
        if self.ticks > BASELINE_TO and self.lateral_N > self.max_lateral_N:
            return self._fail("force_limit", f"{self.lateral_N:.0f} N sideways while turning")
        if self._turning.update(sign * self.turned_rad) >= self.stall_ticks:
            if self.stop_rad is not None and sign * self.turned_rad >= self.stop_rad:
                return self._finish(state, T, self.scale)  # the mechanism's end stop
            return self._fail(
                "not_turned", f"stuck at {np.degrees(self.turned_rad):.0f} deg: the cylinder holds"
            )
        omega = sign * min(self.speed, self.speed * max(left, 0.05) / self.slow_rad)
        # The turn about the axis, and the tool's other two rotations held at the start's.
        R_goal = _axis_rotation(self.axis, self.turned_rad) @ self._R0
        w_hold = self.k_rot_1_s * _rotvec(R_goal @ T[:3, :3].T)
        w = omega * self.axis + (w_hold - (w_hold @ self.axis) * self.axis)
        push = self.admittance * (self.hold_N - self.axial_N)
        v = float(np.clip(push, -0.01, 0.01)) * self.axis + self._unwind(state, T, 10.0)
        return self._cmd(state, T, v, self.scale, w)


def _rotvec(R: FloatArray) -> FloatArray:
    return np.asarray(rotation_log(R), dtype=float)


def _axis_rotation(axis: FloatArray, angle_rad: float) -> FloatArray:
    return np.asarray(rotation_about_axis(axis, angle_rad), dtype=float)
