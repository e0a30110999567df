"""The controller's collision model: robot link capsules against the table plane, object
capsules and object boxes, as one-sided distance tasks d(q) >= d_safe (APPLE III-B's primitive
distances).

Robot primitives are read from the robot MJCF's contact geoms: capsules stay capsules, a
cylinder becomes the capsule inscribed along its axis (a flat one a sphere), a box the capsule
along its longest axis. Each is fixed in its body's pinocchio frame (the offset is measured
once against MuJoCo's own kinematics, so pinocchio's placement of nested fixed bodies cannot
shift it). Scene primitives are built from the objects' geoms: boxes stay oriented boxes (exact
capsule-box distances), spheres and capsules stay themselves, a cylinder becomes its inscribed
capsule and an ellipsoid its bounding capsule.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
import pinocchio as pin

from .._kinematics import RobotModel
from .._names import body_id, joint_id, site_id
from .._spatial import FloatArray
from ._errors import GraspingError
from ._primitives import capsule_box, capsule_plane, cross, cross3, norms
from ._tasks import N_ARM, KinematicState, Rows, _check_gain

# Links too close to the shoulder to reach the table or objects are left out (their capsules
# would only add rows): the bodies the arm's third joint hangs from. The BarrettHand's knuckle
# boxes are covered by the palm and fingers.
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
    elif gtype == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        # The bounding capsule: along the longest semi-axis a, radius the middle one b,
        # half-length a - b (a point of the ellipsoid at |x| > a - b is within b of the end).
        order = np.argsort(size[:3])
        k, r = int(order[2]), float(size[order[1]])
        hl = float(size[k]) - r
        axis = R[:, k]
        return pos - hl * axis, pos + hl * axis, r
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
class Boxes:
    """k oriented boxes: rotations R (k×3×3, box to world), centres (k×3), half extents (k×3)."""

    R: FloatArray
    center: FloatArray
    half: FloatArray
    names: tuple[str, ...]

    @property
    def k(self) -> int:
        return len(self.names)

    @staticmethod
    def empty() -> Boxes:
        return Boxes(np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros((0, 3)), ())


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
    finger: np.ndarray  # (k,) bool: capsules that move with a gripper joint
    geom_ids: np.ndarray
    mj_model: mujoco.MjModel = field(repr=False)
    mj_data: mujoco.MjData = field(repr=False)
    qadr: np.ndarray = field(repr=False)  # qpos address of each robot joint entry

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
    spec = robot.spec
    m = mujoco.MjModel.from_xml_path(str(spec.mjcf))
    d = mujoco.MjData(m)
    qadr = np.array([m.jnt_qposadr[joint_id(m, j)] for j in spec.joints])
    skip = _ancestors(m, int(m.jnt_bodyid[joint_id(m, spec.arm.joints[min(2, len(spec.arm) - 1)])]))
    hand_root = int(m.site_bodyid[site_id(m, spec.ee_site)])
    gripper_bodies = (
        {int(m.jnt_bodyid[joint_id(m, j)]) for j in spec.gripper.group.joints}
        if spec.gripper is not None
        else set()
    )
    fids, al, bl, rr, names, hand, finger, gids = [], [], [], [], [], [], [], []
    for g in range(m.ngeom):
        if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
            continue
        bid = int(m.geom_bodyid[g])
        body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, bid)
        gname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        if body is None or bid in skip or gname in _SKIP_GEOMS:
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
        chain = _ancestors(m, bid) | {bid}
        hand.append(hand_root in chain)
        finger.append(bool(chain & gripper_bodies))
        gids.append(g)
    return RobotCapsules(
        np.array(fids),
        np.array(al),
        np.array(bl),
        np.array(rr),
        tuple(names),
        np.array(hand),
        np.array(finger, dtype=bool),
        np.array(gids),
        m,
        d,
        qadr,
    )


def _ancestors(m: mujoco.MjModel, body: int) -> set[int]:
    """The bodies a body hangs from, up to the world (excluded)."""
    out = set()
    b = int(m.body_parentid[body])
    while b > 0:
        out.add(b)
        b = int(m.body_parentid[b])
    return out


@dataclass(frozen=True)
class Scene:
    """World-fixed obstacles: the table's top plane, object capsules and object boxes (with
    the owning object's name per primitive)."""

    table_z_m: float | None
    capsules: Capsules
    owners: tuple[str, ...]  # object name per capsule
    boxes: Boxes = field(default_factory=Boxes.empty)
    box_owners: tuple[str, ...] = ()  # object name per box


