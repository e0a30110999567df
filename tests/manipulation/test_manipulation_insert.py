"""`CompliantInsert` and `FaceTouch` on a test-only rig: a block with a 1 mm-clearance hole.

The rig (written here, no scene of the product): a fixed block whose face looks at the robot,
an 8 mm square hole 30 mm deep along world +x; a 6 mm square peg fixed to the palm (the grasp
is not under test here), its tip 0.175 m out along the tool z. The tip starts 2 cm before the
face with a 2-4 mm lateral error: with the spiral search it goes in to depth; without it, it
stalls on the face (so the test can fail).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from robot import ARMS, SceneSpec, World, make_transform
from robot.manipulation import CompliantInsert, FaceTouch, HandCommand, natural_ik
from robot.planning import ResolvedRate, arm_chain

HOLE_X_M = 0.70  # the block's face
HOLE_YZ_M = (-0.30, 0.95)
HOLE_HALF_M = 0.004  # 8 mm square hole
PEG_HALF_M = 0.003  # 6 mm square peg: 1 mm clearance per side
DEPTH_M = 0.030
PEG_TIP_TOOL_M = np.array([0.0, 0.0, 0.175])
PEG_CENTRE_TOOL_M = 0.09  # the peg's box centre along tool z (from 0.005 to 0.175)
# Palm toward +x, finger 3 down.
R_TOOL = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
AXIS = np.array([1.0, 0.0, 0.0])
OPEN = HandCommand(np.zeros(3), 0.0, 1.0)


def _block_xml() -> str:
    """The block: four walls round the hole and a back plate, its face at HOLE_X_M."""
    y, z = HOLE_YZ_M
    h, w = HOLE_HALF_M, 0.03  # w: the wall's width around the hole
    d = DEPTH_M + 0.005
    walls = [
        (0.0, h + w / 2, w / 2 + h, w / 2),  # (dy, dz, half y, half z)
        (0.0, -(h + w / 2), w / 2 + h, w / 2),
        (h + w / 2, 0.0, w / 2, h),
        (-(h + w / 2), 0.0, w / 2, h),
    ]
    geoms = "\n".join(
        f'<geom type="box" pos="{d / 2} {dy} {dz}" size="{d / 2} {sy} {sz}"/>'
        for dy, dz, sy, sz in walls
    )
    return f"""
<mujoco model="insert_rig">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="0.5 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001" rgba="0.6 0.5 0.3 1"/>
  </default>
  <worldbody>
    <body name="block" pos="{HOLE_X_M} {y} {z}">
      {geoms}
      <geom type="box" pos="{d + 0.005} 0 0" size="0.005 {h + w} {h + w}"/>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def rig(tmp_path_factory: pytest.TempPathFactory) -> SceneSpec:
    """The ARM-S robot with the peg as a geom of its palm (rigidly held: a weld to a free peg
    twisted 3 deg under the face friction, its stiffness being set by the peg's small inertia)
    and the block scene."""
    d = tmp_path_factory.mktemp("insert_rig")
    xml = ARMS.mjcf.read_text()
    palm = '<body name="hand_palm" childclass="hand" pos="0 0 0.035">'
    assert palm in xml
    z = 0.08 + PEG_CENTRE_TOOL_M  # the palm face is 0.08 above the hand_palm frame
    size = f"{PEG_HALF_M} {PEG_HALF_M} 0.085"
    peg = f'<geom name="test_peg" type="box" pos="0 0 {z}" size="{size}" mass="0.05"/>'
    (d / "arms_peg.xml").write_text(xml.replace(palm, palm + peg))
    (d / "rig.xml").write_text(_block_xml())
    robot = replace(ARMS, mjcf=d / "arms_peg.xml")
    return SceneSpec("insert_rig", d / "rig.xml", robot, randomize_layout=False)


def _entry() -> np.ndarray:
    return np.array([HOLE_X_M, *HOLE_YZ_M])


def _believed(lateral_m: tuple[float, float]) -> np.ndarray:
    """Where the robot believes the hole is: off the true one by `lateral_m` (world y, z)."""
    return _entry() + np.array([0.0, *lateral_m])


def _start(world: World, lateral_m: tuple[float, float], standoff_m: float = 0.02) -> None:
    """Move the arm so the tip is `standoff_m` before the believed hole's entry."""
    tip = _believed(lateral_m) + np.array([-standoff_m, 0.0, 0.0])
    T = make_transform(R_TOOL, tip - R_TOOL @ PEG_TIP_TOOL_M)
    q = natural_ik(world, T)
    assert q is not None
    traj = world.move_joints(q)
    world.run_for(traj.duration_s + 0.5)


