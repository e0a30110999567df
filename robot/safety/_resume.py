"""How navigation lives with the safety layer: it holds while the vehicle is in a protective
stop and resumes on the rest of its route, re-timed.

The tracking MPC follows its reference in time, so a vehicle held by the safety layer (stopped,
or capped to the warning speed) falls behind it and would soon count as `lost`. `SafetyPause`
watches the World's `SafetyStatus` for a navigation loop: in a protective stop it says `hold`
(the loop stops calling the MPC; the drive keeps the last command, so the field stays sized for
the speed the vehicle wants, and the stop lasts while someone stands in it); once released, or
when the cap changes or the vehicle lags its reference by `LAG_M`, it hands the navigator the
rest of the route from the nearest reference sample, re-timed from the current speed under
the cap (`resume_reference`). A stop longer than `timeout_s` says `timeout`: the task fails
with `safety_stop`.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from .._spatial import FloatArray
from ..navigation._smoothing import Reference

LAG_M = 0.2  # re-time once the vehicle is this far from where its reference is now
SEARCH_WINDOW_S = 4.0  # the nearest sample is sought within this of the reference's clock
STOP_TIMEOUT_S = 60.0
RESUME_ACCEL_M_S2 = 0.64  # the reference's own acceleration (80 % of the drive's)


def resume_reference(
    ref: Reference,
    t_ref_s: float,
    pose: FloatArray,
    speed_m_s: float,
    speed_cap_m_s: float | None = None,
    window_s: float = SEARCH_WINDOW_S,
    accel_m_s2: float = RESUME_ACCEL_M_S2,
) -> Reference:
    """The rest of `ref` from its sample nearest `pose` (sought within `window_s` of the
    reference time `t_ref_s`, so a route that passes a place twice resumes at the right
    pass), re-timed: speeds start at the vehicle's `speed_m_s`, never exceed the old profile
    or the cap, and change at most at `accel_m_s2`."""
    t = ref.t_s
    sel = np.nonzero(np.abs(t - t_ref_s) <= window_s)[0]
    if sel.size == 0:
        sel = np.arange(len(t))
    k = int(sel[np.argmin(np.hypot(*(ref.poses[sel, :2] - np.asarray(pose)[:2]).T))])
    poses = ref.poses[k:].copy()
    v_old = ref.speed_m_s[k:]
    if len(poses) < 2:  # at the end already: stand there
        poses = np.vstack([poses, poses])
        v_old = np.zeros(2)
        k = len(ref.t_s) - 2 if len(ref.t_s) >= 2 else 0
    curv = ref.curvature_1_m[k : k + len(poses)]
    steer = ref.steer_rad[k : k + len(poses)]
    if len(curv) < len(poses):
        curv = np.resize(curv, len(poses))
        steer = np.resize(steer, len(poses))
    ds = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    vmag = np.abs(v_old).astype(float)
    if speed_cap_m_s is not None:
        vmag = np.minimum(vmag, speed_cap_m_s)
    vmag[0] = min(abs(float(speed_m_s)), vmag[0]) if vmag[0] > 0 else 0.0
    for i in range(1, len(vmag)):
        vmag[i] = min(vmag[i], math.sqrt(vmag[i - 1] ** 2 + 2 * accel_m_s2 * ds[i - 1]))
    for i in range(len(vmag) - 2, -1, -1):
        vmag[i] = min(vmag[i], math.sqrt(vmag[i + 1] ** 2 + 2 * accel_m_s2 * ds[i]))
    old_dt = np.diff(ref.t_s[k : k + len(poses)]) if k + len(poses) <= len(ref.t_s) else None
    pair = vmag[1:] + vmag[:-1]
    dt = 2.0 * ds / np.maximum(pair, 1e-3)
    if old_dt is not None and len(old_dt) == len(dt):
        dt = np.where(pair < 1e-6, old_dt, np.maximum(dt, old_dt))
    t_new = np.concatenate([[0.0], np.cumsum(dt)])
    return Reference(t_new, poses, np.sign(v_old) * vmag, curv, steer)


class SafetyPause:
    """A navigation loop's view of the safety layer (see the module docstring). `check()`
    once per tick, before tracking: 'go', 'hold' or 'timeout'."""

    def __init__(self, world: Any, nav: Any, timeout_s: float = STOP_TIMEOUT_S) -> None:
        self.world, self.nav, self.timeout_s = world, nav, float(timeout_s)
        self._ref: Reference | None = None
        self._t0 = 0.0
        self._stop_t: float | None = None
        self._stop_ref_t = 0.0
        self._cap: float | None = None
        self.holds = 0  # protective stops this loop waited out
        self.retimed = 0

    def _adopt(self, now: float) -> None:
        ref = self.nav.reference
        if ref is not self._ref:
            self._ref, self._t0 = ref, now

    def _retime(self, now: float, t_ref: float, cap: float | None) -> None:
        nav = self.nav
        if self._ref is None:
            return
        odo = self.world.read_sensor("odometry")
        new = resume_reference(self._ref, t_ref, nav.pose, odo.speed_m_s, cap)
        nav.follow(new, nav.mpc.config if nav.mpc is not None else None)
        self._ref, self._t0, self._cap = nav.reference, now, cap
        self.retimed += 1

    def check(self) -> Literal["go", "hold", "timeout"]:
        status = self.world.safety_status()
        if status is None:
            return "go"
        now = float(self.world.now())
        self._adopt(now)
        if status.state == "protective_stop":
            if self._stop_t is None:
                self._stop_t, self._stop_ref_t = now, now - self._t0
                self.holds += 1
            return "timeout" if now - self._stop_t > self.timeout_s else "hold"
        if self._ref is None or self.nav.mpc is None:
            self._stop_t = None
            return "go"
        cap = status.speed_cap_m_s
        if self._stop_t is not None:  # released: the rest of the route, from rest
            t_ref = self._stop_ref_t
            self._stop_t = None
            self._retime(now, t_ref, cap)
        elif cap != self._cap:
            self._retime(now, now - self._t0, cap)
        else:
            along, cross, _ = self.nav.mpc.errors(now - self._t0, self.nav.pose)
            if cap is not None and math.hypot(along, cross) > LAG_M:
                self._retime(now, now - self._t0, cap)
        return "go"

    @property
    def stopped_for_s(self) -> float:
        return 0.0 if self._stop_t is None else float(self.world.now()) - self._stop_t