def scene_from_world(world: object, exclude: tuple[str, ...] = ()) -> Scene:
    """Obstacles of a World (robot/ internal: reads the compiled model and a data clone)."""
    from .._world import World

    if not isinstance(world, World):
        raise GraspingError(f"expected a robot.World, got {type(world).__name__}")
    m, d = world.mj_model, world.clone_data()
    a, b, r, names, owners = [], [], [], [], []
    bR, bc, bh, bnames, bowners = [], [], [], [], []
    for obj in world.objects:
        if obj in exclude:
            continue
        bid = body_id(m, obj)
        for g in np.nonzero(m.geom_bodyid == bid)[0]:
            if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
                continue
            gname = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"{obj}_{g}"
            R = d.geom_xmat[g].reshape(3, 3).copy()
            if int(m.geom_type[g]) == mujoco.mjtGeom.mjGEOM_BOX:
                bR.append(R)
                bc.append(d.geom_xpos[g].copy())
                bh.append(m.geom_size[g][:3].copy())
                bnames.append(gname)
                bowners.append(obj)
                continue
            cap = geom_capsule(int(m.geom_type[g]), m.geom_size[g], d.geom_xpos[g].copy(), R)
            if cap is None:
                continue
            a.append(cap[0])
            b.append(cap[1])
            r.append(cap[2])
            names.append(gname)
            owners.append(obj)
    caps = Capsules(
        np.array(a).reshape(-1, 3), np.array(b).reshape(-1, 3), np.array(r), tuple(names)
    )
    boxes = Boxes(
        np.array(bR).reshape(-1, 3, 3),
        np.array(bc).reshape(-1, 3),
        np.array(bh).reshape(-1, 3),
        tuple(bnames),
    )
    return Scene(world.table_height_m(), caps, tuple(owners), boxes, tuple(bowners))


