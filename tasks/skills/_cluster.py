"""Cluster grasping leaves (APPLE II-C, Fig. 4): sense the cluster, approach it reactively,
grasp one item with the belt gripper under a soft wrist, lift it.

Blackboard entries: "cluster_view" (the palm camera's world-frame points and its centre),
"cluster" (the ClusterDetection; its `to_dict()` under "cluster_detection" for the console),
"grasp_log" (what the grasp sequence saw: gap, separation, currents).
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from behaviors import Announce, Behavior, Node
from robot import BeltGripper, RobotState
from robot.grasping import (
    ArmLimits,
    CartesianImpedance,
    Envelope,
    KinematicState,
    ReactiveConfig,
    ReactiveController,
    cluster_envelope,
    scene_from_world,
)
from robot.manipulation import Command
from robot.perception import ClusterDetection, Good, PerceptionError, detect_cluster
from robot.scenes import PRODUCTS

from .._context import TaskContext
from ._controller import controller_leaf
from ._reactive import EnvelopeReach

CAMERA = "palm_depth"
PRE_DEPTH_M = (-0.10, -0.06)  # pre-grasp: the palm origin this far before c along v
PRE_CONE_DEG = 12.0  # FACTS: 8-10 deg cones from a far start made the first step infeasible
GRASP_CONE_DEG = 12.0
HEIGHT_BAND_M = 0.015
LATERAL_HALF_M = 0.008
SHOULDER_BODY = "iiwa_link2"
TICK_S = 0.02


def goods() -> dict[str, Good]:
    """What perception may find on the platform: the warehouse products' cans."""
    return {k: Good(k, v.diameter_m, v.height_m) for k, v in PRODUCTS.items()}


def belt_gripper(ctx: TaskContext) -> BeltGripper:
    g = ctx.world.gripper
    if not isinstance(g, BeltGripper):
        raise TypeError(f"cluster grasping needs the belt gripper, robot has {type(g).__name__}")
    return g


def sense_cluster_skill(ctx: TaskContext) -> Behavior:
    """Capture the palm camera's depth view (through the believed extrinsics)."""

    def run() -> bool:
        with ctx.phase("perception"):
            w = ctx.world
            ctx.blackboard["cluster_view"] = (
                w.point_cloud(CAMERA),
                w.T_world_camera(CAMERA)[:3, 3].copy(),
            )
        return True

    return Behavior(run, name="capture_palm_depth")


def detect_cluster_skill(ctx: TaskContext, product: str | None) -> Behavior:
    """Worker leaf: the view → the cluster, its footprint and the edge item (reason
    ``not_found`` when there is none, or it is not the product asked for)."""
    w = ctx.world
    surface = w.surface()
    surface_z = surface.top_z_m
    shoulder = w.body_pose(SHOULDER_BODY)[:2, 3].copy()
    sigma, seed = w.realism.depth_noise_sigma_m, w.seed

    def run() -> bool:
        with ctx.phase("perception"):
            points, cam = ctx.blackboard["cluster_view"]
            try:
                det = detect_cluster(
                    points,
                    surface_z,
                    goods(),
                    shoulder,
                    camera_xyz_m=cam,
                    sigma_m=sigma,
                    seed=seed,
                    surface_center_xy_m=np.array(surface.center_xy_m),
                    surface_half_xy_m=np.array(surface.half_xy_m),
                )
            except PerceptionError as exc:
                return ctx.fail("not_found", f"detect_cluster: {exc}")
        if product is not None and det.product != product:
            return ctx.fail(
                "not_found", f"detect_cluster: the cluster is {det.product}, not {product}"
            )
        ctx.blackboard["cluster"] = det
        ctx.blackboard["cluster_detection"] = det.to_dict()
        ctx.result.update(product=det.product, cluster_points=det.n_points)
        return True

    return Behavior(run, name="detect_cluster", worker=True)


