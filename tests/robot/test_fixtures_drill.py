"""The drill fixture: trigger bands, the penetration model, the sound source following the drill.

The rig is the drill fragment (drill + lumber) with the robot's contact settings. For drilling
the drill is held bit-down by a soft weld to a mocap body (the rig's stand-in for a hand; the
fragment itself is unchanged): lowering the mocap past the contact pushes the bit down.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

import robot
from robot import World
from robot.audio import AudioScene, speed_band
from robot.fixtures import CUT_THRESHOLD_N, FACE_STIFFNESS_N_M, Drill
from robot.scenes import MANIP

FRAGMENTS = Path(robot.__file__).parent / "assets" / "fixtures"
TRIGGER_SPRING_N_M, TRIGGER_PRELOAD_M = 500.0, 0.003  # drill.xml
# Bit down: the drill's x (the bit) along world -z, its z along world +x.
Q_BIT_DOWN = np.array([np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0])
TIP_IN_DRILL = np.array([0.19, 0.0, 0.192])


def _rig_xml(held: bool) -> str:
    hold = (
        """<worldbody><body name="holder" mocap="true" pos="0 0 2"/></worldbody>
  <equality><weld body1="holder" body2="drill" relpose="0 0 0 1 0 0 0" solref="0.004 1"
                  solimp="0.99 0.999 0.001"/></equality>"""
        if held
        else ""
    )
    return f"""<mujoco>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"
          solver="Newton" iterations="100" ls_iterations="50"/>
  <default><geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
                 solref="0.005 1" solimp="0.95 0.99 0.001"/></default>
  <include file="{Path(FRAGMENTS, "drill.xml")}"/>
  <worldbody><geom name="table_top" type="box" pos="0.6 0 0.73" size="0.4 0.6 0.02"/></worldbody>
  {hold}
</mujoco>"""


class Rig:
    def __init__(self, held: bool = False, audio: AudioScene | None = None) -> None:
        self.m = mujoco.MjModel.from_xml_string(_rig_xml(held))
        self.d = mujoco.MjData(self.m)
        self.drill = Drill()
        self.drill.bind(self.m)
        self.drill.reset()
        if audio is not None:
            self.drill.attach_audio(audio)
        self.trigger_dof = self.m.jnt_dofadr[self.m.joint("drill_trigger_joint").id]
        mujoco.mj_forward(self.m, self.d)
        self.dot = self.d.site("lumber_dot_site").xpos.copy()
        if held:
            self.hold_tip_at(self.dot + np.array([0.0, 0.0, 0.01]))
            a = self.m.jnt_qposadr[self.m.joint("drill_joint").id]
            self.d.qpos[a : a + 3] = self.d.mocap_pos[0]
            self.d.qpos[a + 3 : a + 7] = Q_BIT_DOWN
            mujoco.mj_forward(self.m, self.d)

    def hold_tip_at(self, tip_world: np.ndarray) -> None:
        """Put the holder where the drill's frame is when its bit tip is at `tip_world`."""
        self.d.mocap_pos[0] = tip_world - _rot(Q_BIT_DOWN) @ TIP_IN_DRILL
        self.d.mocap_quat[0] = Q_BIT_DOWN

    def run(self, t_s: float, trigger_N: float = 0.0) -> None:
        """Step with the trigger pulled by `trigger_N` (toward the grip)."""
        for _ in range(round(t_s / self.m.opt.timestep)):
            self.d.qfrc_applied[:] = 0.0
            self.d.qfrc_applied[self.trigger_dof] = -trigger_N
            mujoco.mj_step(self.m, self.d)
            self.drill.step(self.m, self.d)

    @property
    def state(self) -> dict:
        return self.drill.state(self.d)


def _rot(q: np.ndarray) -> np.ndarray:
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, float))
    return R.reshape(3, 3)


def _trigger_force(travel_frac: float) -> float:
    return TRIGGER_SPRING_N_M * (travel_frac * 0.008 + TRIGGER_PRELOAD_M)