def _run(world: World, prim: CompliantInsert | FaceTouch, max_s: float = 30.0) -> None:
    for _ in range(round(max_s / 0.02)):
        s = world.state()
        cmd = prim.step(s)
        if prim.done or prim.failed:
            world.hold()
            break
        assert cmd.qd_arm is not None
        world.set_arm_velocity(cmd.qd_arm, s.q_arm_rad, cmd.stiffness_scale)
        world.run_for(0.02)
    world.run_for(0.1)


def _tip_world(world: World) -> np.ndarray:
    T = world.true_ee_pose()
    return T[:3, :3] @ PEG_TIP_TOOL_M + T[:3, 3]


def _insert(world: World, lateral_m: tuple[float, float], **kw: object) -> CompliantInsert:
    return CompliantInsert(
        ResolvedRate(arm_chain(world)),
        OPEN,
        axis_world=AXIS,
        entry_world=_believed(lateral_m),
        tip_tool_m=PEG_TIP_TOOL_M,
        depth_m=0.02,
        **kw,  # type: ignore[arg-type]
    )


@pytest.mark.parametrize("lateral_m", [(0.003, 0.0), (-0.002, 0.003)])
def test_spiral_search_finds_the_hole_and_inserts_to_depth(
    rig: SceneSpec, lateral_m: tuple[float, float]
) -> None:
    world = World(rig, use_gl=False)
    _start(world, lateral_m)
    prim = _insert(world, lateral_m)
    _run(world, prim)
    assert prim.done, (prim.failed, prim.detail, prim.status())
    tip = _tip_world(world)
    assert tip[0] - HOLE_X_M > 0.018  # 2 cm in (truth)
    assert np.all(np.abs(tip[1:] - np.array(HOLE_YZ_M)) < HOLE_HALF_M)
    assert prim.search_offset_m > 0.001  # it did have to search
    assert prim.peak_axial_N < 40.0


def test_without_search_the_peg_stalls_on_the_face(rig: SceneSpec) -> None:
    world = World(rig, use_gl=False)
    _start(world, (0.003, 0.0))
    prim = _insert(world, (0.003, 0.0), search=False)
    _run(world, prim)
    assert not prim.done and prim.failed == "not_inserted", (prim.failed, prim.detail)
    assert _tip_world(world)[0] - HOLE_X_M < 0.002  # still on the face


def test_two_touches_fix_the_face_depth(rig: SceneSpec) -> None:
    world = World(rig, use_gl=False)
    _start(world, (0.0, 0.0))
    touch = FaceTouch(
        ResolvedRate(arm_chain(world)),
        OPEN,
        axis_world=AXIS,
        tip_tool_m=PEG_TIP_TOOL_M,
        offsets_uv_m=[(0.012, 0.0), (-0.012, 0.0)],  # either side of the hole, on the walls
        u_hint=np.array([0.0, 1.0, 0.0]),
    )
    _run(world, touch)
    assert touch.done, (touch.failed, touch.detail)
    assert len(touch.points_world) == 2
    assert abs(touch.face_s_m - HOLE_X_M) < 1e-3
    assert np.degrees(np.arccos(-touch.normal_world @ AXIS)) < 3.0


def test_bad_input_is_refused(rig: SceneSpec) -> None:
    world = World(rig, use_gl=False)
    rr = ResolvedRate(arm_chain(world))
    kw = dict(axis_world=AXIS, entry_world=_entry(), tip_tool_m=PEG_TIP_TOOL_M, depth_m=0.02)
    for bad, match in (
        ({"axis_world": np.zeros(3)}, "axis_world"),
        ({"depth_m": -1.0}, "depth_m"),
        ({"entry_world": np.array([np.nan, 0, 0])}, "entry_world"),
        ({"insert_scale": 0.0}, "insert_scale"),
    ):
        with pytest.raises(ValueError, match=match):
            CompliantInsert(rr, OPEN, **{**kw, **bad})  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="offsets_uv_m"):
        FaceTouch(rr, OPEN, axis_world=AXIS, tip_tool_m=PEG_TIP_TOOL_M, offsets_uv_m=[(0.0,)])  # type: ignore[list-item]