def cluster_envelopes(det: ClusterDetection, grasp_height_m: float) -> tuple[Envelope, Envelope]:
    """(pre-grasp, grasp) Fig. 3(c) envelopes for the belt gripper: palm x (the fingers' wrap
    axis) vertical, approach z along v; the grasp one puts the palm origin just before the
    item's centre, the pre-grasp one 6-10 cm before the cluster."""
    r = det.item_radius_m
    c = det.closest_point_m.copy()
    c[2] = det.surface_z_m + grasp_height_m
    common: dict[str, Any] = dict(
        height_m=(0.0, HEIGHT_BAND_M), lateral_half_width_m=LATERAL_HALF_M, vertical_axis=0
    )
    pre = cluster_envelope(
        c,
        det.approach_dir,
        depth_m=PRE_DEPTH_M,
        approach_cone_deg=PRE_CONE_DEG,
        axis_cone_deg=PRE_CONE_DEG,
        **common,
    )
    grasp = cluster_envelope(
        c,
        det.approach_dir,
        depth_m=(r - 0.02, r),
        approach_cone_deg=GRASP_CONE_DEG,
        axis_cone_deg=GRASP_CONE_DEG,
        **common,
    )
    return pre, grasp


def arm_limits(ctx: TaskContext) -> ArmLimits:
    """The arm's joint position, speed and acceleration limits, for the reactive controller."""
    lim, arm = ctx.world.limits, ctx.world.robot_spec.arm_slice
    return ArmLimits(lim.q_lower[arm], lim.q_upper[arm], lim.v_max[arm], lim.a_max[arm])


def approach_cluster_skill(
    ctx: TaskContext,
    stage: str,
    envelope: Callable[[], Envelope],
    *,
    avoid_goods: bool,
    timeout_s: float,
) -> Behavior:
    """Reach an envelope with the reactive stack of tasks (joint limits, collisions, smoothing,
    envelope, posture). With `avoid_goods` the goods are obstacles (the pre-grasp approach);
    without, only the platform is: the fingers go in among the cluster on purpose, as APPLE's
    do (contact is what the grasp exploits)."""

    def make() -> EnvelopeReach:
        w = ctx.world
        env = envelope()
        scene = scene_from_world(w) if avoid_goods else scene_from_world(w, exclude=w.objects)
        ctl = ReactiveController(
            w.robot,
            env,
            arm_limits(ctx),
            scene=scene,
            q_ref_arm=w.state().q_arm_rad,
            config=ReactiveConfig(dt_s=TICK_S),
        )
        ctx.blackboard["envelope_segments"] = env.wire().tolist()
        return EnvelopeReach(ctl, env, timeout_s)

    def reached(reach: EnvelopeReach) -> bool:
        ctx.result[f"{stage}_s"] = reach.reach_s
        return True

    return controller_leaf(ctx, stage, make, timeout_s, on_done=reached, make_failure="unreachable")


@dataclass(frozen=True)
class GraspSettings:
    """The Fig. 4 sequence's set points (currents as fractions of the motor's maximum)."""

    low_current: float = 0.15
    high_current: float = 1.0
    wrist_stiffness: float = 0.05  # horizontal Cartesian stiffness scale while grasping
    belt_speed_rad_s: float = 20.0
    separate: bool = True
    # A gap this many diameters wide reads as two items. It cannot tell a finger resting on a
    # neighbour's edge from two items (1.57 d was two, 1.68 d one, in the realistic campaign):
    # a short separation (1 s; 2 s pushed a lone item out) costs little when it was one.
    two_items_gap_factor: float = 1.5
    stop_rate_rad_s: float = 0.05  # opening-angle rate below which the fingers have stopped
    close_timeout_s: float = 1.5
    separate_s: float = 1.0
    pull_in_max_s: float = 1.2  # 2.0 dragged a neighbour in with the item and tipped it
    pull_in_min_s: float = 0.5
    hold_s: float = 0.4


