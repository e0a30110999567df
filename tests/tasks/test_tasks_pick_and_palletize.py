"""`pick_and_palletize` (APPLE Fig. 7): one ideal run with two items, end to end, judged on
ground truth; bounded params; the task refuses a scene without the hall's pallets; a physics
blow-up (MuJoCo's NaN auto-reset) is an error, never a task outcome such as `dropped`; every
slot stands on one deck board, and the fork camera measures where the pallet sits on the forks."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from robot import BENCH, PhysicsError, World
from robot.navigation import insertion_pose, pallet_sdf
from robot.scenes import PRODUCTS, warehouse_scene
from tasks import CATALOG, TaskContext, TaskError, TaskOutcome, execute_in_world
from tasks.skills import MAX_ITEMS, pallet_on_forks, pallet_slots

SEED = 0  # the hall's pallets drawn from it; no walkers in the default warehouse


@pytest.fixture(scope="module")
def run() -> tuple[World, TaskOutcome]:
    world = World("warehouse", seed=SEED, realism="ideal", use_gl=False)
    return world, execute_in_world(world, "pick_and_palletize", {"items": 2}, max_sim_s=400.0)


def test_two_items_end_up_on_the_pallet_delivered_to_the_target(
    run: tuple[World, TaskOutcome],
) -> None:
    world, out = run
    assert out.error is None, out.error
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    r = out.result
    assert r["items_placed"] == 2 and r["items_fallen"] == []
    assert r["pallet_in_target"]
    # Placement bounded loosely here: this run puts the second can 31 mm from its slot's
    # centre (put down short of it, a placement error the note reports). What a can riding the
    # AGV needs is checked below: it stands on deck boards all round its base rim.
    assert len(r["slot_offsets_mm"]) == 2 and max(r["slot_offsets_mm"]) < 45.0
    # The flow's phases were timed: driving, docking, sensing, one pick per item, delivery.
    for k in ("t_drive_s", "t_dock_s", "t_sense_s", "t_deliver_s"):
        assert r[k] > 0.0, k
    assert len(r["t_pick_s"]) == 2 and min(r["t_pick_s"]) > 0.0
    assert out.timings["grasp"]["sim_s"] > 0.0 and out.timings["motion"]["sim_s"] > 0.0
    # Ground truth again, independently of the judge: both cans stand on the deck.
    deck_z = world.body_pose("pallet_a")[2, 3] + 0.144
    on = [
        n
        for n in world.objects
        if n.startswith("coke") and abs(world.object_pose(n)[0][2] - 0.073 - deck_z) < 0.015
    ]
    assert len(on) == 2
    T_pallet_world = np.linalg.inv(world.body_pose("pallet_a"))
    radius_m = PRODUCTS["coke"].diameter_m / 2
    a = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    for n in on:
        x, y, z = world.object_pose(n)[0]
        rim_world = np.column_stack(
            [
                x + radius_m * np.cos(a),
                y + radius_m * np.sin(a),
                np.full(a.size, z),
                np.ones(a.size),
            ]
        )
        rim = (T_pallet_world @ rim_world.T).T[:, :3]
        rim[:, 2] = 0.139  # just under the deck's top, as the slot test probes
        assert np.all(pallet_sdf(rim) <= 0.0), n


def test_params_are_bounded() -> None:
    task = CATALOG.get("pick_and_palletize")
    for bad in ({"items": 0}, {"items": 13}, {"items": 2.0}, {"pallet": "pallet_z"}):
        with pytest.raises(ValidationError):
            task.parse(bad)
    assert task.parse({"items": 12}).items == 12  # type: ignore[attr-defined]


def test_a_scene_without_the_halls_pallets_is_refused() -> None:
    with pytest.raises(TaskError, match="run it on scene 'warehouse'"):
        CATALOG.check_scene("pick_and_palletize", BENCH)
    # A Table I cluster scene hosts APPLE but has no hall: the task says what it needs.
    world = World(warehouse_scene("coke", "rect", 0), seed=0, realism="ideal", use_gl=False)
    with pytest.raises(TaskError, match="pallet 'pallet_a' is not in scene"):
        execute_in_world(world, "pick_and_palletize", {"items": 1})


def test_a_physics_blow_up_is_an_error_not_a_dropped_item() -> None:
    world = World("warehouse", seed=SEED, realism="ideal", use_gl=False)
    body = world.mj_model.body("coke_03")
    dof = int(world.mj_model.jnt_dofadr[body.jntadr[0]]) + 5  # its spin about its own axis

    def blow_up(ex: object, ctx: object) -> None:
        # MuJoCo diverges on demand only through its state: a NaN velocity makes its next
        # step warn BADQACC/BADQVEL and reset every body (the cans back on the platform).
        if world.now() > 0.5:
            world._d.qvel[dof] = np.nan

    out = execute_in_world(world, "pick_and_palletize", {"items": 1}, on_tick=blow_up)
    assert not out.success and out.failure_reason == "error"
    assert out.error is not None and out.error["type"] == "PhysicsError", out.error
    assert "physics diverged" in out.error["message"] and "coke_03" in out.error["message"]
    # Latched: the reset state is not an episode to carry on with.
    with pytest.raises(PhysicsError, match="physics diverged"):
        world.step()
    world.reset()  # a new episode starts clean
    world.step()


def test_every_slot_stands_on_one_deck_board() -> None:
    # Points on the widest can's base rim (beer, 66 mm), just under the deck's top: inside a
    # board everywhere (a can over a gap or an edge tips or walks off as the AGV drives).
    # 1 cm to spare: the fork camera's measure of the pallet on the forks is that good.
    r = max(p.diameter_m for p in PRODUCTS.values()) / 2 + 0.01
    a = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    for x, y in pallet_slots(MAX_ITEMS):
        rim = np.column_stack([x + r * np.cos(a), y + r * np.sin(a), np.full(a.size, 0.139)])
        assert np.all(pallet_sdf(rim) <= 0.0), (x, y)


# A realistic hall (camera calibration error, depth noise and dropout) where the fit took the
# fork tips for the pallet and put it 4 cm / 5 deg off before the forks were filtered out.
REALISTIC_FORKS_SEED = 6904095702252988377


@pytest.mark.parametrize(
    ("realism", "seed", "short_m", "tol_m"),
    [
        ("ideal", SEED, 0.0, 0.01),
        ("ideal", SEED, 0.06, 0.01),
        ("realistic", REALISTIC_FORKS_SEED, 0.03, 0.025),
    ],
)
def test_the_fork_camera_sees_where_the_pallet_sits_on_the_forks(
    realism: str, seed: int, short_m: float, tol_m: float
) -> None:
    world = World("warehouse", seed=seed, realism=realism, use_gl=False, safety=False)
    T = world.body_pose("pallet_a")
    pallet = np.array([T[0, 3], T[1, 3], np.arctan2(T[1, 0], T[0, 0])])
    base = insertion_pose(pallet, gap_m=0.02 + short_m)  # docked short_m shallow
    world.teleport_base([*base, 0.0])
    world.set_fork_lift(0.12)
    world.run_for(3.0)
    det = pallet_on_forks(TaskContext(world))
    assert det is not None and det.usable, det
    x, y, yaw = world.true_base_pose()
    T = world.body_pose("pallet_a")
    d = T[:2, 3] - [x, y]
    truth_x = np.cos(yaw) * d[0] + np.sin(yaw) * d[1]
    truth_yaw = np.arctan2(T[1, 0], T[0, 0]) - yaw
    assert abs(truth_x - (-0.64 - short_m)) < 0.01  # the pallet did sit that far out
    assert abs(det.pose[0] - truth_x) < tol_m and abs(det.pose[1]) < tol_m, det.pose
    assert abs(det.pose[2] - truth_yaw) < np.radians(1.5), det.pose
