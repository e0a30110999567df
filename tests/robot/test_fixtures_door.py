"""The door's latch, closer, lock cylinder and deadbolt, driven directly on a small rig (no robot).

The rig is the door and key MJCF fragments with the robot's contact settings. Forces go where a
hand would put them: a torque on the lever's and the door's own joints (qfrc_applied), and the
key held by a wrench on its body (xfrc_applied: its weight carried, pushed into the slot,
twisted about the slot's axis).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

import robot
from robot.fixtures import (
    DOOR_HANDLE_GRIP_DOOR_M,
    DOOR_HINGE_DOOR_M,
    DOOR_LEVER_PIVOT_DOOR_M,
    KEY_FULL_DEPTH_M,
    KEY_TIP_KEY_M,
    LATCH_RELEASE_DEG,
    LOCK_SLOT_DOOR_M,
    Door,
)

FRAGMENTS = Path(robot.__file__).parent / "assets" / "fixtures"
PULL_NM = 8.0  # a firm pull on the handle: ~17 N at its 0.46 m radius, well over the closer


def _rig_xml() -> str:
    return f"""<mujoco>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"
          solver="Newton" iterations="100" ls_iterations="50"/>
  <default>
    <geom contype="2" conaffinity="3" condim="3" friction="1 0.02 0.0001"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <default class="env"><geom contype="2" conaffinity="3"/></default>
    <default class="env_visual"><geom contype="0" conaffinity="0" group="1"/></default>
    <default class="fixture_part"><geom contype="4" conaffinity="1"/></default>
  </default>
  <include file="{Path(FRAGMENTS, "door.xml")}"/>
  <include file="{Path(FRAGMENTS, "key.xml")}"/>
  <worldbody><geom name="table_top" type="box" pos="0.6 0 0.73" size="0.4 0.6 0.02"/></worldbody>
