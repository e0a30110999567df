"""The compliant grasp (phase "grasp"): land the fingertips, close, lift — judged on truth.

Each is a robot.manipulation primitive run by `controller_leaf`. A grasp that fails while the
localised pose was more than MISLOCALIZED_M off is classified ``mislocalized``.
"""

from __future__ import annotations

import numpy as np

from behaviors import Behavior, Node
from robot.manipulation import CompliantGrasp, CompliantPlacement, LinearMove

from ..skills import controller_leaf
from ._record import GraspRun

LIFT_MIN_M = 0.05
MISLOCALIZED_M = 0.02
LAND_TIMEOUT_S = 8.0
CLOSE_TIMEOUT_S = 6.0
LIFT_TIMEOUT_S = 6.0
LAND_SPEED_M_S = 0.08  # a side or "none" landing: straight to the grasp pose


def grasp_phases(g: GraspRun) -> Node:
    return _land(g) & _close(g) & _lift(g)


def _land(g: GraspRun) -> Behavior:
    st = g.strategy

    def make() -> LinearMove | CompliantPlacement:
        T_grasp = g.rec.grasp()
        if st.side or st.landing == "none":
            return LinearMove(g.rr(), T_grasp[:3, 3], speed_m_s=LAND_SPEED_M_S, hand=g.hand_open)
        return CompliantPlacement(g.rr(), g.hand_open, expected_z_m=float(T_grasp[2, 3]))

    def landed(prim: LinearMove | CompliantPlacement) -> bool:
        # The free hand's F/T baseline (a placement measures it before touching down): the
        # retreat tells a hooked object from fingertips that pressed on it by this.
        g.rec.free_f_z_N = prim.free_force_z_N if isinstance(prim, CompliantPlacement) else None
        return True

    return controller_leaf(
        g.ctx, "compliant_landing", make, LAND_TIMEOUT_S, phase="grasp", on_done=landed
    )


def _close(g: GraspRun) -> Behavior:
    st = g.strategy

    def make() -> CompliantGrasp:
        return CompliantGrasp(
            g.rr(),
            st.spread_rad,
            torque_scale=st.torque_scale,
            close_rate_rad_s=st.close_rate_rad_s,
            prox_max_rad=np.array(st.prox_max_rad),
            keep_contact=st.keep_contact and not st.side,
        )

    def closed(prim: CompliantGrasp) -> bool:
        g.rec.z_grasp_m = float(g.world.state().T_world_ee[2, 3])
        g.ctx.result["fingers_in_contact"] = prim.contact.tolist()
        return True

    return controller_leaf(
        g.ctx, "compliant_grasp", make, CLOSE_TIMEOUT_S, phase="grasp", on_done=closed
    )


def _lift(g: GraspRun) -> Behavior:
    ctx, world, obj, rec = g.ctx, g.world, g.obj, g.rec

    def make() -> LinearMove:
        p0 = world.state().T_world_ee[:3, 3]
        return LinearMove(g.rr(), p0 + np.array([0, 0, g.strategy.lift_m]), hand=g.hand_closed)

    def lifted(_: LinearMove) -> bool:
        pos, _q = world.object_pose(obj)
        rise = float(pos[2] - rec.z0_m)
        ctx.result["lift_m"] = rise
        if rise < LIFT_MIN_M:
            detail = f"{obj} rose {rise * 100:.1f} cm, not 5"
            if rec.loc_err_m > MISLOCALIZED_M:
                return ctx.fail(
                    "mislocalized", f"{detail} (localised {rec.loc_err_m * 1e3:.0f} mm off)"
                )
            return ctx.fail("slipped", detail)
        # On t_total_s's clock: simulated seconds plus the compute the robot waited for
        # (fast mode stops simulated time while perception and planning run).
        waited = sum(ctx.timings[k]["wall_s"] for k in ("perception", "planning"))
        ctx.result["t_lifted_sim_s"] = world.now() - rec.t0_s
        ctx.result["t_lifted_s"] = world.now() - rec.t0_s + waited
        ctx.blackboard["object_in_hand"] = True
        return True

    return controller_leaf(g.ctx, "lift", make, LIFT_TIMEOUT_S, phase="grasp", on_done=lifted)
