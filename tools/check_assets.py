"""Check the robot and scene MJCF files under robot/assets/.

Loads robot/assets/arms_robot.xml and robot/assets/scene_bench.xml in MuJoCo and the robot file in
pinocchio, and prints:
  * sizes (nq/nv/nu), joints with their qpos/dof addresses, actuators, sensors, cameras;
  * pinocchio vs MuJoCo max abs errors over 100 random robot configurations (robot model and the
    robot block of the scene model): ee_site FK (position, rotation), ee_site frame Jacobian
    (mj_jacSite vs getFrameJacobian LOCAL_WORLD_ALIGNED), mass matrix (mj_fullM vs crba),
    bias forces (qfrc_bias vs rnea(q, v, 0)) and rnea(q, v, a) vs M a + bias;
  * the worst static gravity torque (arm + hand + 2 kg at grasp_site) against the torque limits;
  * what the tof camera sees of the table workspace at neck pose zero;
  * the F/T reading at home and palm/finger tactile sums with a ball held in the hand;
  * each bench object's drift and tilt over 5 s (after 1 s settling) with the robot held at
    "home", and mj_step rates.
Exit status 1 if a check fails. Run: python tools/check_assets.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from robot import BENCH_OBJECTS

OBJ = mujoco.mjtObj
ASSETS = Path(__file__).resolve().parent.parent / "robot" / "assets"
ROBOT_XML = ASSETS / "arms_robot.xml"
SCENE_XML = ASSETS / "scene_bench.xml"
OBJECTS = BENCH_OBJECTS
TOL = 1e-9
failures: list[str] = []


def check(ok: object, what: str) -> None:
    if not bool(ok):
        failures.append(what)
    print(f"  [{'ok' if ok else 'FAIL'}] {what}")


def name(m: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
    return mujoco.mj_id2name(m, obj, i) or f"<{i}>"


def describe(m: mujoco.MjModel, label: str) -> None:
    print(
        f"\n== {label}: nq={m.nq} nv={m.nv} nu={m.nu} nbody={m.nbody} ngeom={m.ngeom} "
        f"nsensor={m.nsensor} (nsensordata={m.nsensordata}) ncam={m.ncam}"
    )
    jt = {0: "free", 1: "ball", 2: "slide", 3: "hinge"}
    print("  joints (name type qposadr dofadr range):")
    for j in range(m.njnt):
        rng = f"[{m.jnt_range[j, 0]:.4g}, {m.jnt_range[j, 1]:.4g}]" if m.jnt_limited[j] else "-"
        print(
            f"    {name(m, OBJ.mjOBJ_JOINT, j):22s} {jt[int(m.jnt_type[j])]:5s} "
            f"q{m.jnt_qposadr[j]:<3d} v{m.jnt_dofadr[j]:<3d} {rng}"
        )


def describe_robot_io(m: mujoco.MjModel) -> None:
    print("  actuators (name joint ctrlrange):")
    for a in range(m.nu):
        j = m.actuator_trnid[a, 0]
        print(
            f"    {name(m, OBJ.mjOBJ_ACTUATOR, a):20s} {name(m, OBJ.mjOBJ_JOINT, j):16s} "
            f"[{m.actuator_ctrlrange[a, 0]:g}, {m.actuator_ctrlrange[a, 1]:g}]"
        )
    names = [name(m, OBJ.mjOBJ_SENSOR, s) for s in range(m.nsensor)]
    tactile = [n for n in names if n.startswith("tactile_")]
    other = [
        f"{n}(adr {m.sensor_adr[i]}, dim {m.sensor_dim[i]})"
        for i, n in enumerate(names)
        if not n.startswith("tactile_")
    ]
    print(
        f"  sensors: {', '.join(other)}; {len(tactile)} touch sensors "
        f"{tactile[0]} .. {tactile[-1]} (sensordata adr "
        f"{m.sensor_adr[names.index(tactile[0])]}..{m.sensor_adr[names.index(tactile[-1])]})"
    )
    for pad in ("palm", "f1", "f2", "f3"):
        cells = [n for n in tactile if n.startswith(f"tactile_{pad}_")]
        sites_ok = all(mujoco.mj_name2id(m, OBJ.mjOBJ_SITE, c) >= 0 for c in cells)
        check(
            len(cells) == 24 and sites_ok,
            f"pad {pad}: 24 touch sensors, each on the site of the same name",
        )
    print("  cameras (name body fovy resolution):")
    for c in range(m.ncam):
        print(
            f"    {name(m, OBJ.mjOBJ_CAMERA, c):13s} {name(m, OBJ.mjOBJ_BODY, m.cam_bodyid[c]):6s} "
            f"{m.cam_fovy[c]:.1f} {m.cam_resolution[c][0]}x{m.cam_resolution[c][1]}"
        )


def robot_maps(m: mujoco.MjModel, pm: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo qpos and dof addresses of pinocchio's q/v entries, matched by joint name."""
    qadr = np.zeros(pm.nq, dtype=int)
    vadr = np.zeros(pm.nv, dtype=int)
    for jid in range(1, pm.njoints):
        jname = pm.names[jid]
        mj = mujoco.mj_name2id(m, OBJ.mjOBJ_JOINT, jname)
        assert mj >= 0, f"{jname} missing in MuJoCo model"
        assert pm.joints[jid].nq == 1 and pm.joints[jid].nv == 1
        qadr[pm.joints[jid].idx_q] = m.jnt_qposadr[mj]
        vadr[pm.joints[jid].idx_v] = m.jnt_dofadr[mj]
    return qadr, vadr


