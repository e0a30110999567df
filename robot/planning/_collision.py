"""Collision model from the scene's MJCF primitives: robot spheres, environment SDFs, exact checks.

Two views of the same scene. For optimisation (CHOMP, IK utilities) the arm and hand are
covered by spheres fitted to their capsules/cylinders and the environment is a set of
primitives (planes, boxes, spheres, capsules, cylinders) with closed-form signed distances,
vectorised over many sphere centres at once. For verification, `CollisionChecker` asks MuJoCo
itself (mj_collision on a private copy of the model and data) whether any robot geom touches
the environment; robot-robot pairs are excluded by the model's contype/conaffinity classes.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

from .._errors import UnknownNameError
from .._spatial import FloatArray
from ._chain import ArmChain, ChainFrames, _pose
from ._errors import PlanningError

_EPS = 1e-12
# Small finger links would need many tight spheres; a few slightly inflated ones cost less.
MIN_SPACING_M = 0.03
GT = mujoco.mjtGeom


# -- closed-form signed distances of points to primitives (local frame: geom frame) ------------
def sdf_box(p: FloatArray, half: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Signed distance (...,) and gradient (..., 3) of points p (..., 3) to an axis box."""
    q = np.abs(p) - half
    qpos = np.maximum(q, 0.0)
    out = np.linalg.norm(qpos, axis=-1)
    inside = np.minimum(q.max(axis=-1), 0.0)
    d = out + inside
    sgn = np.where(p >= 0, 1.0, -1.0)
    g_out = sgn * qpos / np.maximum(out, _EPS)[..., None]
    k = np.argmax(q, axis=-1)
    g_in = np.zeros_like(p)
    np.put_along_axis(g_in, k[..., None], np.take_along_axis(sgn, k[..., None], -1), -1)
    g = np.where((out > 0)[..., None], g_out, g_in)
    return d, g


def sdf_sphere(p: FloatArray, radius: FloatArray) -> tuple[FloatArray, FloatArray]:
    n = np.linalg.norm(p, axis=-1)
    g = p / np.maximum(n, _EPS)[..., None]
    return n - radius, g


