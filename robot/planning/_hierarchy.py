"""The planning hierarchy (paper II-E): IK's straight path, then CHOMP, then RRT-Connect.

Each layer runs only when the one before it failed; the result says which layer solved, the
time each layer took and, on failure, which layer failed and why.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from .._spatial import FloatArray
from .._spec import RobotSpec
from ._chomp import ChompParams, ChompProblem, WorkspaceBound, resample
from ._collision import PlanningScene
from ._constraints import AxisConstraint
from ._errors import PlanningError
from ._ik_layer import IKCandidate, check_straight, ik_solutions, pose_distance
from ._rrt import RRTConnect, RRTParams
from ._seeds import SEED_NAMES, SeedRanking, seed_via_points

LAYERS = ("ik", "chomp", "rrt")


@dataclass
class PlanResult:
    """A plan, or why there is none. `path` is (N, 7) arm waypoints from the start."""

    success: bool
    layer: str | None
    path: FloatArray
    time_ms: dict[str, float] = field(default_factory=dict)
    reason: str = ""  # machine-readable: unreachable, goal_in_collision, invalid_input, ...
    detail: str = ""  # the sentence an operator reads
    attempts: list[tuple[str, str]] = field(default_factory=list)  # (layer, why it failed)
    ik_solutions: int = 0
    ik_ms: float = 0.0

    @property
    def total_ms(self) -> float:
        return float(sum(self.time_ms.values()))


@dataclass(frozen=True)
class PlannerConfig:
    layers: tuple[str, ...] = LAYERS
    n_ik_seeds: int = 24
    ik_candidates: int = 1  # how many ranked IK goals the straight-path layer tries
    chomp: ChompParams = field(default_factory=ChompParams)
    chomp_seeds: tuple[str, ...] = SEED_NAMES  # the candidates the learned ranking orders
    chomp_max_seeds: int = 3  # the ranking puts the likely ones first; RRT is cheaper after
    chomp_budget_ms: float = 200.0  # all seeds together, then fall through to RRT
    rrt: RRTParams = field(default_factory=RRTParams)
    clearance_m: float = 0.0
    pos_tol_m: float = 1e-3
    rot_tol_rad: float = 1e-2


class Planner:
    """Plans arm motions in one scene snapshot (the world's current state, objects included)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        arm_qpos_adr: FloatArray,
        *,
        robot: RobotSpec,
        ignore: Iterable[str] = (),
        config: PlannerConfig | None = None,
        q_home: FloatArray | None = None,
        seed_ranking: SeedRanking | str | Path | None = None,
        rng: np.random.Generator | int = 0,
        workspace: Sequence[WorkspaceBound] = (),
    ) -> None:
        self.config = config or PlannerConfig()
        bad = [layer for layer in self.config.layers if layer not in LAYERS]
        if bad or not self.config.layers:
            raise PlanningError(f"unknown planning layer(s) {bad}; known: {', '.join(LAYERS)}")
        bad = [s for s in self.config.chomp_seeds if s not in SEED_NAMES]
        if bad or not self.config.chomp_seeds:
            raise PlanningError(f"unknown CHOMP seed(s) {bad}; known: {', '.join(SEED_NAMES)}")
        self.scene = PlanningScene.build(
            model,
            data,
            arm_qpos_adr,
            ignore,
            self.config.clearance_m,
            arm_joints=robot.arm.joints,
            ee_site=robot.ee_site,
        )
        self.q_home = None if q_home is None else np.asarray(q_home, dtype=float)
        self.ranking = (
            seed_ranking if isinstance(seed_ranking, SeedRanking) else SeedRanking(seed_ranking)
        )
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.workspace = tuple(workspace)

    @staticmethod
    def from_world(world: object, **kw: object) -> Planner:
        """A planner on a private copy of the world's current state (robot/ code only)."""
        w = world
        return Planner(
            w.mj_model,  # type: ignore[attr-defined]
            w.clone_data(),  # type: ignore[attr-defined]
            w.robot_qpos_addresses[w.robot_spec.arm_slice],  # type: ignore[attr-defined]
            robot=w.robot_spec,  # type: ignore[attr-defined]
            q_home=w.home_configuration(),  # type: ignore[attr-defined]
            **kw,  # type: ignore[arg-type]
        )

    # -- input validation --------------------------------------------------------------------------
    def _fail(self, res: PlanResult, reason: str, detail: str) -> PlanResult:
        res.success, res.reason, res.detail = False, reason, detail
        return res

    def plan(
        self,
        start_q: FloatArray,
        goal: FloatArray,
        constraint: AxisConstraint | None = None,
    ) -> PlanResult:
        """Plan from arm configuration `start_q` (7,) to a goal: a 7-vector configuration or a
        4×4 tool pose T_world_ee. Never raises for unplannable goals: see `reason`."""
        res = PlanResult(False, None, np.zeros((0, self.scene.chain.n)))
        q0 = np.asarray(start_q, dtype=float)
        g = np.asarray(goal, dtype=float)
        sc = self.scene
        if q0.shape != (7,) or not np.all(np.isfinite(q0)):
            return self._fail(
                res, "invalid_input", f"start must be 7 finite joint values, got {q0.tolist()}"
            )
        if g.shape not in ((7,), (4, 4)) or not np.all(np.isfinite(g)):
            return self._fail(
                res, "invalid_input", "goal must be 7 finite joint values or a finite 4×4 pose"
            )
        if np.any(q0 < sc.q_lower - 1e-6) or np.any(q0 > sc.q_upper + 1e-6):
            return self._fail(res, "invalid_input", "start is outside the joint limits")
        q0 = np.clip(q0, sc.q_lower, sc.q_upper)
        if sc.checker.in_collision(q0):
            c = sc.checker.contacts(q0)
            what = f"{c[0].robot_geom} touches {c[0].env_geom}" if c else "collision"
            return self._fail(
                res, "start_in_collision", f"the start configuration collides ({what})"
            )
        if constraint is not None and constraint.error_rad(sc, q0)[0] > constraint.tol_rad:
            return self._fail(
                res, "start_violates_constraint", "the start violates the pose constraint"
            )

        # -- goal configurations -------------------------------------------------------------------
        t0 = time.perf_counter()
        goals: list[IKCandidate]
        if g.shape == (4, 4):
            T_now = sc.chain.ee_pose(q0)[0]
            pos, rot = pose_distance(T_now, g)
            if pos < self.config.pos_tol_m and rot < self.config.rot_tol_rad:
                return self._fail(res, "zero_length", "the tool is already at the goal pose")
            R = g[:3, :3]
            if np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
                return self._fail(res, "invalid_input", "goal pose rotation is not orthonormal")
            goals, n_found = ik_solutions(sc, g, q0, self.rng, self.config.n_ik_seeds)
            ik_ms = (time.perf_counter() - t0) * 1e3
            res.ik_solutions, res.ik_ms = n_found, ik_ms
            if n_found == 0:
                res.time_ms["ik"] = ik_ms
                return self._fail(
                    res, "unreachable", "no IK solution reaches the goal pose (ik layer)"
                )
            if constraint is not None:
                goals = [
                    c
                    for c in goals
                    if constraint.error_rad(sc, c.q_arm_rad)[0] <= constraint.tol_rad
                ]
            if not goals:
                res.time_ms["ik"] = ik_ms
                return self._fail(
                    res,
                    "goal_in_collision",
                    f"all {n_found} IK solutions collide or violate the constraint (ik layer)",
                )
        else:
            if np.any(g < sc.q_lower - 1e-6) or np.any(g > sc.q_upper + 1e-6):
                return self._fail(
                    res, "invalid_input", "goal configuration is outside the joint limits"
                )
            if np.max(np.abs(g - q0)) < 1e-6:
                return self._fail(res, "zero_length", "the goal configuration equals the start")
            if sc.checker.in_collision(g):
                return self._fail(res, "goal_in_collision", "the goal configuration collides")
            goals = [IKCandidate(np.clip(g, sc.q_lower, sc.q_upper), 0.0, 0.0, 0.0)]
        setup_ms = (time.perf_counter() - t0) * 1e3

        layers = self.config.layers
        if "ik" in layers:
            t = time.perf_counter()
            for cand in goals[: self.config.ik_candidates]:
                why = check_straight(sc, q0, cand.q_arm_rad, constraint=constraint)
                if why is None:
                    res.time_ms["ik"] = setup_ms + (time.perf_counter() - t) * 1e3
                    return self._done(res, "ik", np.vstack([q0, cand.q_arm_rad]))
                res.attempts.append(("ik", f"straight path {why}"))
            res.time_ms["ik"] = setup_ms + (time.perf_counter() - t) * 1e3
        else:
            res.time_ms["ik"] = setup_ms
        q_goal = goals[0].q_arm_rad
        if "chomp" in layers:
            t = time.perf_counter()
            ok, path, why = self._chomp(q0, q_goal, constraint)
            res.time_ms["chomp"] = (time.perf_counter() - t) * 1e3
            if ok:
                return self._done(res, "chomp", path)
            res.attempts.append(("chomp", why))
        if "rrt" in layers:
            t = time.perf_counter()
            rrt = RRTConnect(sc, self.rng, self.config.rrt, constraint)
            out = rrt.plan(q0, [c.q_arm_rad for c in goals[:4]])
            res.time_ms["rrt"] = (time.perf_counter() - t) * 1e3
            if out.success:
                return self._done(res, "rrt", out.path)
            res.attempts.append(("rrt", f"{out.reason} after {out.samples} samples"))
        last = res.attempts[-1] if res.attempts else ("none", "no layer ran")
        return self._fail(
            res, "no_path", "; ".join(f"{lay}: {why}" for lay, why in res.attempts) or last[1]
        )

    def _done(self, res: PlanResult, layer: str, path: FloatArray) -> PlanResult:
        res.success, res.layer, res.path = True, layer, np.asarray(path, dtype=float)
        return res

    def _chomp(
        self, q0: FloatArray, q1: FloatArray, constraint: AxisConstraint | None
    ) -> tuple[bool, FloatArray, str]:
        sc, p = self.scene, self.config.chomp
        context = "constrained" if constraint is not None else "free"
        seeds = seed_via_points(sc, q0, q1, self.q_home)
        names = [s for s in self.config.chomp_seeds if s in seeds]
        order = self.ranking.order(context, names)
        order = order[: self.config.chomp_max_seeds]
        prob = ChompProblem(sc, q0, q1, p, self.workspace)
        outcomes: dict[str, bool] = {}
        deadline = time.perf_counter() + self.config.chomp_budget_ms / 1e3
        for name in order:
            if time.perf_counter() > deadline:
                break
            xi0 = resample(seeds[name](), p.n_waypoints)
            out = prob.optimise(xi0, constraint, deadline)
            outcomes[name] = out.success
            if out.success:
                self.ranking.record(context, outcomes)
                return True, out.path, ""
        self.ranking.record(context, outcomes)
        return (
            False,
            np.zeros((0, self.scene.chain.n)),
            (f"{len(outcomes)} seed(s) ({', '.join(outcomes)}) stayed in collision or out of time"),
        )