def compare(m: mujoco.MjModel, pm: pin.Model, label: str, n: int = 100) -> None:
    pd = pm.createData()
    d = mujoco.MjData(m)
    qadr, vadr = robot_maps(m, pm)
    print(
        f"\n== pinocchio vs MuJoCo ({label}), {n} random configurations; "
        f"pin q index -> mj qpos adr {qadr.tolist()}"
    )
    site = mujoco.mj_name2id(m, OBJ.mjOBJ_SITE, "ee_site")
    fid = pm.getFrameId("ee_site")
    gsite = mujoco.mj_name2id(m, OBJ.mjOBJ_SITE, "grasp_site")
    gfid = pm.getFrameId("grasp_site")
    rng = np.random.default_rng(0)
    lo, hi = pm.lowerPositionLimit, pm.upperPositionLimit
    err = dict(fk_pos=0.0, fk_rot=0.0, grasp_pos=0.0, jac=0.0, M=0.0, bias=0.0, rnea_a=0.0)
    jacp = np.zeros((3, m.nv))
    jacr = np.zeros((3, m.nv))
    M = np.zeros((m.nv, m.nv))
    for _ in range(n):
        q = rng.uniform(lo, hi)
        v = rng.normal(0.0, 1.0, pm.nv)
        a = rng.normal(0.0, 1.0, pm.nv)
        mujoco.mj_resetData(m, d)
        d.qpos[qadr] = q
        d.qvel[vadr] = v
        mujoco.mj_forward(m, d)
        pin.forwardKinematics(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        oMf = pd.oMf[fid]
        err["fk_pos"] = max(err["fk_pos"], np.abs(oMf.translation - d.site_xpos[site]).max())
        err["fk_rot"] = max(
            err["fk_rot"], np.abs(oMf.rotation - d.site_xmat[site].reshape(3, 3)).max()
        )
        err["grasp_pos"] = max(
            err["grasp_pos"], np.abs(pd.oMf[gfid].translation - d.site_xpos[gsite]).max()
        )
        mujoco.mj_jacSite(m, d, jacp, jacr, site)
        J = pin.computeFrameJacobian(pm, pd, q, fid, pin.LOCAL_WORLD_ALIGNED)
        err["jac"] = max(
            err["jac"], np.abs(J[:3] - jacp[:, vadr]).max(), np.abs(J[3:] - jacr[:, vadr]).max()
        )
        mujoco.mj_fullM(m, d, M)
        Mp = pin.crba(pm, pd, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        Mm = M[np.ix_(vadr, vadr)]
        err["M"] = max(err["M"], np.abs(Mp - Mm).max())
        bias = d.qfrc_bias[vadr]
        err["bias"] = max(err["bias"], np.abs(pin.rnea(pm, pd, q, v, np.zeros(pm.nv)) - bias).max())
        err["rnea_a"] = max(
            err["rnea_a"], np.abs(pin.rnea(pm, pd, q, v, a) - (Mm @ a + bias)).max()
        )
    for k, e in err.items():
        check(e < TOL, f"{label} {k:7s} max abs error {e:.2e}")


def gravity_margin(
    pm: pin.Model, limits: np.ndarray, payload_kg: float = 2.0, n: int = 3000
) -> None:
    """Worst static gravity torque (arm + hand + payload at grasp_site) against the arm limits."""
    pd = pm.createData()
    gid = pm.getFrameId("grasp_site")
    rng = np.random.default_rng(1)
    arm = [pm.joints[pm.getJointId(f"wam_j{i}")].idx_v for i in range(1, 8)]
    worst = np.zeros(7)
    qs = [rng.uniform(pm.lowerPositionLimit, pm.upperPositionLimit) for _ in range(n)]
    for q2 in (-1.57, 1.57):  # arm stretched out horizontally
        q = pin.neutral(pm)
        q[arm[1]] = q2
        qs.append(q)
    for q in qs:
        tau = pin.computeGeneralizedGravity(pm, pd, q)
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        Jg = pin.getFrameJacobian(pm, pd, gid, pin.LOCAL_WORLD_ALIGNED)[:3]
        tau = tau + Jg.T @ np.array(
            [0.0, 0.0, payload_kg * 9.81]
        )  # torque to hold the payload's weight
        worst = np.maximum(worst, np.abs(tau[arm]))
    print(
        f"\n== static gravity torque, arm + hand + {payload_kg} kg at grasp_site ({len(qs)} poses)"
    )
    for i in range(7):
        check(
            worst[i] < limits[i], f"wam_j{i + 1}: worst {worst[i]:6.2f} N m < limit {limits[i]:g}"
        )


def camera_view(m: mujoco.MjModel) -> None:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, OBJ.mjOBJ_KEY, "home"))
    mujoco.mj_forward(m, d)
    print(
        "\n== cameras at neck pose zero (home): position, optical axis, "
        "workspace corners in the image"
    )
    corners = np.array([[x, y, 0.75] for x in (0.3, 0.9) for y in (-0.45, 0.45)])
    for cam, (w, h) in (
        ("head_rgb", (640, 480)),
        ("stereo_left", (320, 240)),
        ("stereo_right", (320, 240)),
        ("tof", (176, 144)),
    ):
        c = mujoco.mj_name2id(m, OBJ.mjOBJ_CAMERA, cam)
        R = d.cam_xmat[c].reshape(3, 3)
        p = d.cam_xpos[c]
        f = 0.5 * h / np.tan(np.deg2rad(m.cam_fovy[c]) / 2)
        pc = (corners - p) @ R  # camera frame: looks along -z, +y up
        u = w / 2 + f * pc[:, 0] / -pc[:, 2]
        v = h / 2 - f * pc[:, 1] / -pc[:, 2]
        inside = bool(np.all((u >= 0) & (u < w) & (v >= 0) & (v < h) & (pc[:, 2] < 0)))
        uv = " ".join(f"({a:.0f},{b:.0f})" for a, b in zip(u, v, strict=True))
        check(
            inside if cam == "tof" else True,
            f"{cam:12s} at {np.round(p, 3)} axis {np.round(-R[:, 2], 3)}; table workspace "
            f"x 0.3..0.9, y +-0.45 corners px {uv} in {w}x{h}: "
            + ("all inside" if inside else "NOT all inside"),
        )
    # GL-free depth: cast the tof camera's rays (44 x 36 subsampled) and see what they hit.
    c = mujoco.mj_name2id(m, OBJ.mjOBJ_CAMERA, "tof")
    w, h = 44, 36
    f = 0.5 * h / np.tan(np.deg2rad(m.cam_fovy[c]) / 2)
    uu, vv = np.meshgrid(np.arange(w) + 0.5 - w / 2, np.arange(h) + 0.5 - h / 2)
    rays = np.stack([uu / f, -vv / f, -np.ones_like(uu)], -1).reshape(-1, 3)
    rays = rays @ d.cam_xmat[c].reshape(3, 3).T
    geomid = np.zeros(len(rays), np.int32)
    dist = np.zeros(len(rays))
    mujoco.mj_multiRay(
        m, d, d.cam_xpos[c], rays.ravel(), None, 1, -1, geomid, dist, None, len(rays), 10.0
    )
    head = {
        mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, b)
        for b in ("head", "neck_slide_link", "neck_tilt_link")
    }
    hits = [int(g) for g in geomid if g >= 0]
    hit_head = len([g for g in hits if int(m.geom_bodyid[g]) in head])
    arm = len([g for g in hits if name(m, OBJ.mjOBJ_GEOM, g).startswith(("wam_", "hand_", "ft_"))])
    check(
        hit_head == 0,
        f"tof rays hitting the head/neck itself: {hit_head}; rays on the arm/hand at "
        f"home: {100 * arm / len(rays):.1f} %",
    )
    ee = mujoco.mj_name2id(m, OBJ.mjOBJ_SITE, "ee_site")
    R = d.site_xmat[ee].reshape(3, 3)
    pe = d.site_xpos[ee]
    print(
        f"  home: ee_site at {np.round(pe, 4)} ({pe[2] - 0.75:.3f} m above the table top), "
        f"approach z {np.round(R[:, 2], 6)}, x (toward finger 3) {np.round(R[:, 0], 6)}"
    )
    s = [mujoco.mj_name2id(m, OBJ.mjOBJ_CAMERA, n) for n in ("stereo_left", "stereo_right")]
    base = np.linalg.norm(d.cam_xpos[s[0]] - d.cam_xpos[s[1]])
    check(abs(base - 0.12) < 1e-9, f"stereo baseline {base:.4f} m")


