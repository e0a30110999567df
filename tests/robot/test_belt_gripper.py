"""APPLE's belt gripper (APPLE II-C, Fig. 4) on the APPLE robot at its home pose: underactuated
closing, belts pulling a fingertip-held can into an enveloping grasp, separating two items."""

from __future__ import annotations

from pathlib import Path

import pytest

from robot import APPLE, BeltGripper, SceneSpec, World

RIG = Path(__file__).parent / "assets"
PALM_X_M = 0.76  # the palm at home, world x (the rigs' items stand there)


def _rig(name: str, objects: tuple[str, ...]) -> SceneSpec:
    return SceneSpec(
        name=name,
        mjcf=RIG / f"{name}.xml",
        robot=APPLE,
        surfaces=("rig_pedestal_top",) if name == "belt_rig" else (),
        objects=objects,
        randomize_layout=False,
    )


def _world(name: str, objects: tuple[str, ...], keep: list[str] | None = None) -> World:
    w = World(_rig(name, objects), seed=0, realism="ideal", objects=keep, use_gl=False)
    assert isinstance(w.gripper, BeltGripper)
    return w


def _finger_q(w: World) -> dict[str, float]:
    q = w.state().q_hand_rad
    names = w.robot_spec.gripper.group.joints  # type: ignore[union-attr]
    return {j: float(q[names.index(j)]) for j in BeltGripper.FINGER_JOINTS}


def test_the_gripper_opens_to_its_stops_and_reads_its_current() -> None:
    w = _world("belt_block", ())
    g = w.gripper
    assert isinstance(g, BeltGripper)
    g.close(0.5)
    w.run_for(0.3)
    assert g.state().closure > 0.05 and g.motor_current() > 0.45
    g.open()
    w.run_for(0.8)
    assert g.state().closure < 0.02 and g.opening_rad() < -0.6  # both fingers at -0.35 rad
    assert g.motor_current() < 0.0


@pytest.fixture(scope="module")
def blocked() -> dict[str, float]:
    """Close on a low current with a plate between the proximal phalanges."""
    w = _world("belt_block", ())
    assert w.gripper is not None
    w.gripper.close(0.3)
    w.run_for(1.5)
    return _finger_q(w)


def test_a_blocked_proximal_phalanx_lets_the_distal_one_close(blocked: dict[str, float]) -> None:
    for f in ("f1", "f2"):
        prox, dist = blocked[f"belt_{f}_prox"], blocked[f"belt_{f}_dist"]
        assert prox < 0.35, (f, prox)  # stopped by the plate
        assert dist > 0.8, (f, dist)  # the distal phalanx wrapped on


def test_belts_pull_a_fingertip_can_in_to_an_enveloping_grasp() -> None:
    w = _world("belt_rig", ("can_a", "can_upper", "can_lower"), keep=["can_a"])
    g = w.gripper
    assert isinstance(g, BeltGripper)
    z0 = float(w.object_pose("can_a")[0][2])
    g.close(0.15)  # a low current: the fingertips pinch the can
    w.run_for(1.0)
    pinched = float(w.object_pose("can_a")[0][2])
    assert abs(pinched - z0) < 0.005  # still at the fingertips
    g.pull_in(20.0)
    w.run_for(1.5)
    g.stop_belts()
    g.close(1.0)
    w.run_for(0.5)
    z1 = float(w.object_pose("can_a")[0][2])
    q = _finger_q(w)
    assert z1 - z0 > 0.03, (z0, z1)  # pulled up toward the palm
    assert q["belt_f1_dist"] > 0.6 and q["belt_f2_dist"] > 0.6, q  # the distal phalanges wrap it
    # The motor current reads the high close; the can hangs in the hand off the pedestal.
    assert g.motor_current() > 0.9
    assert w.contact_force_between("can_a", "rig_pedestal") == 0.0


def test_opposite_belts_separate_two_items() -> None:
    w = _world("belt_rig", ("can_a", "can_upper", "can_lower"), keep=["can_upper", "can_lower"])
    g = w.gripper
    assert isinstance(g, BeltGripper)
    g.close(0.3)
    w.run_for(1.0)
    between = _between_fingers(w)
    assert between == {"can_upper", "can_lower"}
    g.separate(25.0)
    w.run_for(2.5)
    assert len(_between_fingers(w)) == 1, {n: w.object_pose(n)[0] for n in w.objects}


def _between_fingers(w: World) -> set[str]:
    """Items whose centre lies between the two fingers' planes and along the fingers."""
    out = set()
    for name in w.objects:
        p = w.object_pose(name)[0]
        if abs(p[1]) < 0.05 and 0.985 < p[2] < 1.125 and abs(p[0] - PALM_X_M) < 0.08:
            out.add(name)
    return out
