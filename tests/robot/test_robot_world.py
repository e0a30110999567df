"""World: seeded placement, determinism, bad input leaving the world unchanged, resting objects."""

from __future__ import annotations

import numpy as np
import pytest

from robot import BENCH_OBJECTS, ConfigurationError, UnknownNameError, World


@pytest.fixture(scope="module")
def world() -> World:
    return World("bench", seed=3, realism="realistic", use_gl=False)


def _poses(w: World) -> np.ndarray:
    return np.array([np.concatenate(w.object_pose(o)) for o in w.objects])


def test_bench_scene_has_the_nine_objects_on_the_table(world: World) -> None:
    assert set(world.objects) == set(BENCH_OBJECTS)
    top = world.table_height_m()
    for info in world.objects_info():
        assert info.pos_m[2] > top - 0.01, info.name
        assert np.all(info.size_m > 0.0)


def test_same_seed_same_poses_and_same_state_after_steps() -> None:
    a = World("bench", seed=7, realism="realistic", use_gl=False)
    b = World("bench", seed=7, realism="realistic", use_gl=False)
    assert np.array_equal(_poses(a), _poses(b))
    for w in (a, b):
        w.move_joints(w.home_configuration() + 0.2)
        w.step(200)
    assert np.array_equal(_poses(a), _poses(b))
    assert np.array_equal(a.true_joint_positions(), b.true_joint_positions())
    assert a.state().to_dict() == b.state().to_dict()
    c = World("bench", seed=8, realism="realistic", use_gl=False)
    assert not np.allclose(_poses(a)[:, :2], _poses(c)[:, :2])


def test_objects_subset_and_unknown_names(world: World) -> None:
    world.reset(seed=1, objects=["hammer", "ball"])
    assert world.objects == ("ball", "hammer")
    before = (world.seed, world.objects, _poses(world).copy())
    with pytest.raises(UnknownNameError, match="unknown object 'hamer'; known: ball, "):
        world.reset(objects=["hamer"])
    with pytest.raises(UnknownNameError, match="unknown scene 'kitchen'; known: bench"):
        world.reset(scene="kitchen")
    for bad_seed in (-1, 1.5, True, "3"):
        with pytest.raises(ConfigurationError, match=r"integer in \[0, 2\*\*63\)"):
            world.reset(seed=bad_seed)  # type: ignore[arg-type]
    assert (world.seed, world.objects) == before[:2]
    assert np.array_equal(_poses(world), before[2])
    with pytest.raises(UnknownNameError):
        world.object_pose("shovel")  # not in this episode


def test_every_object_rests_stably_on_the_table() -> None:
    w = World("bench", seed=11, realism="ideal", use_gl=False)
    w.hold()
    w.run_for(1.0)  # settle onto the table
    p0 = {o: w.object_pose(o)[0] for o in w.objects}
    w.run_for(5.0)
    drift = {o: float(np.linalg.norm(w.object_pose(o)[0] - p0[o])) for o in w.objects}
    assert max(drift.values()) < 1e-3, drift


def test_state_snapshot_is_immutable_and_complete(world: World) -> None:
    world.reset(seed=0)
    s = world.state()
    with pytest.raises(ValueError):
        s.q_arm_rad[0] = 1.0
    d = s.to_dict()
    assert len(d["arm"]["q"]) == 7 and len(d["hand"]["q"]) == 8 and len(d["neck"]["q"]) == 4
    assert all(len(v) == 24 for v in d["tactile"].values()) and len(d["tactile"]) == 4
    assert len(d["ft"]["force"]) == 3 and len(d["ee"]["quat_wxyz"]) == 4