def inertia_diag(m: mujoco.MjModel, d: mujoco.MjData, vadr: np.ndarray) -> np.ndarray:
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return np.diag(M)[vadr].copy()


def hold(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    vadr: np.ndarray,
    qadr: np.ndarray,
    q_ref: np.ndarray,
    mii: np.ndarray,
) -> None:
    """Gravity compensation plus a PD about q_ref on the given robot dofs (test harness only).

    Gains are scaled by the joint-space inertia diagonal mii (natural frequency 30 rad/s, critically
    damped) so the explicit qfrc_applied stays stable at dt 2 ms on the light wrist links too."""
    w = 30.0
    d.qfrc_applied[:] = 0.0
    d.qfrc_applied[vadr] = d.qfrc_bias[vadr] + mii * (
        w * w * (q_ref - d.qpos[qadr]) - 2 * w * d.qvel[vadr]
    )


def ft_and_tactile(m: mujoco.MjModel, pm: pin.Model) -> None:
    print("\n== F/T and tactile")
    d = mujoco.MjData(m)
    qadr, vadr = robot_maps(m, pm)
    key = mujoco.mj_name2id(m, OBJ.mjOBJ_KEY, "home")
    mujoco.mj_resetDataKeyframe(m, d, key)
    mujoco.mj_forward(m, d)
    d.qfrc_applied[vadr] = d.qfrc_bias[vadr]  # gravity compensation: the arm is static (qacc = 0)
    mujoco.mj_forward(m, d)
    adr = lambda s: m.sensor_adr[mujoco.mj_name2id(m, OBJ.mjOBJ_SENSOR, s)]  # noqa: E731
    f, t = (
        d.sensordata[adr("ft_force") : adr("ft_force") + 3],
        d.sensordata[adr("ft_torque") : adr("ft_torque") + 3],
    )
    b = mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, "ft_sensor")
    hand_mass = m.body_subtreemass[b]
    check(
        abs(f[2] + hand_mass * 9.81) < 1e-4 and np.abs(f[:2]).max() < 1e-4,
        f"home, static: ft_force {np.round(f, 4)} N, ft_torque {np.round(t, 5)} N m; "
        f"|f| = weight of ft_sensor + hand ({hand_mass:.3f} kg); palm down (site z = world -z), "
        "so f_z < 0 is the wrist holding the hand up: it reports the wrist's force on the hand",
    )
    hb = mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, "hand_palm")
    print(f"  hand mass below the F/T sensor: {m.body_subtreemass[hb]:.3f} kg")

    # Arm straight up (palm up), ball dropped on the palm, then fingers closed around it.
    ball = mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, "ball")
    bj = m.body_jntadr[ball]
    q_ref = np.zeros(pm.nq)
    mujoco.mj_resetData(m, d)
    d.qpos[qadr] = q_ref
    mujoco.mj_forward(m, d)
    ee = mujoco.mj_name2id(m, OBJ.mjOBJ_SITE, "ee_site")
    # 2.5 mm off the palm centre, which is a 4-cell corner: neighbouring cells overlap by 0.1 mm so
    # a contact on a border is never lost, but there it counts in two cells.
    d.qpos[m.jnt_qposadr[bj] : m.jnt_qposadr[bj] + 3] = d.site_xpos[ee] + [0.0025, 0.0025, 0.0355]
    ball_mass = m.body_mass[ball]
    pads = {p: [adr(f"tactile_{p}_{k:02d}") for k in range(24)] for p in ("palm", "f1", "f2", "f3")}
    hand_dofs = [i for i, j in enumerate(pm.names[1:]) if j.startswith("hand_")]
    arm_neck = np.array([i for i in range(pm.nv) if i not in hand_dofs])
    mii = inertia_diag(m, d, vadr[arm_neck])
    for _ in range(500):
        hold(m, d, vadr[arm_neck], qadr[arm_neck], q_ref[arm_neck], mii)
        mujoco.mj_step(m, d)
    sums = {p: d.sensordata[a].sum() for p, a in pads.items()}
    check(
        abs(sums["palm"] - ball_mass * 9.81) < 0.02 * ball_mass * 9.81,
        f"ball resting on the palm: palm pad sum {sums['palm']:.4f} N "
        f"(ball weight {ball_mass * 9.81:.4f} N), "
        f"cells > 0: {int((d.sensordata[pads['palm']] > 1e-6).sum())}",
    )
    # Then hold the ball kinematically at grasp_site and close the fingers on it.
    gs = mujoco.mj_name2id(m, OBJ.mjOBJ_SITE, "grasp_site")
    ba, bv = m.jnt_qposadr[bj], m.jnt_dofadr[bj]
    for a in range(m.nu):
        n = name(m, OBJ.mjOBJ_ACTUATOR, a)
        if n.endswith("_prox"):
            d.ctrl[a] = 0.3 if n != "act_hand_f3_prox" else 0.6
        elif n.endswith("_dist"):
            d.ctrl[a] = 0.1 if n != "act_hand_f3_dist" else 0.2
    for _ in range(750):
        hold(m, d, vadr[arm_neck], qadr[arm_neck], q_ref[arm_neck], mii)
        d.qpos[ba : ba + 7] = np.r_[d.site_xpos[gs], 1.0, 0.0, 0.0, 0.0]
        d.qvel[bv : bv + 6] = 0.0
        mujoco.mj_step(m, d)
    sums = {p: d.sensordata[a].sum() for p, a in pads.items()}
    cells = {p: int((d.sensordata[a] > 1e-6).sum()) for p, a in pads.items()}
    fingers = [
        name(m, OBJ.mjOBJ_JOINT, j) + f" {d.qpos[m.jnt_qposadr[j]]:.2f}"
        for j in range(m.njnt)
        if name(m, OBJ.mjOBJ_JOINT, j).endswith(("_prox", "_dist"))
    ]
    check(
        all(sums[p] > 0 for p in ("f1", "f2", "f3")),
        "fingers closed on a ball held at grasp_site: pad sums [N] "
        + ", ".join(f"{p} {sums[p]:.3f} ({cells[p]} cells)" for p in sums)
        + "; joints "
        + ", ".join(fingers),
    )