@pytest.mark.parametrize(("travel", "band"), [(0.25, "low"), (0.55, "medium"), (1.0, "high")])
def test_trigger_travel_sets_the_speed_band(travel: float, band: str) -> None:
    rig = Rig()
    rig.run(0.5, trigger_N=_trigger_force(travel) + (1.0 if travel == 1.0 else 0.0))
    st = rig.state
    assert st["trigger_travel"] == pytest.approx(travel, abs=0.03)
    assert st["band"] == band
    rig.run(0.5)  # released: the spring returns it, the motor stops
    assert rig.state["trigger_travel"] < 0.02 and rig.state["band"] == "off"


def test_chuck_spins_with_the_trigger() -> None:
    rig = Rig()
    rig.run(0.3)
    a0 = rig.state["chuck_angle_rad"]
    rig.run(0.3)
    assert rig.state["chuck_angle_rad"] == a0  # trigger released: still
    rig.run(0.3, trigger_N=7.0)
    a1 = rig.state["chuck_angle_rad"]
    rig.run(0.2, trigger_N=7.0)
    assert (rig.state["chuck_angle_rad"] - a1) % (2 * np.pi) > 0.1
    hinge = rig.m.jnt_qposadr[rig.m.joint("drill_chuck_joint").id]
    assert rig.d.qpos[hinge] == pytest.approx(rig.state["chuck_angle_rad"])


def _press(rig: Rig, below_m: float, trigger_N: float, t_s: float = 3.0) -> None:
    """Settle on the face, then lower the holder `below_m` past the touch point and hold."""
    rig.hold_tip_at(rig.dot + np.array([0.0, 0.0, 0.004]))
    rig.run(0.5, trigger_N)
    rig.hold_tip_at(rig.dot - np.array([0.0, 0.0, below_m]))
    rig.run(t_s, trigger_N)


def test_bit_does_not_advance_at_low_speed() -> None:
    rig = Rig(held=True)
    _press(rig, 0.01, _trigger_force(0.25))
    st = rig.state
    assert st["band"] == "low"
    assert st["bit_force_N"] > CUT_THRESHOLD_N + 5  # pressed hard: speed is what is missing
    assert st["hole_depth_m"] == 0.0
    assert st["entry_xy_m"] is not None  # it did touch


def test_bit_does_not_advance_without_pressure() -> None:
    rig = Rig(held=True)
    _press(rig, -0.005, 7.0)  # held 5 mm above the face: spinning at high speed in the air
    st = rig.state
    assert st["band"] == "high" and st["bit_force_N"] < 0.1 and st["hole_depth_m"] == 0.0
    _press(rig, 0.0001, 7.0)  # resting on it, far below the cutting force: it only rubs
    st = rig.state
    assert rig.drill.max_force_N > 0.0 and st["bit_force_N"] < CUT_THRESHOLD_N
    assert st["hole_depth_m"] == 0.0


def test_bit_advances_at_high_speed_with_pressure() -> None:
    rig = Rig(held=True)
    _press(rig, 0.04, 7.0, t_s=8.0)
    st = rig.state
    assert st["band"] == "high" and not st["stalled"]
    assert st["hole_depth_m"] > 0.02
    entry = np.asarray(st["entry_xy_m"])
    assert np.linalg.norm(entry - rig.dot[:2]) < 0.003
    tip = rig.d.site("drill_bit_tip").xpos
    # The bit is in the hole it cut, on the face's spring (its deflection carries the push).
    sunk = st["hole_depth_m"] + st["bit_force_N"] / FACE_STIFFNESS_N_M
    assert tip[2] == pytest.approx(rig.dot[2] - sunk, abs=0.002)


def test_sideways_drift_in_the_hole_stalls_the_drill() -> None:
    rig = Rig(held=True)
    _press(rig, 0.02, 7.0, t_s=2.0)
    depth = rig.state["hole_depth_m"]
    assert depth > 0.002
    rig.hold_tip_at(rig.dot + np.array([0.01, 0.0, -0.02]))
    rig.run(1.0, 7.0)
    st = rig.state
    assert st["stalled"] and st["rpm"] == 0.0 and st["band"] == "off"
    rig.run(1.0, 7.0)
    assert rig.state["hole_depth_m"] == pytest.approx(st["hole_depth_m"])