</mujoco>"""


class Rig:
    def __init__(self, locked: bool = False) -> None:
        self.m = mujoco.MjModel.from_xml_string(_rig_xml())
        self.d = mujoco.MjData(self.m)
        self.door = Door(locked=locked)
        self.door.bind(self.m)
        self.door.reset()
        dof = {
            j: int(self.m.jnt_dofadr[self.m.joint(j).id])
            for j in ("door_hinge", "door_lever_hinge")
        }
        self.door_dof, self.lever_dof = dof["door_hinge"], dof["door_lever_hinge"]
        self.key = self.m.body("door_key").id
        self.key_qadr = int(self.m.jnt_qposadr[self.m.joint("door_key_joint").id])
        self.key_dof = int(self.m.jnt_dofadr[self.m.joint("door_key_joint").id])
        self.key_wrench: np.ndarray | None = None

    @property
    def state(self) -> dict:
        return self.door.state(self.d)

    def run(self, t_s: float, lever_Nm: float = 0.0, door_Nm: float = 0.0) -> None:
        """Step with a torque turning the lever down and one pulling the door open [N m]."""
        for _ in range(round(t_s / self.m.opt.timestep)):
            self.d.qfrc_applied[:] = 0.0
            self.d.qfrc_applied[self.lever_dof] = lever_Nm
            self.d.qfrc_applied[self.door_dof] = door_Nm
            self.d.xfrc_applied[:] = 0.0
            if self.key_wrench is not None:
                self.d.xfrc_applied[self.key] = self.key_wrench
            mujoco.mj_step(self.m, self.d)
            self.door.step(self.m, self.d)

    def insert_key(self, depth_m: float, push_N: float = 2.0, twist_Nm: float = 0.0) -> None:
        """Put the key in the slot `depth_m` deep, upright (the locked slot's way), and hold it
        there: its weight carried, pushed in with `push_N` and twisted about the slot's axis
        (+y, the unlocking way) with `twist_Nm`, at its centre of mass."""
        mujoco.mj_forward(self.m, self.d)
        mouth = self.d.site_xpos[self.m.site("door_lock_slot").id].copy()
        # key x into the door (-y world), key y along the upright slot's width (+z)
        R = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]])
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, R.flatten())
        origin = mouth + np.array([0.0, KEY_TIP_KEY_M[0] - depth_m, 0.0])
        a = self.key_qadr
        self.d.qpos[a : a + 3], self.d.qpos[a + 3 : a + 7] = origin, quat
        self.d.qvel[self.key_dof : self.key_dof + 6] = 0.0
        weight = float(self.m.body_subtreemass[self.key]) * 9.81
        self.set_key_wrench(push_N, twist_Nm, weight)

    def set_key_wrench(self, push_N: float, twist_Nm: float, weight_N: float | None = None) -> None:
        if weight_N is None:
            weight_N = float(self.m.body_subtreemass[self.key]) * 9.81
        self.key_wrench = np.array([0.0, -push_N, weight_N, 0.0, twist_Nm, 0.0])


@pytest.fixture
def rig() -> Rig:
    r = Rig()
    r.run(0.3)
    return r


def test_closed_door_rests_latched_and_unlocked(rig: Rig) -> None:
    s = rig.state
    assert s["door_held"] and not s["latch_released"]
    assert abs(s["door_angle_deg"]) < 0.1 and abs(s["lever_deg"]) < 0.5
    assert (
        s["deadbolt_withdrawn"]
        and not s["locked"]
        and s["cylinder_deg"] == pytest.approx(70, abs=1)
    )


def test_latch_holds_below_the_lever_threshold_and_releases_past_it(rig: Rig) -> None:
    # The lever's spring: 1.11 N m at 35 deg (less the bar's 0.13 N m weight). 0.7 N m turns
    # it ~20 deg: the latch still holds.
    rig.run(1.0, lever_Nm=0.7, door_Nm=PULL_NM)
    s = rig.state
    assert 10.0 < s["lever_deg"] < LATCH_RELEASE_DEG
    assert s["door_angle_deg"] <= 0.6 and s["door_held"] and not s["latch_released"]
    # 1.4 N m turns it past 35 deg (to its 60 deg stop): the latch draws in, the pull opens it.
    rig.run(1.0, lever_Nm=1.4, door_Nm=PULL_NM)
    s = rig.state
    assert s["lever_deg"] > LATCH_RELEASE_DEG and s["latch_released"]
    assert s["door_angle_deg"] > 30.0 and s["latch_releases"] == 1


def test_door_closer_shuts_the_released_door_and_it_latches_again(rig: Rig) -> None:
    rig.run(1.0, lever_Nm=1.4, door_Nm=PULL_NM)
    assert rig.state["door_angle_deg"] > 30.0
    rig.run(4.0)  # let go of both
    s = rig.state
    assert s["door_angle_deg"] < 0.6 and s["max_door_angle_deg"] > 30.0
    assert s["door_held"] and not s["latch_released"]
    rig.run(1.0, door_Nm=PULL_NM)  # latched again: a pull alone does not open it
    assert rig.state["door_angle_deg"] <= 0.6


def test_deadbolt_holds_the_door_shut_with_the_lever_turned() -> None:
    r = Rig(locked=True)
    r.run(0.3)
    s = r.state
    assert s["locked"] and not s["deadbolt_withdrawn"] and abs(s["cylinder_deg"]) < 1.0
    r.run(1.0, lever_Nm=1.4, door_Nm=PULL_NM)
    s = r.state
    assert s["lever_deg"] > LATCH_RELEASE_DEG and s["door_angle_deg"] <= 0.6 and s["door_held"]


def test_cylinder_refuses_to_turn_without_the_key() -> None:
    r = Rig(locked=True)
    r.run(0.3)
    cyl = int(r.m.jnt_dofadr[r.m.joint("door_cylinder_hinge").id])
    for _ in range(500):  # a 0.5 N m torque on the plug itself (a screwdriver in the slot)
        r.d.qfrc_applied[:] = 0.0
        r.d.qfrc_applied[cyl] = 0.5
        mujoco.mj_step(r.m, r.d)
        r.door.step(r.m, r.d)
    assert abs(r.state["cylinder_deg"]) < 1.0 and r.state["locked"]


def test_cylinder_refuses_a_half_inserted_key() -> None:
    r = Rig(locked=True)
    r.run(0.3)
    r.insert_key(KEY_FULL_DEPTH_M / 2, push_N=0.0, twist_Nm=0.1)
    r.run(1.0)
    s = r.state
    assert 10.0 < s["key_depth_mm"] < 25.0 and not s["key_inserted"]
    assert abs(s["cylinder_deg"]) < 1.0 and s["locked"]


def test_fully_inserted_key_turns_the_cylinder_and_withdraws_the_deadbolt() -> None:
    r = Rig(locked=True)
    r.run(0.3)
    r.insert_key(KEY_FULL_DEPTH_M - 0.004, push_N=2.0)
    r.run(0.5)  # pushed home: the shoulder on the plug's face
    s = r.state
    assert s["key_inserted"] and s["key_depth_mm"] == pytest.approx(KEY_FULL_DEPTH_M * 1e3, abs=1.0)
    assert s["locked"]
    r.set_key_wrench(2.0, 0.1)
    r.run(1.5)
    s = r.state
    assert s["cylinder_deg"] > 65.0 and s["deadbolt_withdrawn"] and not s["locked"]
    bolt = r.d.qpos[r.m.jnt_qposadr[r.m.joint("door_deadbolt_slide").id]]
    assert bolt < 0.002  # the bolt followed the cylinder in
    r.key_wrench = None
    r.run(1.0, lever_Nm=1.4, door_Nm=PULL_NM)  # unlocked: the door opens
    assert r.state["door_angle_deg"] > 30.0


def test_geometry_constants_match_the_model() -> None:
    """What the robot is told (robot.fixtures' constants) is where the model has it."""
    m = mujoco.MjModel.from_xml_string(_rig_xml())
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    T_door = np.eye(4)
    T_door[:3, :3], T_door[:3, 3] = (
        d.xmat[m.body("door").id].reshape(3, 3),
        d.xpos[m.body("door").id],
    )

    def in_door(p_world: np.ndarray) -> np.ndarray:
        return T_door[:3, :3].T @ (p_world - T_door[:3, 3])

    np.testing.assert_allclose(
        in_door(d.site_xpos[m.site("door_lock_slot").id]), LOCK_SLOT_DOOR_M, atol=1e-9
    )
    np.testing.assert_allclose(
        in_door(d.site_xpos[m.site("door_handle_grip").id]), DOOR_HANDLE_GRIP_DOOR_M, atol=1e-9
    )
    np.testing.assert_allclose(
        in_door(d.xpos[m.body("door_leaf").id]), DOOR_HINGE_DOOR_M, atol=1e-9
    )
    np.testing.assert_allclose(
        in_door(d.xpos[m.body("door_lever").id]), DOOR_LEVER_PIVOT_DOOR_M, atol=1e-9
    )
    key = m.body("door_key").id
    R_key = d.xmat[key].reshape(3, 3)
    tip = R_key.T @ (d.site_xpos[m.site("door_key_tip").id] - d.xpos[key])
    np.testing.assert_allclose(tip, KEY_TIP_KEY_M, atol=1e-9)


def test_handle_and_lock_are_within_the_arms_reach() -> None:
    """In the manip scene the WAM reaches the lever with the palm toward the leaf (finger axis
    vertical, 8.5 and 18.5 cm out from the bar), and the lock with a key held beside it (palm
    toward +x, the blade along the slot, the bow's centre 10 cm out of the palm), on its
    natural shoulder-forward branch."""
    from robot import World, make_transform
    from robot.manipulation import natural_ik

    w = World("manip", seed=0, realism="ideal", use_gl=False)
    T_door = w.body_pose("door")
    R_d, p_d = T_door[:3, :3], T_door[:3, 3]
    grip = R_d @ np.array(DOOR_HANDLE_GRIP_DOOR_M) + p_d
    z, x = -R_d[:, 1], R_d[:, 2]
    R_lever = np.column_stack([x, np.cross(z, x), z])
    for out_m in (0.085, 0.185):
        q = natural_ik(w, make_transform(R_lever, grip - out_m * z))
        assert q is not None and q[1] > 0.0, out_m
    mouth = R_d @ np.array(LOCK_SLOT_DOOR_M) + p_d
    bow = mouth + (KEY_TIP_KEY_M[0] - KEY_FULL_DEPTH_M) * R_d[:, 1]  # the key fully in
    z, y = R_d[:, 0], -R_d[:, 1]
    R_key = np.column_stack([np.cross(y, z), y, z])
    q = natural_ik(w, make_transform(R_key, bow - 0.10 * z))
    assert q is not None and q[1] > 0.0