def stability(m: mujoco.MjModel, pm: pin.Model) -> None:
    print("\n== bench objects at rest, robot held at 'home' (1 s settle, then 5 s measured)")
    d = mujoco.MjData(m)
    qadr, vadr = robot_maps(m, pm)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, OBJ.mjOBJ_KEY, "home"))
    q_ref = d.qpos[qadr].copy()
    mujoco.mj_forward(m, d)
    mii = inertia_diag(m, d, vadr)
    # Nothing may interpenetrate at the start.
    bad = []
    for i in range(d.ncon):
        c = d.contact[i]
        if c.dist < -1e-6:
            g0, g1 = (name(m, OBJ.mjOBJ_GEOM, g) for g in c.geom)
            bad.append(f"{g0}/{g1} {c.dist:.4f}")
    check(
        not bad,
        f"no interpenetration at start ({d.ncon} contacts within margin)"
        + (": " + "; ".join(bad) if bad else ""),
    )
    bodies = {o: mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, o) for o in OBJECTS}
    z0 = {o: d.xpos[b][2] for o, b in bodies.items()}
    robot_bodies = set(range(1, mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, "table")))
    for _ in range(500):
        hold(m, d, vadr, qadr, q_ref, mii)
        mujoco.mj_step(m, d)
    p1 = {o: d.xpos[b].copy() for o, b in bodies.items()}
    R1 = {o: d.xmat[b].reshape(3, 3).copy() for o, b in bodies.items()}
    n_steps = 2500
    ncon = 0
    t0 = time.perf_counter()
    for _ in range(n_steps):
        hold(m, d, vadr, qadr, q_ref, mii)
        mujoco.mj_step(m, d)
        ncon += d.ncon
    dt = time.perf_counter() - t0
    robot_contacts = [
        i
        for i in range(d.ncon)
        if m.geom_bodyid[d.contact[i].geom[0]] in robot_bodies
        or m.geom_bodyid[d.contact[i].geom[1]] in robot_bodies
    ]
    for o, b in bodies.items():
        drift = np.linalg.norm(d.xpos[b] - p1[o])
        R = d.xmat[b].reshape(3, 3)
        tilt = np.degrees(np.arccos(np.clip((np.trace(R1[o].T @ R) - 1) / 2, -1, 1)))
        settle = d.xpos[b][2] - z0[o]
        check(
            drift < 1e-3 and tilt < 0.5,
            f"{o:13s} drift {drift * 1e3:7.4f} mm, rotation {tilt:6.3f} deg, "
            f"settled dz {settle * 1e3:+.3f} mm",
        )
    check(
        not robot_contacts, f"robot touches nothing at home ({len(robot_contacts)} robot contacts)"
    )
    print(
        f"  scene mj_step with gravity-comp harness: {n_steps / dt:,.0f} steps/s "
        f"({n_steps * m.opt.timestep / dt:.0f}x real time), mean {ncon / n_steps:.1f} contacts"
    )


