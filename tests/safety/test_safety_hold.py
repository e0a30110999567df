"""Navigation with people and racks around (issue 20): a protective stop kept only by mapped
structure is released by lowering the held command to a creep, a person near keeps it; a
person standing by the goal does not keep the vehicle from arriving."""

from __future__ import annotations

from robot import World
from robot.navigation import Navigator
from robot.safety import CREEP_AFTER_S, CREEP_M_S, SafetyPause
from robot.scenes import warehouse_with_walkers
from tasks import execute_in_world

ISLAND_EAST_X_M = -2.0  # rack_island's east face (warehouse_hall.xml)
FORK_TIPS_X_M = -1.4  # the fork tips behind the AGV's origin


def held_against_the_island(world: World) -> tuple[SafetyPause, list[str]]:
    """Reverse at 0.5 m/s from 4 cm before the island: stopped at once (its bare stopping
    path at the held command's speed reaches the rack); 8 s of a navigation loop's checks."""
    world.teleport_base([ISLAND_EAST_X_M - FORK_TIPS_X_M + 0.04, 0.0, 0.0])
    world.run_for(0.3)
    pause = SafetyPause(world, Navigator(world), timeout_s=30.0)
    world.drive_base(-0.5, 0.0)
    states = []
    for _ in range(400):
        world.run_for(0.02)
        pause.check()
        states.append(world.safety_status().state)
        tips_x = world.true_base_pose()[0] + FORK_TIPS_X_M
        assert tips_x > ISLAND_EAST_X_M, "never into the rack"
    return pause, states


def test_a_stop_kept_by_a_rack_alone_is_released_by_creeping() -> None:
    world = World("warehouse", seed=0, realism="ideal", use_gl=False)
    pause, states = held_against_the_island(world)
    first = states.index("protective_stop")
    released = states.index("clear", first)
    assert pause.crept >= 1 and abs(world.base_drive.speed_cmd) == CREEP_M_S
    assert released * 0.02 >= CREEP_AFTER_S  # it waited the stop out first


def test_a_person_near_keeps_the_stop() -> None:
    world = World(warehouse_with_walkers(1), seed=0, realism="ideal", use_gl=False)
    # Beside the fork tips, 0.3 m out: in no field of a creep, but near.
    world.fixtures["walkers"].place("walker_0", (-1.8, -0.95))
    pause, states = held_against_the_island(world)
    assert pause.crept == 0 and states[-1] == "protective_stop"


def test_navigate_to_arrives_beside_a_person_standing_by_the_goal() -> None:
    # The person stands 1 m beside the target's pose: each toggle of the warning cap used to
    # re-time the end of the route and restart the tracker's settling, until the timeout.
    world = World(warehouse_with_walkers(1), seed=0, realism="ideal", use_gl=False)
    world.fixtures["walkers"].place("walker_0", (0.5, -2.5))
    out = execute_in_world(
        world,
        "navigate_to",
        {"zone": "target", "tolerance_m": 0.25, "tolerance_deg": 10.0},
        max_sim_s=60.0,
    )
    assert out.failure_reason != "timeout", out.result.get("failure_detail")
    assert out.success, out.result.get("failure_detail")