def grasp_sequence_skill(
    ctx: TaskContext, settings: GraspSettings, item_diameter_m: Callable[[], float]
) -> Behavior:
    """Fig. 4: soft wrist; close on a low current until the encoder stops; if the finger gap
    says two items (of `item_diameter_m()`, read when the leaf starts), run the belts in
    opposite directions and close again; pull in until the belts block; close on a high
    current. Reasons: ``not_grasped`` (the fingers closed on nothing), ``estop``."""
    s = settings

    def run() -> Generator[None, None, bool]:
        w = ctx.world
        g = belt_gripper(ctx)
        d = float(item_diameter_m())
        imp = CartesianImpedance(s.wrist_stiffness)
        log: dict[str, Any] = {"separated": False}
        ctx.blackboard["grasp_log"] = log

        def soft() -> None:
            st = w.state()
            S = imp.stiffness_scale(KinematicState(w.robot, st.q_rad))
            w.set_arm_velocity(np.zeros(len(st.q_arm_rad)), st.q_arm_rad, S)

        def wait(seconds: float) -> Generator[None, None, bool]:
            t_end = w.now() + seconds
            while w.now() < t_end - 1e-9:
                if w.estopped:
                    return False
                yield
            return True

        def close_until_stopped() -> Generator[None, None, bool]:
            g.close(s.low_current)
            t0, last, still = w.now(), g.opening_rad(), 0
            while w.now() - t0 < s.close_timeout_s:
                if w.estopped:
                    return False
                yield
                op = g.opening_rad()
                rate = abs(op - last) / TICK_S
                last = op
                still = still + 1 if rate < s.stop_rate_rad_s and w.now() - t0 > 0.1 else 0
                if still >= 3:
                    break
            return True

        with ctx.phase("grasp"):
            soft()
            if not (yield from close_until_stopped()):
                return ctx.fail("estop", "grasp: the e-stop is latched")
            gap = g.finger_gap_m()
            log["gap_after_close_m"] = gap
            if s.separate and gap > s.two_items_gap_factor * d:
                log["separated"] = True
                g.separate(s.belt_speed_rad_s)
                if not (yield from wait(s.separate_s)):
                    return ctx.fail("estop", "grasp: the e-stop is latched")
                g.stop_belts()
                if not (yield from close_until_stopped()):
                    return ctx.fail("estop", "grasp: the e-stop is latched")
                log["gap_after_separation_m"] = g.finger_gap_m()
            if g.finger_gap_m() < 0.3 * d:
                g.open()
                return ctx.fail(
                    "not_grasped",
                    f"grasp: the fingers closed on nothing (gap {g.finger_gap_m() * 1e3:.0f} mm)",
                )
            g.pull_in(s.belt_speed_rad_s)
            t0, still = w.now(), 0
            rollers = _roller_angle(g)
            while w.now() - t0 < s.pull_in_max_s:
                if not (yield from wait(TICK_S)):
                    return ctx.fail("estop", "grasp: the e-stop is latched")
                now = _roller_angle(g)
                advance = (now - rollers) / TICK_S
                rollers = now
                # The belts block once the item is against the palm and wrapped.
                blocked = advance < 0.1 * s.belt_speed_rad_s
                still = still + 1 if blocked and w.now() - t0 > s.pull_in_min_s else 0
                if still >= 3:
                    break
            log["pull_in_s"] = w.now() - t0
            g.stop_belts()
            g.close(s.high_current)
            if not (yield from wait(s.hold_s)):
                return ctx.fail("estop", "grasp: the e-stop is latched")
            log.update(gap_final_m=g.finger_gap_m(), current=g.motor_current())
            # Stiff again where the soft wrist let the hand settle (a stiff servo would pull the
            # hand back to where the grasp started, dragging the item across its neighbours).
            w.hold()
        ctx.result.update(separated=log["separated"], finger_gap_mm=g.finger_gap_m() * 1e3)
        return True

    return Behavior(run, name="grasp_sequence", on_pause=lambda: ctx.world.hold())


