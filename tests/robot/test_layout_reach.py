"""Seeded bench layouts measure the robot, not the dice: over 200 seeds every object keeps a
grasp the arm reaches (by IK on the true poses, `unreachable_objects`), the pelican case's
handle and the floodlight's raised handle included."""

from __future__ import annotations

import dataclasses

from robot import BENCH, World
from robot.manipulation import unreachable_objects


def test_every_layout_of_200_seeds_leaves_every_object_reachable() -> None:
    w = World(scene="bench", seed=0, realism="realistic", use_gl=False)
    bad = {}
    for seed in range(200):
        w.reset(seed=seed)
        if missed := unreachable_objects(w):
            bad[seed] = missed
    assert not bad, f"seeds whose layout leaves an object out of reach: {bad}"


def test_the_check_finds_an_object_placed_out_of_reach() -> None:
    """The check is not vacuous: with the reach bound lifted (centres out to 1.2 m, no
    per-object points) layouts put objects where the arm cannot grasp them."""
    loose = dataclasses.replace(BENCH, reach_m=1.2, reach_points=())
    w = World(scene=loose, seed=0, realism="realistic", use_gl=False)
    found = {}
    for seed in range(10):
        w.reset(seed=seed)
        found.update(unreachable_objects(w))
    assert found, "no layout with a 1.2 m reach bound put an object out of reach"
    assert max(found.values()) > BENCH.reach_m
