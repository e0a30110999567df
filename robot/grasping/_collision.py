"""The controller's collision model: robot link capsules against the table plane and object
capsules, as one-sided distance tasks d(q) >= d_safe (APPLE III-B's primitive distances).

Robot primitives are read from the robot MJCF's contact geoms: capsules stay capsules, a
cylinder becomes the capsule inscribed along its axis (a flat one a sphere), a box the capsule
along its longest axis. Each is fixed in its body's pinocchio frame (the offset is measured
once against MuJoCo's own kinematics, so pinocchio's placement of nested fixed bodies cannot
shift it). Scene primitives are built the same way from the objects' geoms.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
import pinocchio as pin

from .._assets import ROBOT_JOINTS, ROBOT_XML
from .._kinematics import RobotModel
from .._spatial import FloatArray
from ._errors import GraspingError
from ._primitives import capsule_capsule, capsule_plane, norms
from ._tasks import KinematicState, Rows, _check_gain

# Links too close to the shoulder to reach the table or objects are left out (their capsules
# would only add rows); the hand's pads and knuckle boxes are covered by the palm and fingers.
_SKIP_BODIES = ("torso", "wam_base", "wam_link1", "wam_link2")
_SKIP_GEOMS = ("hand_f1_knuckle_geom", "hand_f2_knuckle_geom", "hand_f3_knuckle_geom")


@dataclass(frozen=True)
class Capsules:
    """k capsules: endpoints a, b (k×3) and radii (k,); spheres have a == b."""

    a: FloatArray
    b: FloatArray
    radius: FloatArray
    names: tuple[str, ...]

    @property
    def k(self) -> int:
        return len(self.names)


def geom_capsule(
    gtype: int, size: FloatArray, pos: FloatArray, R: FloatArray
) -> tuple[FloatArray, FloatArray, float] | None:
    """A capsule (a, b, r) bounding or approximating one MuJoCo geom, in the geom's parent frame."""
    if gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
        r, hl = float(size[0]), float(size[1])
    elif gtype == mujoco.mjtGeom.mjGEOM_CYLINDER:
        r, hl = float(size[0]), max(float(size[1]) - float(size[0]), 0.0)
    elif gtype == mujoco.mjtGeom.mjGEOM_SPHERE:
        r, hl = float(size[0]), 0.0
    elif gtype == mujoco.mjtGeom.mjGEOM_BOX:
        k = int(np.argmax(size))
        others = [i for i in range(3) if i != k]
        r = float(np.hypot(size[others[0]], size[others[1]]))
        hl = max(float(size[k]) - r, 0.0)
        axis = R[:, k]
        return pos - hl * axis, pos + hl * axis, r
    else:
        return None
    axis = R[:, 2]
    return pos - hl * axis, pos + hl * axis, r


@dataclass(frozen=True)
class RobotCapsules:
    """Robot capsules: endpoints fixed in their geoms' frames, placed by MuJoCo's kinematics
    (one `mj_kinematics` gives every geom pose as arrays, ~10x cheaper than fetching pinocchio
    frames one by one); `fids` are the pinocchio body frames the Jacobians are taken on."""

    fids: np.ndarray  # (k,) pinocchio body frame per capsule
    a_geom: FloatArray  # (k, 3) endpoints in the geom frame
    b_geom: FloatArray
    radius: FloatArray
    names: tuple[str, ...]
    hand: np.ndarray  # (k,) bool: palm and finger capsules (allowed to touch the target)
    geom_ids: np.ndarray
    mj_model: mujoco.MjModel = field(repr=False)
    mj_data: mujoco.MjData = field(repr=False)
    qadr: np.ndarray = field(repr=False)  # qpos address of each ROBOT_JOINTS entry

    def world(self, kin: KinematicState) -> tuple[FloatArray, FloatArray]:
        """World endpoints a, b (k×3) at the state's configuration."""
        d = self.mj_data
        d.qpos[self.qadr] = kin.q
        mujoco.mj_kinematics(self.mj_model, d)
        R = d.geom_xmat[self.geom_ids].reshape(-1, 3, 3)
        p = d.geom_xpos[self.geom_ids]
        a = np.einsum("kij,kj->ki", R, self.a_geom) + p
        b = np.einsum("kij,kj->ki", R, self.b_geom) + p
        return a, b