def approach_and_grasp_skill(
    ctx: TaskContext,
    envelope: Callable[[str], Callable[[], Envelope]],
    settings: GraspSettings,
    timeout_s: float,
    grasp_text: str,
) -> Node:
    """Open the gripper, reach the pre-grasp then the grasp envelope (`envelope("pre")`,
    `envelope("grasp")`), and grasp one item of the blackboard's cluster: the part of a
    cluster grasp that `cluster_grasp` and `pick_and_palletize` share."""

    def open_gripper() -> bool:
        belt_gripper(ctx).open()
        return True

    return Announce(
        Behavior(open_gripper, name="open_gripper")
        & approach_cluster_skill(
            ctx, "pre_grasp", envelope("pre"), avoid_goods=True, timeout_s=timeout_s
        )
        & approach_cluster_skill(
            ctx, "approach", envelope("grasp"), avoid_goods=False, timeout_s=timeout_s
        ),
        "Caution, moving arm",
    ) & Announce(
        grasp_sequence_skill(ctx, settings, lambda: 2 * ctx.blackboard["cluster"].item_radius_m),
        grasp_text,
    )


def _roller_angle(g: BeltGripper) -> float:
    """Mean angle of the four driven rollers [rad] (each belt's first roller)."""
    q = g.state().q
    names = g.spec.group.joints
    return float(
        np.mean(
            [q[names.index(f"belt_{f}_{p}_r0")] for f in ("f1", "f2") for p in ("prox", "dist")]
        )
    )


class LinearMoveController:
    """Move the tool frame by `delta_m` (world) along a straight line at up to `speed_m_s`,
    holding the orientation it starts with (resolved rate, stiff wrist)."""

    def __init__(
        self, ctx: TaskContext, delta_m: NDArray[np.float64], speed_m_s: float = 0.12
    ) -> None:
        self.w = ctx.world
        self.frame = self.w.robot_spec.ee_site
        T = self.w.site_pose(self.frame)
        self.goal = T[:3, 3] + np.asarray(delta_m, dtype=float)
        self.R0 = T[:3, :3].copy()
        self.speed = speed_m_s
        self.done, self.failed, self.detail = False, None, ""

    def step(self, state: RobotState) -> Command:
        kin = KinematicState(self.w.robot, state.q_rad)
        fid = kin.frame_id(self.frame)
        R, p = kin.pose(fid)
        err = self.goal - p
        if np.linalg.norm(err) < 0.003:
            self.done = True
            return Command(None)
        v = 4.0 * err
        n = float(np.linalg.norm(v))
        if n > self.speed:
            v *= self.speed / n
        Re = self.R0 @ R.T  # small-angle orientation error back to the start
        w_err = 0.5 * np.array([Re[2, 1] - Re[1, 2], Re[0, 2] - Re[2, 0], Re[1, 0] - Re[0, 1]])
        J = kin.jacobian(fid)
        twist = np.concatenate([v, 2.0 * w_err])
        qd = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(6), twist)
        vmax = self.w.limits.v_max[self.w.robot_spec.arm_slice]
        return Command(np.clip(qd, -0.5 * vmax, 0.5 * vmax))

    def status(self) -> str:
        off = np.linalg.norm(self.goal - self.w.site_pose(self.frame)[:3, 3])
        return f"the tool frame is {off * 1e3:.0f} mm from the goal"


def linear_move_skill(
    ctx: TaskContext,
    delta_m: Callable[[], NDArray[np.float64]],
    *,
    name: str = "linear_move",
    phase: str = "motion",
    timeout_s: float = 4.0,
) -> Behavior:
    """Move the tool frame straight by `delta_m()` (world, read when the leaf starts)."""
    return controller_leaf(
        ctx, name, lambda: LinearMoveController(ctx, delta_m()), timeout_s, phase=phase
    )


def lift_skill(ctx: TaskContext, height_m: float, timeout_s: float = 4.0) -> Behavior:
    """Lift the grasped item `height_m` straight up (counted as grasp execution)."""
    return linear_move_skill(
        ctx, lambda: np.array([0.0, 0.0, height_m]), name="lift", phase="grasp", timeout_s=timeout_s
    )