def ball_roll(m: mujoco.MjModel) -> None:
    """A ball rolled at 0.2 m/s must stop on the table (rolling friction, condim 6)."""
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, OBJ.mjOBJ_KEY, "home"))
    robot = robot_dofs(m)
    b = mujoco.mj_name2id(m, OBJ.mjOBJ_BODY, "ball")
    dv = m.jnt_dofadr[m.body_jntadr[b]]
    r = m.geom_size[m.body_geomadr[b], 0]
    for _ in range(300):
        d.qfrc_applied[robot] = d.qfrc_bias[robot]
        mujoco.mj_step(m, d)
    p0 = d.xpos[b].copy()
    d.qvel[dv] = -0.2  # toward the robot (free joint: linear world frame, angular body frame)
    d.qvel[dv + 4] = -0.2 / r
    for _ in range(2500):
        d.qfrc_applied[robot] = d.qfrc_bias[robot]
        mujoco.mj_step(m, d)
    dist = np.linalg.norm((d.xpos[b] - p0)[:2])
    speed = np.linalg.norm(d.qvel[dv : dv + 3])
    check(
        speed < 1e-3 and abs(d.xpos[b][2] - p0[2]) < 1e-4,
        f"ball rolled at 0.2 m/s: stopped after {dist:.3f} m (speed {speed:.1e} m/s after 5 s)",
    )


