"""A state lattice for the forklift and A* over it.

States are (x, y, heading) with the heading on one of `n_headings` bins exactly: every motion
primitive turns by a whole number of bins (an arc of the minimum turning radius over one bin,
a half-curvature arc over two bin-lengths, or a straight), driven forward or in reverse, so a
primitive's end heading is again on the lattice. Positions are continuous and binned for the
closed set (a hybrid of a pure lattice and hybrid A*: no lattice-exact end positions to tune,
the same kinematic feasibility). The search stops within `goal_tol` of the goal; the trajectory
optimiser then pulls the path's end onto the exact goal pose.

Heuristic: the larger of the Euclidean distance and a holonomic shortest path around the
obstacles (an 8-connected Dijkstra from the goal over the free cells, divided by the octile /
Euclidean worst-case ratio and less one cell diagonal so it never overestimates). Both are
lower bounds on any path length, and every primitive costs at least its length. The bound
ignores the heading the goal needs: a staging pose facing back along the route takes thousands
of expansions to prove optimal (`heuristic_weight` > 1 trades optimality for far fewer).
"""

from __future__ import annotations

import heapq
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csgraph, csr_matrix

from .._spatial import FloatArray
from ._errors import NavigationError, NoPathError, StartBlockedError
from ._grid import Footprint, OccupancyGrid, cspace_obstacles
from ._vehicle import FORKLIFT, ForkliftParams, check_pose, wrap_angle

OCTILE_OVER_EUCLID = 1.0824  # max of (|dx|+|dy|(sqrt2-1)) / hypot over directions


@dataclass(frozen=True)
class Primitive:
    """One motion: signed length [m] (negative: reverse), curvature [1/m], heading bins turned,
    and the body poses along it (relative to its start at heading 0) for collision checks."""

    length_m: float
    curvature_1_m: float
    turn_bins: int
    samples: FloatArray  # (k, 3) poses along the motion, the end pose last

    @property
    def reverse(self) -> bool:
        return self.length_m < 0


@dataclass(frozen=True)
class LatticeConfig:
    n_headings: int = 16
    cell_m: float = 0.2  # closed-set position bin
    goal_tol_m: float = 0.25
    reverse_cost: float = 1.3  # per metre driven backwards
    switch_cost_m: float = 1.5  # per change of direction (a stop and restart)
    turn_cost_m: float = 0.05  # per primitive that steers (prefers straights)
    clearance_m: float = 0.03  # extra gap kept between footprint and obstacles
    max_expansions: int = 200_000
    # > 1: weighted A*, a path costs at most this factor more than the lattice optimum.
    # Measured on the warehouse: 1.5 gave the optimal cost or within 2 % at a third to a
    # tenth of the expansions (6320 -> 2033 on dock_pallet's first route), but other paths,
    # and the MPC disturbance test's reference then settled at 4 cm: 1.0 (optimal) for now.
    heuristic_weight: float = 1.0
    sample_step_m: float = 0.1


def _arc_poses(length: float, k: float, n: int) -> FloatArray:
    s = np.linspace(length / n, length, n)
    if abs(k) < 1e-12:
        return np.stack([s, np.zeros(n), np.zeros(n)], axis=1)
    return np.stack([np.sin(k * s) / k, (1 - np.cos(k * s)) / k, k * s], axis=1)


def motion_primitives(
    params: ForkliftParams = FORKLIFT, config: LatticeConfig = LatticeConfig()
) -> list[Primitive]:
    """The primitives at heading 0 (rotate for other headings): forward and reverse."""
    dth = 2 * math.pi / config.n_headings
    r_min = params.min_turn_radius_m
    base = r_min * dth  # an arc of the minimum radius turning one bin
    specs = [(base, 0.0, 0)]
    specs += [(base, side / r_min, side) for side in (-1, 1)]
    specs += [(2 * base, side / (2 * r_min), side) for side in (-1, 1)]
    prims = []
    for direction in (1.0, -1.0):
        for length, k, _turn in specs:
            L = direction * length
            n = max(math.ceil(length / config.sample_step_m), 2)
            # Reverse along an arc of curvature k turns by k * L, i.e. the other way.
            prims.append(Primitive(L, k, round(k * L / dth), _arc_poses(L, k, n)))
    return prims


