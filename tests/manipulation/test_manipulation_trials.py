"""One short grasp-and-place trial per object (ideal preset, ground-truth pose: fast mode)."""

from __future__ import annotations

import numpy as np
import pytest

from robot import BENCH_OBJECTS, World
from tasks import execute_in_world


@pytest.mark.parametrize("obj", BENCH_OBJECTS)
def test_grasp_and_place_succeeds(obj: str) -> None:
    world = World(scene="bench", seed=1, realism="ideal", objects=[obj])
    out = execute_in_world(
        world, "grasp_and_place", {"object": obj, "localize": "ground_truth"}, max_sim_s=60.0
    )
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    assert out.result["lift_m"] >= 0.05
    assert out.result["carry_m"] > 0.25
    assert np.asarray(out.result and world.contact_force_between(obj, "table")) >= 0.0
    assert out.timings["grasp"]["sim_s"] > 0 and out.timings["motion"]["sim_s"] > 0


@pytest.mark.parametrize("approach", ["planned", "reactive"])
def test_grasp_task_writes_console_keys(approach: str, run_tree) -> None:
    from tasks import CATALOG, TaskContext

    world = World(scene="bench", seed=2, realism="ideal", objects=["radio"], use_gl=False)
    spec = CATALOG.get("grasp")
    ctx = TaskContext(world)
    params = {"object": "radio", "localize": "ground_truth", "approach": approach}
    run_tree(world, spec.build(spec.parse(params), ctx), ctx)
    assert np.asarray(ctx.blackboard["grasp_pose"]).shape == (4, 4)
    if approach == "planned":
        path = np.asarray(ctx.blackboard["planned_path_world"])
        assert path.ndim == 2 and path.shape[1] == 3
    else:  # the envelope the console draws: a column above the radio
        segs = np.asarray(ctx.blackboard["envelope_segments"])
        assert segs.ndim == 3 and segs.shape[1:] == (2, 3) and len(segs) > 12
        p0 = world.object_pose("radio")[0]
        assert np.linalg.norm(segs.mean(axis=(0, 1))[:2] - p0[:2]) < 0.05
        assert segs[..., 2].min() > world.table_height_m() + 0.05
    assert world.object_pose("radio")[0][2] - world.table_height_m() > 0.05


@pytest.mark.parametrize("obj", ["rock", "maglite", "pelican_case"])
def test_grasp_and_place_reactive_succeeds(obj: str) -> None:
    """The reactive approach (envelope + stack of tasks, no planner) end to end."""
    # Ground-truth poses: no camera is needed, so no GL context either.
    world = World(scene="bench", seed=1, realism="ideal", objects=[obj], use_gl=False)
    params = {"object": obj, "localize": "ground_truth", "approach": "reactive"}
    out = execute_in_world(world, "grasp_and_place", params, max_sim_s=60.0)
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    assert out.result["envelope"] == "top" and out.result["lift_m"] >= 0.05
    assert 0.0 < out.result["t_lifted_s"] < out.timings["total"]["sim_s"] + 5.0


def test_natural_ik_keeps_the_shoulder_forward() -> None:
    from robot.manipulation import natural_ik, top_hand_rotation

    world = World(scene="bench", seed=0, realism="ideal", use_gl=False)
    z = world.table_height_m() + 0.25
    for xy in ([0.6, 0.0], [0.55, 0.3], [0.5, -0.35]):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = top_hand_rotation(0.0), [*xy, z]
        q = natural_ik(world, T)
        assert q is not None and q[1] > 0.0, xy  # shoulder forward, not bent back
        T_q = world.robot.frame_pose(np.concatenate([q, np.zeros(world.robot.nv - 7)]))
        assert np.linalg.norm(T_q[:3, 3] - T[:3, 3]) < 1e-3
    T[:3, 3] = [2.0, 0.0, z]
    assert natural_ik(world, T) is None