def test_sound_source_follows_the_trigger_and_the_chuck() -> None:
    audio = AudioScene.episode(3)
    rig = Rig(audio=audio)
    src = audio.drill
    assert src is not None and src.rpm == 0.0
    rig.run(0.5, trigger_N=_trigger_force(0.55))
    assert speed_band(src.loaded_rpm) == "medium"
    assert src.rpm == pytest.approx(rig.state["rpm_commanded"], rel=0.02)
    rig.run(0.5, trigger_N=7.0)
    assert src.band == "high"
    chuck = rig.d.body("drill_chuck").xpos
    assert np.linalg.norm(src.position_m - chuck) < 1e-3


def test_world_hands_the_drill_its_audio_source() -> None:
    world = World(MANIP, 0, "ideal", use_gl=False)
    assert world.audio is not None and world.audio.drill is not None
    world.step(5)
    chuck = world.body_pose("drill_chuck")[:3, 3]
    assert np.linalg.norm(world.audio.drill.position_m - chuck) < 0.01
    st = world.fixture_state("drill")
    assert st["band"] == "off" and st["hole_depth_m"] == 0.0
    dot = world.site_pose("lumber_dot_site")[:3, 3]
    assert dot[2] == pytest.approx(0.839, abs=1e-3)


@pytest.mark.parametrize("seed", [0, 3, 7])
def test_layout_sets_the_drill_down_grip_toward_the_arm(seed: int) -> None:
    # The manip scene lays the drill's bit (its x) 50-90 deg counter-clockwise of the line
    # from the shoulder (at the world origin), as a person sets a tool down for the robot.
    facing = next(r for r in MANIP.reach_points if r.object == "drill").facing_rad
    assert facing is not None
    lo, hi = facing
    world = World("manip", seed=seed, realism="ideal", use_gl=False)
    pos, quat = world.object_pose("drill")
    x_axis = robot.quat_wxyz_to_matrix(quat)[:, 0]
    rel = np.angle(np.exp(1j * (np.arctan2(x_axis[1], x_axis[0]) - np.arctan2(pos[1], pos[0]))))
    assert lo - 1e-9 <= rel <= hi + 1e-9


def _xy_bounds_in(
    model: mujoco.MjModel, data: mujoco.MjData, g: int, T_inv: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """A geom's xy bounds in another frame (T_inv: world to that frame), from its box."""
    c, h = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
    R, p = data.geom_xmat[g].reshape(3, 3), data.geom_xpos[g]
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)])
    corners = (c + signs * h) @ R.T + p
    local = corners @ T_inv[:3, :3].T + T_inv[:3, 3]
    return local[:, :2].min(axis=0), local[:, :2].max(axis=0)


@pytest.mark.parametrize("seed", [1, 6, 8, 12])
def test_layout_keeps_the_capture_corridor_clear(seed: int) -> None:
    # The hand comes in behind the grip: no other object and no part of the door lies in
    # the corridor the scene keeps free (clear_obj_m, in the drill's frame). Without it,
    # these seeds put the stapler, the flashlight or the phone in it.
    rp = next(r for r in MANIP.reach_points if r.object == "drill")
    assert rp.clear_obj_m is not None
    x_lo, x_hi, y_lo, y_hi = rp.clear_obj_m
    world = World("manip", seed=seed, realism="ideal", use_gl=False)
    m, d = world.mj_model, world.clone_data()
    T_drill = world.body_pose("drill")
    T_inv = np.linalg.inv(T_drill)
    drill = m.body("drill").id
    others = {m.body(n).id for n in (*MANIP.objects, "door") if n not in ("drill",)}
    for g in range(m.ngeom):
        root = int(m.body_rootid[m.geom_bodyid[g]])
        if root == drill or root not in others or m.geom_contype[g] == 0:
            continue
        lo, hi = _xy_bounds_in(m, d, g, T_inv)
        clear = hi[0] <= x_lo or lo[0] >= x_hi or hi[1] <= y_lo or lo[1] >= y_hi
        assert clear, f"{m.geom(g).name} lies in the drill's capture corridor"


def test_a_clear_box_must_be_ordered() -> None:
    with pytest.raises(robot.ConfigurationError, match="clear_obj_m"):
        robot.ReachPoint("drill", clear_obj_m=(0.1, -0.1, -0.05, 0.05))


def test_a_facing_range_must_be_ordered_within_a_turn() -> None:
    with pytest.raises(robot.ConfigurationError, match="facing_rad"):
        robot.ReachPoint("drill", facing_rad=(1.0, 0.5))