@dataclass(frozen=True)
class LatticePath:
    """The planned path: poses every ~sample_step (N×3), the direction of travel of each step
    (+1 forward, -1 reverse; N-1), its cost, and search statistics."""

    poses: FloatArray
    directions: FloatArray
    cost: float
    expansions: int
    planning_s: float


class LatticePlanner:
    """A* over the forklift lattice on one occupancy grid (the heuristic table is per goal)."""

    def __init__(
        self,
        grid: OccupancyGrid,
        params: ForkliftParams = FORKLIFT,
        config: LatticeConfig = LatticeConfig(),
        footprint: Footprint | None = None,
    ) -> None:
        self.grid, self.params, self.config = grid, params, config
        self.footprint = footprint or Footprint.outline(params)
        self.primitives = motion_primitives(params, config)
        dth = 2 * math.pi / config.n_headings
        # Each primitive's sample poses rotated to every start heading: (H, P, k, 3).
        kmax = max(len(p.samples) for p in self.primitives)
        self._samples = np.zeros((config.n_headings, len(self.primitives), kmax, 3))
        for h in range(config.n_headings):
            c, s = math.cos(h * dth), math.sin(h * dth)
            for j, p in enumerate(self.primitives):
                sm = p.samples
                pad = np.vstack([sm, np.repeat(sm[-1:], kmax - len(sm), axis=0)])
                self._samples[h, j, :, 0] = c * pad[:, 0] - s * pad[:, 1]
                self._samples[h, j, :, 1] = s * pad[:, 0] + c * pad[:, 1]
                self._samples[h, j, :, 2] = h * dth + pad[:, 2]
        self._ends = self._samples[:, :, -1, :]  # (H, P, 3)
        self._turns = np.array([p.turn_bins for p in self.primitives])
        self._cost = np.array(
            [
                abs(p.length_m) * (config.reverse_cost if p.reverse else 1.0)
                + (config.turn_cost_m if p.turn_bins else 0.0)
                for p in self.primitives
            ]
        )
        self._reverse = np.array([p.reverse for p in self.primitives])
        # Per-heading configuration-space obstacles: a collision check is one table lookup.
        self._blocked = cspace_obstacles(grid, config.n_headings, params, config.clearance_m)
        self._sample_bins = np.round(self._samples[..., 2] / dth).astype(int) % config.n_headings
        self._build_search_tables()
        self._graph: csr_matrix | None = None  # the holonomic heuristic's cell graph (lazy)
        self._tables: dict[tuple[int, int], FloatArray] = {}  # goal cell -> heuristic table

    def _build_search_tables(self) -> None:
        """Flat lookups for the search's inner loop: one fancy-index per expansion instead of
        a dozen small array operations (numpy's per-call overhead dominated the search).
        The blocked table is padded with blocked cells wider than any primitive reaches, so
        an expansion needs no bounds checks (nodes always lie on the map)."""
        g, H = self.grid, self.config.n_headings
        ny, nx = g.shape
        reach = float(np.abs(self._samples[..., :2]).max())
        pad = math.ceil(reach / g.resolution_m) + 2
        self._pad = pad
        nyp, nxp = ny + 2 * pad, nx + 2 * pad
        blocked = np.ones((H, nyp, nxp), dtype=bool)
        blocked[:, pad : pad + ny, pad : pad + nx] = self._blocked
        self._blocked_flat = blocked.reshape(-1)
        self._nxp = nxp
        P = len(self.primitives)
        k = self._samples.shape[2]
        self._k = k
        # Sample offsets as (H, 2, P*k): x and y of every primitive's samples in one array.
        self._sxy = np.stack(
            [self._samples[..., 0].reshape(H, P * k), self._samples[..., 1].reshape(H, P * k)],
            axis=1,
        )
        # Flat index of a sample's heading layer, the padding folded in.
        self._sbin_off = (
            self._sample_bins.reshape(H, P * k) * (nyp * nxp) + pad * nxp + pad
        ).astype(np.intp)
        self._ends_xy = np.ascontiguousarray(self._ends[..., :2])  # (H, P, 2)
        self._hs = (np.arange(H)[:, None] + self._turns[None, :]) % H  # (H, P) end bins

    # -- checks ---------------------------------------------------------------------------------
    def pose_free(self, pose: FloatArray) -> bool:
        return bool(
            self.footprint.clearance(self.grid, np.asarray(pose)[None])[0]
            >= self.config.clearance_m
        )

    def check_goal(self, pose: FloatArray, what: str = "goal") -> FloatArray:
        p = check_pose(pose, what)
        if not self.grid.contains(p[0], p[1]):
            x0, x1, y0, y1 = self.grid.extent_m
            raise NavigationError(
                f"{what} ({p[0]:.2f}, {p[1]:.2f}) m is off the map "
                f"(x {x0:.1f}..{x1:.1f}, y {y0:.1f}..{y1:.1f})"
            )
        gap = float(self.footprint.clearance(self.grid, p[None])[0])
        if gap < self.config.clearance_m and what == "start" and gap >= 0.0:
            raise StartBlockedError(
                f"start ({p[0]:.2f}, {p[1]:.2f}) m is {gap:.3f} m from an obstacle, closer "
                f"than the planner's clearance {self.config.clearance_m:.2f} m"
            )
        if gap < self.config.clearance_m:
            where = (
                "inside an obstacle"
                if self.grid.distance(p[None, :2])[0] <= 0
                else "too close to an obstacle"
            )
            raise NavigationError(
                f"{what} ({p[0]:.2f}, {p[1]:.2f}, {math.degrees(p[2]):.0f} deg) is {where}: the "
                f"footprint's clearance there is {gap:.2f} m, the planner needs "
                f"{self.config.clearance_m:.2f} m"
            )
        return p

    # -- heuristic ------------------------------------------------------------------------------
    def _holonomic_graph(self) -> csr_matrix:
        """The 8-connected graph [m] of the cells the reference point can occupy at some
        heading: its shortest distances to the goal's cell bound any path from below."""
        g = self.grid
        ny, nx = g.shape
        # Cells the reference point cannot occupy at any heading are walls for the point too.
        free: np.ndarray = np.asarray(~self._blocked.all(axis=0))
        idx = np.arange(nx * ny).reshape(ny, nx)
        rows, cols, w = [], [], []
        for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
            a = free[max(0, -dy) : ny - max(0, dy), max(0, -dx) : nx - max(0, dx)]
            b = free[max(0, dy) : ny + min(0, dy) or None, max(0, dx) : nx + min(0, dx) or None]
            ia = idx[max(0, -dy) : ny - max(0, dy), max(0, -dx) : nx - max(0, dx)]
            ib = idx[max(0, dy) : ny + min(0, dy) or None, max(0, dx) : nx + min(0, dx) or None]
            ok = a & b
            rows.append(ia[ok])
            cols.append(ib[ok])
            w.append(np.full(int(ok.sum()), math.hypot(dx, dy) * g.resolution_m))
        r, c, ww = np.concatenate(rows), np.concatenate(cols), np.concatenate(w)
        return csr_matrix(
            (np.concatenate([ww, ww]), (np.concatenate([r, c]), np.concatenate([c, r]))),
            shape=(nx * ny, nx * ny),
        )

    def _heuristic_table(self, goal_xy: FloatArray) -> FloatArray:
        """The holonomic table for the goal's cell, cached (re-plans to one goal reuse it)."""
        g = self.grid
        ny, nx = g.shape
        gi, gj = (int(v) for v in g.cell(goal_xy[None])[0])
        table = self._tables.get((gi, gj))
        if table is None:
            if self._graph is None:
                self._graph = self._holonomic_graph()
            dist = csgraph.dijkstra(self._graph, indices=gj * nx + gi)
            table = dist.reshape(ny, nx) / OCTILE_OVER_EUCLID - 2 * math.sqrt(2) * g.resolution_m
            table = np.maximum(table, 0.0)
            if len(self._tables) >= 8:
                self._tables.pop(next(iter(self._tables)))
            self._tables[(gi, gj)] = table
        return table

    # -- search ---------------------------------------------------------------------------------
    def plan(self, start: FloatArray, goal: FloatArray) -> LatticePath:
        """A kinematically feasible collision-free path from start to (near) goal, or
        NoPathError; a start or goal in collision is a NavigationError."""
        t0 = time.perf_counter()
        cfg = self.config
        start = self.check_goal(start, "start")
        goal = self.check_goal(goal, "goal")
        H = cfg.n_headings
        dth = 2 * math.pi / H
        table = self._heuristic_table(goal[:2])
        g = self.grid
        ny, nx = g.shape

        ox, oy, res = g.origin_xy_m[0], g.origin_xy_m[1], g.resolution_m

        si, sj = g.cell(start[None, :2])[0]
        if not np.isfinite(table[sj, si]):
            # Not even a point that fits where the vehicle fits at some heading gets there.
            raise NoPathError(
                f"no_path: the goal ({goal[0]:.2f}, {goal[1]:.2f}) m is in a region of the map "
                f"the vehicle cannot reach from ({start[0]:.2f}, {start[1]:.2f}) m"
            )
        goal_bin = round(goal[2] / dth) % H
        r_min = self.params.min_turn_radius_m
        # Turning bound: reaching the goal's heading bin turns at least that many bins, and an
        # arc of the minimum radius is the shortest way to turn (less one primitive's worth of
        # turn for the bin rounding).
        bins = np.arange(H)
        turn = np.abs(((bins - goal_bin + H // 2) % H) - H // 2)
        turn_m = np.maximum(turn - 1, 0) * dth * r_min

        def h_cost(xy: FloatArray, hs: np.ndarray) -> FloatArray:
            ix = ((xy[..., 0] - ox) / res).astype(int).clip(0, nx - 1)
            iy = ((xy[..., 1] - oy) / res).astype(int).clip(0, ny - 1)
            eu = np.hypot(xy[..., 0] - goal[0], xy[..., 1] - goal[1])
            pos = np.maximum(eu, table[iy, ix]) - cfg.goal_tol_m
            return np.maximum(pos, turn_m[hs])

        # The heuristic's position part as one flat table over the padded grid (lower bound
        # minus the goal tolerance; padding cells are never read for a node on the map).
        pad, nxp, k = self._pad, self._nxp, self._k
        h_table = np.zeros((ny + 2 * pad, nxp))
        h_table[pad : pad + ny, pad : pad + nx] = table
        h_flat = h_table.reshape(-1)
        gx, gy, tol = float(goal[0]), float(goal[1]), cfg.goal_tol_m
        n_prims = len(self.primitives)
        reverse = self._reverse.tolist()
        prim_cost = self._cost.tolist()
        switch = cfg.switch_cost_m
        blocked_flat, sbin_off, sxy_all = self._blocked_flat, self._sbin_off, self._sxy
        hs_all, ends_all = self._hs, self._ends_xy
        turn_hs = turn_m[hs_all]  # (H, P): each child's turning bound
        x_cell0, y_cell0, cell = g.origin_xy_m[0], g.origin_xy_m[1], cfg.cell_m
        o_col = np.array([[ox], [oy]])
        o_row = np.array([ox, oy])
        c_row = np.array([x_cell0, y_cell0])

        h0 = round(start[2] / dth) % H
        # The start is snapped onto its heading bin; the optimiser restores its true heading.
        nodes_pose = [np.array([start[0], start[1], h0 * dth])]
        nodes_h, nodes_parent, nodes_prim = [h0], [-1], [-1]
        nodes_g = [0.0]

        def key(p: FloatArray, h: int) -> tuple[int, int, int]:
            return (
                math.floor((p[0] - x_cell0) / cell),
                math.floor((p[1] - y_cell0) / cell),
                h,
            )

        best = {key(nodes_pose[0], h0): 0.0}
        closed: set[tuple[int, int, int]] = set()
        w_h = cfg.heuristic_weight
        heap = [(w_h * float(h_cost(start[None, :2], np.array([h0]))[0]), 0)]
        expansions = 0
        found: int = -1
        while heap:
            _, n = heapq.heappop(heap)
            p, h = nodes_pose[n], nodes_h[n]
            px, py = float(p[0]), float(p[1])
            kn = key(p, h)
            if kn in closed:
                continue
            closed.add(kn)
            # Never the start itself: a path of at least one motion, so a start already near
            # the goal still gets a manoeuvre onto it (the optimiser bends it onto the goal).
            if n > 0 and h == goal_bin and math.hypot(px - gx, py - gy) <= tol:
                found = int(n)
                break
            expansions += 1
            if expansions > cfg.max_expansions:
                break
            # Every primitive's samples in one gather: blocked (or off the map) anywhere?
            u = np.floor(((sxy_all[h] + np.array([[px], [py]])) - o_col) / res).astype(np.intp)
            hit = blocked_flat[sbin_off[h] + u[1] * nxp + u[0]]
            ok = ~hit.reshape(n_prims, k).any(axis=1)
            if not ok.any():
                continue
            # Every child's heuristic and closed-set key at once (the blocked ones unused:
            # their ends lie within the padding, so the lookups stay in bounds).
            ends = ends_all[h] + np.array([px, py])
            c = ((ends - o_row) / res).astype(np.intp)
            eu = np.hypot(ends[:, 0] - gx, ends[:, 1] - gy)
            hpos = h_flat[(c[:, 1] + pad) * nxp + (c[:, 0] + pad)]
            hc = (w_h * np.maximum(np.maximum(eu, hpos) - tol, turn_hs[h])).tolist()
            kxy = np.floor((ends - c_row) / cell).astype(np.intp).tolist()
            hs = hs_all[h].tolist()
            ok_j = np.flatnonzero(ok).tolist()
            prev_rev = None if nodes_prim[n] < 0 else reverse[nodes_prim[n]]
            g_n = nodes_g[n]
            for j in ok_j:
                step = prim_cost[j]
                if prev_rev is not None and prev_rev != reverse[j]:
                    step += switch
                gn = g_n + step
                hj = hs[j]
                kk = (kxy[j][0], kxy[j][1], hj)
                if kk in closed or best.get(kk, math.inf) <= gn:
                    continue
                best[kk] = gn
                nodes_pose.append(ends[j])
                nodes_h.append(hj)
                nodes_parent.append(n)
                nodes_prim.append(j)
                nodes_g.append(gn)
                heapq.heappush(heap, (gn + hc[j], len(nodes_pose) - 1))
        if found < 0:
            raise NoPathError(
                f"no_path: no collision-free lattice path from ({start[0]:.2f}, {start[1]:.2f}) "
                f"to ({goal[0]:.2f}, {goal[1]:.2f}) m after {expansions} expansions"
            )
        chain = []
        n = found
        while n > 0:
            chain.append(n)
            n = nodes_parent[n]
        chain.reverse()
        poses = [nodes_pose[0][None]]
        dirs: list[float] = []
        for node in chain:
            parent = nodes_pose[nodes_parent[node]]
            pj = nodes_prim[node]
            s = self._samples[
                nodes_h[nodes_parent[node]], pj, : len(self.primitives[pj].samples)
            ].copy()
            s[:, 0] += parent[0]
            s[:, 1] += parent[1]
            poses.append(s)
            dirs += [-1.0 if self._reverse[pj] else 1.0] * len(s)
        all_poses = np.vstack(poses)
        all_poses[:, 2] = wrap_angle(all_poses[:, 2])
        return LatticePath(
            all_poses,
            np.array(dirs),
            float(nodes_g[found]),
            expansions,
            time.perf_counter() - t0,
        )