def robot_capsules(robot: RobotModel) -> RobotCapsules:
    """The robot's contact geoms below the shoulder, as capsules (their own MuJoCo model)."""
    m = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    d = mujoco.MjData(m)
    qadr = np.array(
        [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in ROBOT_JOINTS]
    )
    fids, al, bl, rr, names, hand, gids = [], [], [], [], [], [], []
    for g in range(m.ngeom):
        if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
            continue
        body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, m.geom_bodyid[g])
        gname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        if body is None or body in _SKIP_BODIES or gname in _SKIP_GEOMS:
            continue
        cap = geom_capsule(int(m.geom_type[g]), m.geom_size[g], np.zeros(3), np.eye(3))
        if cap is None:
            continue
        fid = int(robot.model.getFrameId(body, pin.FrameType.BODY))
        if fid >= robot.model.nframes:
            raise GraspingError(f"robot body {body!r} has no pinocchio frame")
        fids.append(fid)
        al.append(cap[0])
        bl.append(cap[1])
        rr.append(cap[2])
        names.append(gname)
        hand.append(body.startswith("hand_"))
        gids.append(g)
    return RobotCapsules(
        np.array(fids),
        np.array(al),
        np.array(bl),
        np.array(rr),
        tuple(names),
        np.array(hand),
        np.array(gids),
        m,
        d,
        qadr,
    )


@dataclass(frozen=True)
class Scene:
    """World-fixed obstacles: the table's top plane and object capsules (with owner names)."""

    table_z_m: float | None
    capsules: Capsules
    owners: tuple[str, ...]  # object name per capsule


def scene_from_world(world: object, exclude: tuple[str, ...] = ()) -> Scene:
    """Obstacles of a World (robot/ internal: reads the compiled model and a data clone)."""
    from .._world import World

    if not isinstance(world, World):
        raise GraspingError(f"expected a robot.World, got {type(world).__name__}")
    m, d = world.mj_model, world.clone_data()
    a, b, r, names, owners = [], [], [], [], []
    for obj in world.objects:
        if obj in exclude:
            continue
        bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, obj)
        for g in np.nonzero(m.geom_bodyid == bid)[0]:
            if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
                continue
            cap = geom_capsule(
                int(m.geom_type[g]),
                m.geom_size[g],
                d.geom_xpos[g].copy(),
                d.geom_xmat[g].reshape(3, 3),
            )
            if cap is None:
                continue
            a.append(cap[0])
            b.append(cap[1])
            r.append(cap[2])
            names.append(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"{obj}_{g}")
            owners.append(obj)
    caps = Capsules(
        np.array(a).reshape(-1, 3), np.array(b).reshape(-1, 3), np.array(r), tuple(names)
    )
    return Scene(world.table_height_m(), caps, tuple(owners))