def sdf_capsule(
    p: FloatArray, radius: FloatArray, half_len: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Capsule along local z from -half_len to +half_len."""
    t = np.clip(p[..., 2], -half_len, half_len)
    diff = p.copy()
    diff[..., 2] -= t
    n = np.linalg.norm(diff, axis=-1)
    return n - radius, diff / np.maximum(n, _EPS)[..., None]


def sdf_cylinder(
    p: FloatArray, radius: FloatArray, half_len: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Finite solid cylinder along local z."""
    rho = np.linalg.norm(p[..., :2], axis=-1)
    radial = np.zeros_like(p)
    radial[..., :2] = p[..., :2] / np.maximum(rho, _EPS)[..., None]
    axial = np.zeros_like(p)
    axial[..., 2] = np.where(p[..., 2] >= 0, 1.0, -1.0)
    dr = rho - radius
    dz = np.abs(p[..., 2]) - half_len
    er, ez = np.maximum(dr, 0.0), np.maximum(dz, 0.0)
    out = np.hypot(er, ez)
    inside = np.minimum(np.maximum(dr, dz), 0.0)
    g_out = (er[..., None] * radial + ez[..., None] * axial) / np.maximum(out, _EPS)[..., None]
    g_in = np.where((dr > dz)[..., None], radial, axial)
    return out + inside, np.where((out > 0)[..., None], g_out, g_in)


def sdf_halfspace(p: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Plane z = 0 with the solid below it (MuJoCo planes)."""
    g = np.zeros_like(p)
    g[..., 2] = 1.0
    return p[..., 2].copy(), g


def obstacle_cost(d: FloatArray, epsilon_m: float) -> tuple[FloatArray, FloatArray]:
    """CHOMP's c(d) and c'(d): linear inside, quadratic within epsilon of the surface, 0 beyond."""
    e = epsilon_m
    c = np.where(d < 0, -d + 0.5 * e, np.where(d <= e, (d - e) ** 2 / (2 * e), 0.0))
    dc = np.where(d < 0, -1.0, np.where(d <= e, (d - e) / e, 0.0))
    return c, dc


# -- robot spheres -------------------------------------------------------------------------------
@dataclass(frozen=True)
class RobotSpheres:
    """Spheres covering the arm and hand: centre in its arm link's frame, radius, link index."""

    center_link_m: FloatArray  # (S, 3)
    radius_m: FloatArray  # (S,)
    link: FloatArray  # (S,) int: 0..6 = wam_link1..7
    geom: FloatArray  # (S,) int: the MuJoCo geom each sphere covers

    def centers_world(self, chain: ArmChain, Q: FloatArray) -> tuple[FloatArray, ChainFrames]:
        fr = chain.frames(Q)
        T = fr.T_world_link[:, self.link]  # (B, S, 4, 4)
        c = np.einsum("bsij,sj->bsi", T[:, :, :3, :3], self.center_link_m) + T[:, :, :3, 3]
        return c, fr


def _fit_geom(kind: int, size: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Sphere centres (geom frame) and radii that cover one primitive geom."""
    if kind == GT.mjGEOM_SPHERE:
        return np.zeros((1, 3)), np.array([size[0]])
    if kind == GT.mjGEOM_CAPSULE:
        # Centres every `spacing` along the axis, inflated to cover the waist between two.
        r, h = size[0], size[1]
        n = int(np.ceil(2 * h / max(r, MIN_SPACING_M))) + 1
        z = np.linspace(-h, h, n)
        gap = 2 * h / (n - 1)
        return np.stack([np.zeros(n), np.zeros(n), z], 1), np.full(n, float(np.hypot(r, gap / 2)))
    if kind == GT.mjGEOM_CYLINDER:
        r, h, axis = size[0], size[1], 2
    elif kind == GT.mjGEOM_BOX:
        axis = int(np.argmax(size[:3]))
        a, b = (i for i in range(3) if i != axis)
        r, h = float(np.hypot(size[a], size[b])), size[axis]
    else:  # ellipsoid and anything else: a bounding sphere
        return np.zeros((1, 3)), np.array([float(np.max(size[:3]))])
    # Slabs of thickness 2h/n, each covered by a sphere through its rim: radius sqrt(r² + (h/n)²).
    n = max(1, int(np.ceil(2 * h / max(r, MIN_SPACING_M))))
    z = -h + (2 * np.arange(n) + 1) * h / n
    c = np.zeros((n, 3))
    c[:, axis] = z
    return c, np.full(n, float(np.hypot(r, h / n)))


def fit_robot_spheres(
    model: mujoco.MjModel, data: mujoco.MjData, chain: ArmChain
) -> tuple[RobotSpheres, FloatArray]:
    """Spheres for every collidable geom on the arm and hand; also returns those geom ids."""
    link_of_body: dict[int, int] = {b: i for i, b in enumerate(chain.link_bodies)}
    centers, radii, links, geoms = [], [], [], []
    robot_geoms = []
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        # Walk up to the nearest arm link (bodies below link 7 are the rigid hand).
        k, bb = None, b
        while bb > 0:
            if bb in link_of_body:
                k = link_of_body[bb]
                break
            bb = int(model.body_parentid[bb])
        if k is None or (model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0):
            continue
        robot_geoms.append(g)
        c_geom, r = _fit_geom(int(model.geom_type[g]), model.geom_size[g])
        T_world_geom = np.eye(4)
        T_world_geom[:3, :3] = data.geom_xmat[g].reshape(3, 3)
        T_world_geom[:3, 3] = data.geom_xpos[g]
        lb = chain.link_bodies[k]
        T_link_world = np.linalg.inv(_pose(data.xpos[lb], data.xquat[lb]))
        T_link_geom = T_link_world @ T_world_geom
        centers.append(c_geom @ T_link_geom[:3, :3].T + T_link_geom[:3, 3])
        radii.append(r)
        links.append(np.full(len(r), k))
        geoms.append(np.full(len(r), g))
    spheres = RobotSpheres(
        np.concatenate(centers), np.concatenate(radii), np.concatenate(links), np.concatenate(geoms)
    )
    return spheres, np.array(robot_geoms, dtype=int)


# -- environment primitives ------------------------------------------------------------------------
@dataclass(frozen=True)
class Primitive:
    name: str
    kind: str  # "plane" | "box" | "sphere" | "capsule" | "cylinder"
    T_world_geom: FloatArray
    size: FloatArray  # box: half extents; sphere: (r,); capsule/cylinder: (r, half length)


class Environment:
    """The environment's collidable primitives with vectorised sphere signed distances."""

    def __init__(self, primitives: Iterable[Primitive]) -> None:
        self.primitives = tuple(primitives)
        self._groups: list[tuple[str, FloatArray, FloatArray, FloatArray, FloatArray]] = []
        self._order: list[int] = []
        for kind in ("plane", "box", "sphere", "capsule", "cylinder"):
            idx = [i for i, p in enumerate(self.primitives) if p.kind == kind]
            if not idx:
                continue
            ps = [self.primitives[i] for i in idx]
            R = np.stack([p.T_world_geom[:3, :3] for p in ps])
            t = np.stack([p.T_world_geom[:3, 3] for p in ps])
            s = np.stack([np.resize(p.size, 3) for p in ps])
            if kind == "plane":
                bound = np.full(len(ps), np.inf)
            elif kind == "box":
                bound = np.linalg.norm(s, axis=1)
            elif kind == "sphere":
                bound = s[:, 0].copy()
            elif kind == "capsule":
                bound = s[:, 0] + s[:, 1]
            else:
                bound = np.hypot(s[:, 0], s[:, 1])
            self._groups.append((kind, R, t, s, bound))
            self._order.extend(idx)
        self.n = len(self.primitives)

    def distances(
        self, points_m: FloatArray, radius_m: FloatArray, cutoff_m: float = np.inf
    ) -> tuple[FloatArray, FloatArray]:
        """Signed distances (..., O) of spheres (centres (..., 3), radii broadcastable to ...)
        to each of the O primitives (grouped by kind), and gradients w.r.t. the centres
        (..., O, 3). Pairs whose bounding spheres are farther apart than `cutoff_m` are not
        evaluated: they read cutoff_m with a zero gradient (CHOMP's cost is zero there)."""
        shape = points_m.shape[:-1]
        P = points_m.reshape(-1, 3)
        r = np.broadcast_to(np.asarray(radius_m, dtype=float), shape).reshape(-1)
        M = P.shape[0]
        d_all = np.empty((M, self.n))
        g_all = np.zeros((M, self.n, 3))
        col = 0
        for kind, R, t, s, bound in self._groups:
            n = len(t)
            d = np.full((M, n), cutoff_m if np.isfinite(cutoff_m) else 1e9)
            if np.isfinite(cutoff_m):
                near = (
                    np.linalg.norm(P[:, None, :] - t[None], axis=-1) - bound[None] - r[:, None]
                    < cutoff_m
                )
                mi, ni = np.nonzero(near)
            else:
                mi, ni = (a.reshape(-1) for a in np.indices((M, n)))
            if len(mi):
                Rk = R[ni]
                p = np.einsum("kji,kj->ki", Rk, P[mi] - t[ni])
                sk = s[ni]
                if kind == "plane":
                    dk, gk = sdf_halfspace(p)
                elif kind == "box":
                    dk, gk = sdf_box(p, sk)
                elif kind == "sphere":
                    dk, gk = sdf_sphere(p, sk[:, 0])
                elif kind == "capsule":
                    dk, gk = sdf_capsule(p, sk[:, 0], sk[:, 1])
                else:
                    dk, gk = sdf_cylinder(p, sk[:, 0], sk[:, 1])
                d[mi, ni] = dk - r[mi]
                g_all[mi, col + ni] = np.einsum("kij,kj->ki", Rk, gk)
            d_all[:, col : col + n] = d
            col += n
        return d_all.reshape((*shape, self.n)), g_all.reshape((*shape, self.n, 3))


def environment_from_model(
    model: mujoco.MjModel, data: mujoco.MjData, exclude_geoms: Iterable[int]
) -> Environment:
    """Primitives for every environment geom that can touch the robot (ellipsoids as boxes)."""
    skip = set(int(g) for g in exclude_geoms)
    names = {
        GT.mjGEOM_PLANE: "plane",
        GT.mjGEOM_BOX: "box",
        GT.mjGEOM_SPHERE: "sphere",
        GT.mjGEOM_CAPSULE: "capsule",
        GT.mjGEOM_CYLINDER: "cylinder",
        GT.mjGEOM_ELLIPSOID: "box",  # conservative: the ellipsoid's bounding box
    }
    prims = []
    for g in range(model.ngeom):
        if g in skip or not (model.geom_contype[g] & 2 or model.geom_conaffinity[g] & 1):
            continue
        kind = names.get(int(model.geom_type[g]))
        if kind is None:
            continue
        T = np.eye(4)
        T[:3, :3] = data.geom_xmat[g].reshape(3, 3)
        T[:3, 3] = data.geom_xpos[g]
        size = model.geom_size[g].copy()
        prims.append(Primitive(model.geom(g).name, kind, T, size))
    return Environment(prims)


# -- exact checks with MuJoCo ------------------------------------------------------------
@dataclass(frozen=True)
class Contact:
    robot_geom: str
    env_geom: str
    dist_m: float


class CollisionChecker:
    """Exact robot-vs-environment checks with MuJoCo on a private copy of the world's scene.

    The environment is the scene as it is now (objects included); `ignore` names bodies (e.g.
    a grasp target) whose contacts with the robot don't count. `clearance_m` > 0 also reports
    configurations closer than that to the environment.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        arm_qpos_adr: FloatArray,
        chain: ArmChain,
        ignore: Iterable[str] = (),
        clearance_m: float = 0.0,
    ) -> None:
        if not np.isfinite(clearance_m) or clearance_m < 0:
            raise PlanningError(f"clearance_m must be finite and >= 0, got {clearance_m}")
        self.model = copy.deepcopy(model)
        self.data = data
        self.clearance_m = float(clearance_m)
        self._adr = np.asarray(arm_qpos_adr, dtype=int)
        self.checks = 0
        m = self.model
        body_names = [m.body(i).name for i in range(m.nbody)]
        ignored_bodies = set()
        for name in ignore:
            if name not in body_names:
                raise UnknownNameError("body to ignore", name, body_names[1:])
            ignored_bodies.add(body_names.index(name))
        link_set = set(chain.link_bodies)
        robot = np.zeros(m.ngeom, dtype=bool)
        for g in range(m.ngeom):
            bb = int(m.geom_bodyid[g])
            while bb > 0 and bb not in link_set:
                bb = int(m.body_parentid[bb])
            robot[g] = bb > 0 and (m.geom_contype[g] != 0 or m.geom_conaffinity[g] != 0)
        self.robot_geoms = np.nonzero(robot)[0]
        # The environment: every other geom the robot can touch (scene_manip.xml's bit scheme):
        # env geoms (contype 2) and fixture parts that only the robot touches (conaffinity 1,
        # e.g. the door's lever: left out, a straight path ran link 6 into it, 55 deg short).
        env = ~robot & (((m.geom_contype & 2) > 0) | ((m.geom_conaffinity & 1) > 0))
        for ge in np.nonzero(env)[0]:
            if int(m.geom_bodyid[ge]) in ignored_bodies:
                env[ge] = False
        self.env_geoms = np.nonzero(env)[0]
        # Only robot-vs-environment pairs: environment geoms keep affinity for the robot bit
        # alone (no object-object or object-table pairs to compute), ignored bodies none, and
        # the rest of the robot (torso, neck) is out of the question.
        m.geom_conaffinity[:] = 0
        m.geom_contype[:] = 0
        m.geom_contype[self.robot_geoms] = 1
        m.geom_conaffinity[self.env_geoms] = 1
        m.geom_contype[self.env_geoms] = 2
        m.geom_conaffinity[self.robot_geoms] = 2
        m.geom_margin[self.robot_geoms] = self.clearance_m
        m.geom_gap[:] = 0.0
        self._names = [m.geom(g).name for g in range(m.ngeom)]
        self._robot_mask = robot

    def _set(self, q: FloatArray) -> None:
        self.data.qpos[self._adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_collision(self.model, self.data)
        self.checks += 1

    def contacts(self, q_arm_rad: FloatArray) -> list[Contact]:
        """Robot-environment contacts (closer than the clearance) at one arm configuration."""
        self._set(np.asarray(q_arm_rad, dtype=float))
        out = []
        d = self.data
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if self._robot_mask[g2]:
                g1, g2 = g2, g1
            if float(c.dist) < self.clearance_m:
                out.append(Contact(self._names[g1], self._names[g2], float(c.dist)))
        return out

    def in_collision(self, q_arm_rad: FloatArray) -> bool:
        self._set(np.asarray(q_arm_rad, dtype=float))
        d = self.data
        if d.ncon == 0:
            return False
        return bool(np.any(d.contact.dist[: d.ncon] < self.clearance_m))

    def segment_free(self, q0: FloatArray, q1: FloatArray, max_step_rad: float = 0.03) -> bool:
        """Both ends and configurations every `max_step_rad` (largest joint) between are free."""
        q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        n = max(1, int(np.ceil(np.max(np.abs(q1 - q0)) / max_step_rad)))
        # Check the end first, then bisection order: a collision is usually found sooner.
        return all(not self.in_collision(q0 + (q1 - q0) * (s / n)) for s in _bisection_order(n))

    def path_free(self, path: FloatArray, max_step_rad: float = 0.03) -> bool:
        P = np.asarray(path, dtype=float)
        return all(self.segment_free(P[i], P[i + 1], max_step_rad) for i in range(len(P) - 1))


def _bisection_order(n: int) -> list[int]:
    """0..n with the ends first, then midpoints coarse to fine."""
    order, seen = [n, 0], {0, n}
    step = n
    while step > 1:
        half = step // 2 if step % 2 == 0 else (step + 1) // 2
        for s in range(half, n, step):
            if s not in seen:
                seen.add(s)
                order.append(s)
        step = half
    order.extend(s for s in range(n + 1) if s not in seen)
    return order


@dataclass
class PlanningScene:
    """Everything a planner computes with, built once per query from the world's current state."""

    chain: ArmChain
    spheres: RobotSpheres
    env: Environment
    checker: CollisionChecker
    q_lower: FloatArray
    q_upper: FloatArray

    @staticmethod
    def build(
        model: mujoco.MjModel,
        data: mujoco.MjData,
        arm_qpos_adr: FloatArray,
        ignore: Iterable[str] = (),
        clearance_m: float = 0.0,
        *,
        arm_joints: tuple[str, ...],
        ee_site: str,
    ) -> PlanningScene:
        """From a scene model and a private copy of its data (`World.clone_data()`), for the
        arm of those joints (the robot spec's) with its tool at `ee_site`."""
        ignore = tuple(ignore)
        chain = ArmChain(model, data, arm_joints, ee_site)
        spheres, _ = fit_robot_spheres(model, data, chain)
        checker = CollisionChecker(model, data, arm_qpos_adr, chain, ignore, clearance_m)
        env_skip = [g for g in range(model.ngeom) if g not in set(checker.env_geoms.tolist())]
        env = environment_from_model(model, data, env_skip)
        return PlanningScene(chain, spheres, env, checker, chain.q_lower, chain.q_upper)

    def sphere_distances(self, Q: FloatArray, cutoff_m: float = np.inf) -> FloatArray:
        """Signed distance (B, S) of each robot sphere to the nearest environment primitive
        (read as `cutoff_m` where nothing is nearer than that)."""
        c, _ = self.spheres.centers_world(self.chain, Q)
        d, _ = self.env.distances(c, self.spheres.radius_m, cutoff_m)
        return d.min(axis=-1) if d.shape[-1] else np.full(c.shape[:2], np.inf)