def capsule_frames(a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Capsule axes (endpoints a, b: k×3) as segment boxes: rotations whose z is the axis
    (k×3×3) and half extents (0, 0, half-length) (k×3). A sphere gets the identity."""
    k = len(a)
    R = np.tile(np.eye(3), (k, 1, 1))
    half = np.zeros((k, 3))
    for i in range(k):
        ax = b[i] - a[i]
        hl = 0.5 * float(np.linalg.norm(ax))
        if hl < 1e-12:
            continue
        z = ax / (2.0 * hl)
        x = cross3(z, [1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else cross3(z, [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        R[i] = np.column_stack([x, cross3(z, x), z])
        half[i, 2] = hl
    return R, half


class DistanceTask:
    """d_i(q) >= d_safe for robot-capsule × obstacle pairs within `influence_m` (hard level).

    Obstacles are the table plane, the scene's capsules and its oriented boxes. Rows:
    grad d_i · qd >= gain (d_safe - d_i) (the velocity damper: approach slows as the gap
    closes, and a pair already too close is pushed apart). `error` / `jacobian` cover all
    pairs (plane, then capsules, then boxes; for tests); `rows` only the pairs inside the
    influence distance. Pairs between the hand and the grasp target are left out: the fingers
    are meant to touch it.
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
        sc, bx = scene.capsules, scene.boxes
        # Obstacles as one list: capsules 0..kc-1, then boxes kc..kc+kb-1.
        kr = len(robot_caps.names)
        self._ob_names = sc.names + bx.names
        self._ob_kinds = ("capsule",) * sc.k + ("box",) * bx.k
        ke = sc.k + bx.k
        gi, gj = np.meshgrid(np.arange(kr), np.arange(ke), indexing="ij")
        ri: np.ndarray = gi.ravel()
        ei: np.ndarray = gj.ravel()
        if target is not None and ke:
            owners = np.array(scene.owners + scene.box_owners)
            keep = ~(robot_caps.hand[ri] & (owners[ei] == target))
            ri, ei = ri[keep], ei[keep]
        self._ri, self._ei = ri, ei
        self._allowed = np.zeros((kr, ke), dtype=bool)
        self._allowed[ri, ei] = True
        self._plane = scene.table_z_m is not None
        self.last_min_distance_m = np.inf
        # Every obstacle as a rounded box (rotation, centre, half extents, rounding radius): a
        # box has no rounding; a capsule is the segment box (0, 0, L) rounded by its radius. One
        # exact capsule-box computation then covers every pair.
        R, half = capsule_frames(sc.a, sc.b)
        self._ob_R = np.concatenate([R, bx.R]).reshape(-1, 3, 3)
        self._ob_c = np.vstack([0.5 * (sc.a + sc.b), bx.center]).reshape(-1, 3)
        self._ob_h = np.vstack([half, bx.half]).reshape(-1, 3)
        self._ob_r = np.concatenate([sc.radius, np.zeros(bx.k)])
        # Bounding spheres of the obstacles, for culling.
        self._env_mid = self._ob_c
        self._env_rad = norms(self._ob_h) + self._ob_r
        self._n = np.array([0.0, 0.0, 1.0])
        self._n_rows = np.tile(self._n, (kr, 1))
        self._arange_r = np.arange(kr)
        # Robot capsule -> slot of its body frame (Jacobians are fetched once per frame).
        ufids, slot = np.unique(robot_caps.fids, return_inverse=True)
        self._ufids: list[int] = [int(f) for f in ufids]
        self._cap_slot = slot.ravel()
        self._J = np.zeros((len(ufids), 6, N_ARM))
        self._o = np.zeros((len(ufids), 3))

    def _distances(
        self, kin: KinematicState, cull: bool = False
    ) -> tuple[FloatArray, FloatArray, FloatArray, np.ndarray]:
        """All distances, gradient directions u (k×3) at robot points p (k×3), robot capsule idx."""
        a, b = self.robot_caps.world(kin)
        rr = self.robot_caps.radius
        ds, us, ps, idx = [], [], [], []
        if self._plane:
            n = self._n
            dp, low = capsule_plane(a, b, rr, n, float(self.scene.table_z_m))  # type: ignore[arg-type]
            ds.append(dp)
            us.append(self._n_rows)
            ps.append(low)
            idx.append(self._arange_r)
        if len(self._ri):
            if cull:
                # Bounding spheres first: exact distances only for pairs that can be inside
                # the influence distance (most of the scene is far from the arm).
                mid = 0.5 * (a + b)
                rad = 0.5 * norms(b - a) + rr
                diff = mid[:, None, :] - self._env_mid[None, :, :]
                gap = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff)) - rad[:, None] - self._env_rad
                ri, ei = np.nonzero(self._allowed & (gap < self.influence_m))
            else:
                ri, ei = self._ri, self._ei
            if len(ri):
                d, c1, u = capsule_box(
                    a[ri], b[ri], rr[ri], self._ob_R[ei], self._ob_c[ei], self._ob_h[ei]
                )
                ds.append(d - self._ob_r[ei])
                us.append(u)
                ps.append(c1)
                idx.append(ri)
        if not ds:
            return np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0, int)
        return np.concatenate(ds), np.vstack(us), np.vstack(ps), np.concatenate(idx)

    def labels(self) -> list[tuple[str, str, str]]:
        """(robot geom, obstacle, obstacle kind: plane/capsule/box) per row of `error`."""
        rn = self.robot_caps.names
        out = [(n, "table", "plane") for n in rn] if self._plane else []
        out += [
            (rn[i], self._ob_names[e], self._ob_kinds[e])
            for i, e in zip(self._ri.tolist(), self._ei.tolist(), strict=True)
        ]
        return out

    def error(self, kin: KinematicState) -> FloatArray:
        return self._distances(kin)[0]

    def min_distance(self, kin: KinematicState) -> float:
        d = self.error(kin)
        return float(d.min()) if len(d) else np.inf

    def _grad(
        self, kin: KinematicState, u: FloatArray, p: FloatArray, idx: np.ndarray
    ) -> FloatArray:
        """Rows u · v_p over the arm's joint velocities, v_p = v_o + w × (p - o) of the point p
        on robot capsule idx: u · v_o + ((p - o) × u) · w, one einsum over [u; (p - o) × u]."""
        slot = self._cap_slot[idx]
        need = sorted(set(slot.tolist()))  # a handful of frames: cheaper than np.unique
        J, o = self._J, self._o
        for i in need:
            fid = self._ufids[i]
            J[i] = kin.jacobian(fid)
            o[i] = kin.pose(fid)[1]
        w = np.empty((len(idx), 6))
        w[:, :3] = u
        w[:, 3:] = cross(p - o[slot], u)
        return np.einsum("ki,kij->kj", w, J[slot])

    def jacobian(self, kin: KinematicState) -> FloatArray:
        _, u, p, idx = self._distances(kin)
        return self._grad(kin, u, p, idx)

    def rows(self, kin: KinematicState) -> Rows:
        d, u, p, idx = self._distances(kin, cull=True)
        # Every pair left out by culling is farther than the influence distance.
        self.last_min_distance_m = float(d.min()) if len(d) else np.inf
        act = d < self.influence_m
        if not np.any(act):
            return Rows(np.zeros((0, N_ARM)), np.zeros(0), np.zeros(0), self.name)
        A = self._grad(kin, u[act], p[act], idx[act])
        lower = self.gain_1_s * (self.d_safe_m - d[act])
        return Rows(A, lower, np.full(len(lower), np.inf), self.name)