class DistanceTask:
    """d_i(q) >= d_safe for robot-capsule × obstacle pairs within `influence_m` (hard level).

    Rows: grad d_i · qd >= gain (d_safe - d_i) (the velocity damper: approach slows as the
    gap closes, and a pair already too close is pushed apart). `error` / `jacobian` cover all
    pairs (for tests); `rows` only the pairs inside the influence distance. Pairs between the
    hand and the grasp target are left out: the fingers are meant to touch it.
    """

    name = "collision"

    def __init__(
        self,
        robot_caps: RobotCapsules,
        scene: Scene,
        target: str | None = None,
        d_safe_m: float = 0.02,
        influence_m: float = 0.10,
        gain_1_s: float = 5.0,
    ) -> None:
        self.robot_caps, self.scene = robot_caps, scene
        self.d_safe_m, self.influence_m = float(d_safe_m), float(influence_m)
        if not 0 <= self.d_safe_m < self.influence_m:
            raise GraspingError(
                f"need 0 <= d_safe ({d_safe_m} m) < influence distance ({influence_m} m)"
            )
        self.gain_1_s = _check_gain(gain_1_s, "collision")
        kr, ke = len(robot_caps.names), scene.capsules.k
        gi, gj = np.meshgrid(np.arange(kr), np.arange(ke), indexing="ij")
        ri: np.ndarray = gi.ravel()
        ei: np.ndarray = gj.ravel()
        if target is not None and ke:
            owners = np.array(scene.owners)
            keep = ~(robot_caps.hand[ri] & (owners[ei] == target))
            ri, ei = ri[keep], ei[keep]
        self._ri, self._ei = ri, ei
        self._allowed = np.zeros((kr, ke), dtype=bool)
        self._allowed[ri, ei] = True
        self._plane = scene.table_z_m is not None
        self.last_min_distance_m = np.inf
        sc = scene.capsules
        self._env_mid = 0.5 * (sc.a + sc.b)
        self._env_rad = 0.5 * np.linalg.norm(sc.b - sc.a, axis=1) + sc.radius

    def _distances(
        self, kin: KinematicState, cull: bool = False
    ) -> tuple[FloatArray, FloatArray, FloatArray, np.ndarray]:
        """All distances, gradient directions u (k×3) at robot points p (k×3), robot capsule idx."""
        a, b = self.robot_caps.world(kin)
        rr = self.robot_caps.radius
        ds, us, ps, idx = [], [], [], []
        if self._plane:
            n = np.array([0.0, 0.0, 1.0])
            dp, low = capsule_plane(a, b, rr, n, float(self.scene.table_z_m))  # type: ignore[arg-type]
            ds.append(dp)
            us.append(np.broadcast_to(n, low.shape))
            ps.append(low)
            idx.append(np.arange(len(rr)))
        if len(self._ri):
            sc = self.scene.capsules
            if cull:
                # Bounding spheres first: exact capsule distances only for pairs that can be
                # inside the influence distance (most of the scene is far from the arm).
                mid = 0.5 * (a + b)
                rad = 0.5 * norms(b - a) + rr
                diff = mid[:, None, :] - self._env_mid[None, :, :]
                gap = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff)) - rad[:, None] - self._env_rad
                ri, ei = np.nonzero(self._allowed & (gap < self.influence_m))
            else:
                ri, ei = self._ri, self._ei
            if len(ri):
                d, c1, _, u = capsule_capsule(
                    a[ri], b[ri], rr[ri], sc.a[ei], sc.b[ei], sc.radius[ei]
                )
                ds.append(d)
                us.append(u)
                ps.append(c1)
                idx.append(ri)
        if not ds:
            return np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, int)
        return np.concatenate(ds), np.vstack(us), np.vstack(ps), np.concatenate(idx)

    def error(self, kin: KinematicState) -> FloatArray:
        return self._distances(kin)[0]

    def min_distance(self, kin: KinematicState) -> float:
        d = self.error(kin)
        return float(d.min()) if len(d) else np.inf

    def _grad(
        self, kin: KinematicState, u: FloatArray, p: FloatArray, idx: np.ndarray
    ) -> FloatArray:
        Jp = kin.point_jacobians(self.robot_caps.fids[idx], p)
        return np.einsum("ki,kij->kj", u, Jp)

    def jacobian(self, kin: KinematicState) -> FloatArray:
        _, u, p, idx = self._distances(kin)
        return self._grad(kin, u, p, idx)

    def rows(self, kin: KinematicState) -> Rows:
        d, u, p, idx = self._distances(kin, cull=True)
        # Every pair left out by culling is farther than the influence distance.
        self.last_min_distance_m = float(d.min()) if len(d) else np.inf
        act = d < self.influence_m
        if not np.any(act):
            return Rows(np.zeros((0, 7)), np.zeros(0), np.zeros(0), self.name)
        A = self._grad(kin, u[act], p[act], idx[act])
        lower = self.gain_1_s * (self.d_safe_m - d[act])
        return Rows(A, lower, np.full(len(lower), np.inf), self.name)