def robot_dofs(m: mujoco.MjModel) -> np.ndarray:
    return np.array(
        [m.jnt_dofadr[j] for j in range(m.njnt) if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_FREE]
    )


def step_rate(m: mujoco.MjModel, label: str, n: int = 4000) -> None:
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, OBJ.mjOBJ_KEY, "home"))
    mujoco.mj_forward(m, d)
    robot = robot_dofs(m)
    for _ in range(500):  # let the objects land
        d.qfrc_applied[robot] = d.qfrc_bias[robot]
        mujoco.mj_step(m, d)
    t0 = time.perf_counter()
    for _ in range(n):
        d.qfrc_applied[robot] = d.qfrc_bias[robot]
        mujoco.mj_step(m, d)
    dt = time.perf_counter() - t0
    print(
        f"  {label}: {n / dt:,.0f} steps/s (bare mj_step + gravity compensation, {d.ncon} contacts)"
    )


def main() -> int:
    robot = mujoco.MjModel.from_xml_path(str(ROBOT_XML))
    scene = mujoco.MjModel.from_xml_path(str(SCENE_XML))
    pm = pin.buildModelFromMJCF(str(ROBOT_XML))
    describe(robot, f"robot {ROBOT_XML.name}")
    describe_robot_io(robot)
    describe(scene, f"scene {SCENE_XML.name}")
    print(f"\n== pinocchio: nq={pm.nq} nv={pm.nv} joints {list(pm.names)[1:]}")
    for f in ("ee_site", "grasp_site", "ft_site"):
        check(pm.existFrame(f), f"pinocchio has frame {f!r} (sites are parsed as OP_FRAMEs)")
    check(
        bool(np.allclose(pm.armature, robot.dof_armature[robot_maps(robot, pm)[1]])),
        f"armature identical in both parsers: {pm.armature.tolist()}",
    )
    sq, sv = robot_maps(scene, pm)
    rq, rv = robot_maps(robot, pm)
    check(
        bool(np.array_equal(sq, rq) and np.array_equal(sv, rv)),
        "scene: robot joints first, same qpos/dof addresses as the robot model",
    )
    compare(robot, pm, "robot")
    compare(scene, pm, "scene")
    limits = np.array(
        [
            robot.actuator_ctrlrange[
                mujoco.mj_name2id(robot, OBJ.mjOBJ_ACTUATOR, f"act_wam_j{i}"), 1
            ]
            for i in range(1, 8)
        ]
    )
    gravity_margin(pm, limits)
    camera_view(robot)
    ft_and_tactile(scene, pm)
    stability(scene, pm)
    ball_roll(scene)
    print("\n== mj_step rates")
    step_rate(robot, "robot alone")
    step_rate(scene, "bench scene (home, objects resting)")
    if failures:
        print(f"\n{len(failures)} CHECK(S) FAILED: " + "; ".join(failures))
    else:
        print("\nALL CHECKS PASSED")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
