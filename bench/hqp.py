"""Reactive stack-of-tasks controller: step cost, and time to reach a grasp envelope against the
three-layer planner, each also measured against the time-optimal bound.

Prints one JSON object per measurement and a summary line with keys step_ms_median (assembly +
solve of the hierarchy, 7 joints, in process CPU time so that other users of the shared 2-core
machine don't count; step_wall_ms_median beside it), reach_s_reactive and reach_s_planned (simulated
seconds from start to palm-in-envelope; the planner's wall time counts, since the robot waits
for it), speedup (planned / reactive), pink_ratio (mink's differential-IK step time / ours,
null if mink is not installed); all medians. tau_peak_frac_reactive / _planned: the largest
arm torque over all reaches as a fraction of the actuator limits (1.0 = saturated).

Against the limit (issue #23): `optimal_s` is robot.rest_to_rest_time_s, the least time any
motion from rest at the start to rest at a goal takes at per-joint speed and acceleration
limits: for each pipeline, the limits it enforces. The planned pipeline's JointTrajectory obeys
the World's arm limits (world.limits v_max / a_max); the reactive controller's QP bounds its
reference at v_max (ReactiveConfig.v_scale = 1) and at ReactiveConfig.accel_scale = 2x a_max, so
its own bound (`optimal_s`) uses those, and `world_optimal_s` the World's a_max beside it. The
goal is, per pipeline, the arm configuration (true joint positions) at the moment its palm first
entered the envelope, i.e. where the measured motion time ends; not the planner's deep IK goal
(though the planned arm enters near the end of its path). Per reach line (each pipeline's dict
carries its bounds) and in the summary (medians; optimal_s_reactive / _planned too):
- reactive_over_optimal: entered_s / reactive optimal_s (the reactive pipeline has no planning
  stage; its QP runs inside the control period). reactive_over_world_optimal: over the bound
  at the World's a_max, the planned pipeline's denominator.
- planned_over_optimal: motion_s / planned optimal_s, motion only (trajectory start to entry).
- planned_total_over_optimal: (plan_s + motion_s) / planned optimal_s, what the robot waits for.
- planned_traj_over_optimal: the trajectory's own duration over the bound to its last waypoint,
  the time-parameterisation's cost alone (no tracking lag, no early entry).
A caveat that makes a ratio below 1 possible: the bound is rest-to-rest, while the arm passes the
entry configuration still moving. With --retime (needs toppra, the `dev` extra), each planned
path is also re-timed time-optimally along the same geometric path and executed in a fresh World
of the same seed: the planned dict's `retimed` (retime_s, traj_s, motion_s, its bounds, torque
peak) and planned_retimed_over_optimal / retimed_traj_over_optimal, tau_peak_frac_retimed.

Run: `python bench/hqp.py [--trials 3] [--repeats 200] [--retime]`.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

from behaviors import Executor, Status
from robot import ARMS, JointTrajectory, TrajectorySample, World, rest_to_rest_time_s, solve_ik
from robot.grasping import (
    Envelope,
    EnvelopeTask,
    KinematicState,
    ReactiveConfig,
    ReactiveController,
    object_envelope,
    rollout,
    solve_hierarchy,
)
from tasks import TaskContext
from tasks.skills import reach_envelope

EE_SITE = ARMS.ee_site

OBJECTS = ("maglite", "ball", "radio", "floodlight", "hammer")
TICK_S = 0.02
ENTER_TOL = 2e-3  # palm-in-envelope on the true pose, for both pipelines alike


def emit(obj: dict[str, Any]) -> None:
    print(json.dumps(obj), flush=True)


def _q(world: World) -> np.ndarray:
    s = world.state()
    return s.q_rad


def time_steps(repeats: int) -> tuple[float, list[np.ndarray], dict[str, float]]:
    """Median step time over the states of kinematic reaches to each object's envelope."""
    world = World(use_gl=False)
    step_ms: list[float] = []  # process CPU time: the shared 2-core machine's load aside
    wall_ms: list[float] = []
    daqp_ms: list[float] = []
    qp_ms: list[float] = []
    rows: list[int] = []
    goals = []
    for obj in OBJECTS:
        ctl = ReactiveController.for_world(world, object_envelope(world, obj), target=obj)
        r = rollout(ctl, _q(world), 6.0)
        goals.append(r.q[-1])
        states = r.q[:: max(len(r.q) // 10, 1)]
        for q in states:
            ctl.reset()
            levels = ctl.levels(KinematicState(world.robot, q))
            rows.append(sum(lv.m for lv in levels))
            for backend, out in (("daqp", daqp_ms), ("quadprog", qp_ms)):
                c0 = time.process_time()
                for _ in range(repeats // 4):
                    solve_hierarchy(levels, 7, backend)  # type: ignore[arg-type]
                out.append((time.process_time() - c0) / (repeats // 4) * 1e3)
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(repeats):
                ctl.step(q)
            step_ms.append((time.process_time() - c0) / repeats * 1e3)
            wall_ms.append((time.perf_counter() - t0) / repeats * 1e3)
        emit(
            {
                "kind": "step",
                "object": obj,
                "states": len(states),
                "step_ms_median": statistics.median(step_ms[-len(states) :]),
            }
        )
    solver = {
        "rows_median": float(statistics.median(rows)),
        "daqp_solve_ms": statistics.median(daqp_ms),
        "quadprog_solve_ms": statistics.median(qp_ms),
        "step_wall_ms_median": statistics.median(wall_ms),
    }
    emit({"kind": "solvers", **solver})
    return statistics.median(step_ms), goals, solver


def _entered(world: World, env: Envelope) -> bool:
    return env.contains(world.true_ee_pose(), tol=ENTER_TOL)


def _watch_torque(world: World) -> dict[str, float]:
    """Record the peak arm torque as a fraction of the actuator limits, every control period
    (the torques the lowest layer sends, after its clamp: 1.0 means saturated)."""
    tau_max = world.limits.tau_max[:7]
    peak = {"tau_peak_frac": 0.0}
    compute = world.controller.compute

    def watched(t_s: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        tau = compute(t_s, q, v)
        peak["tau_peak_frac"] = max(peak["tau_peak_frac"], float(np.max(np.abs(tau[:7]) / tau_max)))
        return tau

    world.controller.compute = watched  # type: ignore[method-assign]
    return peak


def _q_arm(world: World) -> np.ndarray:
    """The arm's true joint positions (what the bound is taken between)."""
    return np.asarray(world.true_joint_positions()[:7], dtype=float)


def _optimal_s(
    world: World, q_start: np.ndarray, q_goal: np.ndarray, config: ReactiveConfig | None = None
) -> float:
    """The rest-to-rest bound at the World's arm limits, or at the speed and acceleration a
    reactive controller with `config` lets its reference use (v_scale, accel_scale of those)."""
    v_max, a_max = world.limits.v_max[:7], world.limits.a_max[:7]
    if config is not None:
        v_max, a_max = v_max * config.v_scale, a_max * config.accel_scale
    return rest_to_rest_time_s(q_start, q_goal, v_max, a_max)


def reach_reactive(obj: str, seed: int) -> dict[str, Any]:
    """The reach_envelope leaf in full physics; first entry of the true palm pose."""
    world = World(seed=seed, realism="realistic", use_gl=False)
    peak = _watch_torque(world)
    ctx = TaskContext(world)
    env = object_envelope(world, obj)
    tree = reach_envelope(ctx, env, target=obj)
    entered = None
    q_start, q_entry = _q_arm(world), None
    with Executor(tree, clock=world, blackboard=ctx.blackboard) as ex:
        t0 = world.now()
        while not ex.done and world.now() - t0 < 10.0:
            world.run_for(TICK_S)
            ex.step(world.now())
            if entered is None and _entered(world, env):
                entered = world.now() - t0
                q_entry = _q_arm(world)
        ok = ex.result is Status.SUCCESS
    own = ReactiveConfig()  # the leaf's controller runs the default configuration
    return {
        "entered_s": entered,
        "ok": ok,
        "settled_s": ctx.result.get("reach_s"),
        "optimal_s": None if q_entry is None else _optimal_s(world, q_start, q_entry, own),
        "world_optimal_s": None if q_entry is None else _optimal_s(world, q_start, q_entry),
        **peak,
    }


def deep_goal(obj: str, seed: int) -> np.ndarray:
    """The goal a sense-plan-act pipeline plans to: a tool pose well inside the envelope (the
    reactive controller run to rest kinematically with 2 cm / 0.05 margins)."""
    world = World(seed=seed, realism="realistic", use_gl=False)
    env = object_envelope(world, obj)
    ctl = ReactiveController.for_world(world, env, target=obj)
    ctl.envelope_task = EnvelopeTask(env, gain_1_s=5.0, margin_m=0.02, margin_cos=0.05)
    r = rollout(ctl, _q(world), 4.0, dwell_steps=10**6)
    return world.robot.frame_pose(r.q[-1], EE_SITE)


def _planner_path(world: World, obj: str, T_goal: np.ndarray, seed: int) -> tuple[np.ndarray, str]:
    """The three-layer planner (robot.planning) if it is there, else IK + a straight joint move."""
    q0 = world.state().q_arm_rad
    try:
        from robot.planning import Planner

        planner = Planner.from_world(world, ignore=(obj,), rng=seed)
        res = planner.plan(np.clip(q0, planner.scene.q_lower, planner.scene.q_upper), T_goal)
        if res.success:
            return np.vstack([q0, res.path[1:]]) if len(res.path) > 1 else res.path, str(res.layer)
    except ImportError:
        pass
    ik = solve_ik(world.robot, T_goal, _q(world), EE_SITE, rng=np.random.default_rng(seed))
    return np.vstack([q0, ik.q_arm_rad]), "solve_ik"


class ToppraTrajectory(JointTrajectory):
    """The same geometric path as JointTrajectory's spline through the waypoints, re-timed
    time-optimally under the same per-joint speed and acceleration limits (toppra: TOPP-RA,
    bang-bang acceleration along the path, zero speed at both ends). Bench only."""

    def __init__(self, waypoints: np.ndarray, v_max: np.ndarray, a_max: np.ndarray) -> None:
        import toppra

        super().__init__(waypoints, v_max, a_max)
        if self._spline is None:
            self._toppra: Any = None
            return
        path = toppra.SplineInterpolator(self._spline.x, self.waypoints, bc_type="clamped")
        v_lim = np.column_stack([-v_max, v_max])
        a_lim = np.column_stack([-a_max, a_max])
        algo = toppra.algorithm.TOPPRA(
            [
                toppra.constraint.JointVelocityConstraint(v_lim),
                toppra.constraint.JointAccelerationConstraint(a_lim),
            ],
            path,
            gridpoints=np.linspace(0.0, float(self._spline.x[-1]), 400),
            parametrizer="ParametrizeConstAccel",
        )
        traj = algo.compute_trajectory(0.0, 0.0)
        if traj is None:
            raise RuntimeError("toppra found no parameterisation")
        self._toppra = traj
        self.duration_s = float(traj.duration)

    def sample(self, t_s: float) -> TrajectorySample:
        if self._toppra is None or t_s >= self.duration_s:
            return super().sample(self.duration_s + 1.0)
        t = max(t_s, 0.0)
        tr = self._toppra
        return TrajectorySample(
            np.asarray(tr(t), float), np.asarray(tr(t, 1), float), np.asarray(tr(t, 2), float)
        )


def _execute(world: World, env: Envelope, traj: JointTrajectory) -> dict[str, Any]:
    """Track traj in physics until the palm first enters the envelope (or end + 3 s)."""
    q_start = _q_arm(world)
    world.execute_trajectory(traj)
    t_start = world.now()
    deadline = t_start + traj.duration_s + 3.0
    reached = False
    while world.now() < deadline:
        world.run_for(TICK_S)
        if _entered(world, env):
            reached = True
            break
    return {
        "motion_s": world.now() - t_start,
        "reached": reached,
        "traj_s": traj.duration_s,
        "optimal_s": _optimal_s(world, q_start, _q_arm(world)) if reached else None,
        "traj_optimal_s": _optimal_s(world, q_start, traj.end),
    }


def reach_planned(obj: str, seed: int, T_goal: np.ndarray, retime: bool) -> dict[str, Any]:
    """Plan (wall time counts: the robot waits for it), execute, first entry of the palm. With
    retime, the same path again in a fresh World, timed by toppra instead."""
    world = World(seed=seed, realism="realistic", use_gl=False)
    peak = _watch_torque(world)
    env = object_envelope(world, obj)
    t0 = time.perf_counter()
    path, layer = _planner_path(world, obj, T_goal, seed)
    plan_s = time.perf_counter() - t0
    v_max, a_max = world.limits.v_max[:7], world.limits.a_max[:7]
    out: dict[str, Any] = {
        "plan_s": plan_s,
        "layer": layer,
        "waypoints": len(path),
        **_execute(world, env, JointTrajectory(path, v_max, a_max)),
        **peak,
    }
    if retime:
        world = World(seed=seed, realism="realistic", use_gl=False)
        peak = _watch_torque(world)
        t0 = time.perf_counter()
        traj = ToppraTrajectory(path, v_max, a_max)
        retime_s = time.perf_counter() - t0
        r = _execute(world, object_envelope(world, obj), traj)
        out["retimed"] = {"retime_s": retime_s, **r, **peak}
    return out


def _ratio(num: float | None, den: float | None) -> float | None:
    return None if num is None or not den else num / den


def mink_step_ms(goals: list[np.ndarray], repeats: int) -> dict[str, float] | None:
    """mink's differential-IK step on the scene model (tool pose task + posture, joint limits;
    and the same with its collision-avoidance limit over robot-vs-table/object geom pairs),
    in process CPU ms. Uses the World's model read-only (no simulation state is touched)."""
    try:
        import mink
    except ImportError:
        return None
    world = World(use_gl=False)
    model = world.mj_model
    out: dict[str, float] = {}
    for label, with_collisions in (("mink_step_ms", False), ("mink_collision_step_ms", True)):
        cfg = mink.Configuration(model)
        task = mink.FrameTask(EE_SITE, "site", position_cost=1.0, orientation_cost=1.0)
        posture = mink.PostureTask(model, cost=1e-2)
        limits: list[Any] = [mink.ConfigurationLimit(model)]
        if with_collisions:
            robot_geoms = [
                g
                for g in range(model.ngeom)
                if model.geom_contype[g] == 1 and model.geom_bodyid[g] > 0
            ]
            scene_geoms = [g for g in range(model.ngeom) if model.geom_contype[g] == 2]
            limits.append(
                mink.CollisionAvoidanceLimit(
                    model, [(robot_geoms, scene_geoms)], collision_detection_distance=0.10
                )
            )
        q0 = world.clone_data().qpos.copy()
        q0[world.robot_qpos_addresses] = _q(world)
        cfg.update(q0)
        task.set_target(mink.SE3.from_matrix(world.robot.frame_pose(goals[0], EE_SITE)))
        posture.set_target_from_configuration(cfg)
        times = []
        for _ in range(repeats):
            t0 = time.process_time()
            v = mink.solve_ik(cfg, [task, posture], TICK_S, "daqp", damping=1e-3, limits=limits)
            cfg.integrate_inplace(v, TICK_S)
            times.append((time.process_time() - t0) * 1e3)
        out[label] = statistics.median(times)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=4, help="seeds per object for the reach")
    ap.add_argument("--repeats", type=int, default=200, help="timed steps per state")
    ap.add_argument(
        "--retime", action="store_true", help="also run each planned path re-timed by toppra"
    )
    args = ap.parse_args()

    if args.retime:
        import toppra  # noqa: F401  (imported once here, so retime_s times only the solve)
    step_ms, goals, solver = time_steps(args.repeats)
    reactive, planned, tau_r, tau_p = [], [], [], []
    tau_q: list[float] = []
    ratios: dict[str, list[float]] = {}  # per-reach ratios and bounds, for their medians
    for obj in OBJECTS:
        for seed in range(args.trials):
            r = reach_reactive(obj, seed)
            p = reach_planned(obj, seed, deep_goal(obj, seed), args.retime)
            per = {
                "optimal_s_reactive": r["optimal_s"],
                "optimal_s_planned": p["optimal_s"],
                "reactive_over_optimal": _ratio(r["entered_s"], r["optimal_s"]),
                "reactive_over_world_optimal": _ratio(r["entered_s"], r["world_optimal_s"]),
                "planned_over_optimal": _ratio(p["motion_s"], p["optimal_s"]),
                "planned_total_over_optimal": _ratio(p["plan_s"] + p["motion_s"], p["optimal_s"]),
                "planned_traj_over_optimal": _ratio(p["traj_s"], p["traj_optimal_s"]),
            }
            if args.retime:
                q = p["retimed"]
                per["planned_retimed_over_optimal"] = _ratio(q["motion_s"], q["optimal_s"])
                per["retimed_traj_over_optimal"] = _ratio(q["traj_s"], q["traj_optimal_s"])
            emit(
                {
                    "kind": "reach",
                    "object": obj,
                    "seed": seed,
                    **per,
                    "reactive": r,
                    "planned": p,
                }
            )
            if r["entered_s"] is not None and p["reached"]:
                reactive.append(r["entered_s"])
                planned.append(p["plan_s"] + p["motion_s"])
            for key, val in per.items():
                if val is not None:
                    ratios.setdefault(key, []).append(val)
            tau_r.append(r["tau_peak_frac"])
            tau_p.append(p["tau_peak_frac"])
            if args.retime:
                tau_q.append(p["retimed"]["tau_peak_frac"])
    mink = mink_step_ms(goals, args.repeats)
    r_med = statistics.median(reactive) if reactive else None
    p_med = statistics.median(planned) if planned else None
    emit(
        {
            "step_ms_median": step_ms,
            "reach_s_reactive": r_med,
            "reach_s_planned": p_med,
            "speedup": None if not (r_med and p_med) else p_med / r_med,
            **{key: statistics.median(vals) for key, vals in ratios.items()},
            "pink_ratio": None if mink is None else mink["mink_step_ms"] / step_ms,
            "pink_collision_ratio": None
            if mink is None
            else mink["mink_collision_step_ms"] / step_ms,
            **(mink or {}),
            "pairs": len(reactive),
            "tau_peak_frac_reactive": max(tau_r, default=None),
            "tau_peak_frac_planned": max(tau_p, default=None),
            **({"tau_peak_frac_retimed": max(tau_q, default=None)} if args.retime else {}),
            **solver,
        }
    )


if __name__ == "__main__":
    main()
