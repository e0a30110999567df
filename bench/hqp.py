"""Reactive stack-of-tasks controller: step cost, and time to reach a grasp envelope against the
three-layer planner.

Prints one JSON object per measurement and a summary line with keys step_ms_median (assembly +
solve of the hierarchy, 7 joints, in process CPU time so that other users of the shared 2-core
machine don't count; step_wall_ms_median beside it), reach_s_reactive and reach_s_planned (simulated
seconds from start to palm-in-envelope; the planner's wall time counts, since the robot waits
for it), speedup (planned / reactive), pink_ratio (mink's differential-IK step time / ours,
null if mink is not installed); all medians. tau_peak_frac_reactive / _planned: the largest
arm torque over all reaches as a fraction of the actuator limits (1.0 = saturated).

Run: `python bench/hqp.py [--trials 3] [--repeats 200]`.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

from behaviors import Executor, Status
from robot import ARMS, JointTrajectory, World, solve_ik
from robot.grasping import (
    Envelope,
    EnvelopeTask,
    KinematicState,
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


def reach_reactive(obj: str, seed: int) -> dict[str, Any]:
    """The reach_envelope leaf in full physics; first entry of the true palm pose."""
    world = World(seed=seed, realism="realistic", use_gl=False)
    peak = _watch_torque(world)
    ctx = TaskContext(world)
    env = object_envelope(world, obj)
    tree = reach_envelope(ctx, env, target=obj)
    entered = None
    with Executor(tree, clock=world, blackboard=ctx.blackboard) as ex:
        t0 = world.now()
        while not ex.done and world.now() - t0 < 10.0:
            world.run_for(TICK_S)
            ex.step(world.now())
            if entered is None and _entered(world, env):
                entered = world.now() - t0
        ok = ex.result is Status.SUCCESS
    return {"entered_s": entered, "ok": ok, "settled_s": ctx.result.get("reach_s"), **peak}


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


def reach_planned(obj: str, seed: int, T_goal: np.ndarray) -> dict[str, Any]:
    """Plan (wall time counts: the robot waits for it), execute, first entry of the palm."""
    world = World(seed=seed, realism="realistic", use_gl=False)
    peak = _watch_torque(world)
    env = object_envelope(world, obj)
    t0 = time.perf_counter()
    path, layer = _planner_path(world, obj, T_goal, seed)
    plan_s = time.perf_counter() - t0
    traj = JointTrajectory(path, world.limits.v_max[:7], world.limits.a_max[:7])
    world.execute_trajectory(traj)
    t_start = world.now()
    deadline = t_start + traj.duration_s + 3.0
    reached = False
    while world.now() < deadline:
        world.run_for(TICK_S)
        if _entered(world, env):
            reached = True
            break
    motion_s = world.now() - t_start
    return {
        "plan_s": plan_s,
        "motion_s": motion_s,
        "layer": layer,
        "reached": reached,
        **peak,
    }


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
    args = ap.parse_args()

    step_ms, goals, solver = time_steps(args.repeats)
    reactive, planned, tau_r, tau_p = [], [], [], []
    for obj in OBJECTS:
        for seed in range(args.trials):
            r = reach_reactive(obj, seed)
            p = reach_planned(obj, seed, deep_goal(obj, seed))
            emit({"kind": "reach", "object": obj, "seed": seed, "reactive": r, "planned": p})
            if r["entered_s"] is not None and p["reached"]:
                reactive.append(r["entered_s"])
                planned.append(p["plan_s"] + p["motion_s"])
            tau_r.append(r["tau_peak_frac"])
            tau_p.append(p["tau_peak_frac"])
    mink = mink_step_ms(goals, args.repeats)
    r_med = statistics.median(reactive) if reactive else None
    p_med = statistics.median(planned) if planned else None
    emit(
        {
            "step_ms_median": step_ms,
            "reach_s_reactive": r_med,
            "reach_s_planned": p_med,
            "speedup": None if not (r_med and p_med) else p_med / r_med,
            "pink_ratio": None if mink is None else mink["mink_step_ms"] / step_ms,
            "pink_collision_ratio": None
            if mink is None
            else mink["mink_collision_step_ms"] / step_ms,
            **(mink or {}),
            "pairs": len(reactive),
            "tau_peak_frac_reactive": max(tau_r, default=None),
            "tau_peak_frac_planned": max(tau_p, default=None),
            **solver,
        }
    )


if __name__ == "__main__":
    main()
