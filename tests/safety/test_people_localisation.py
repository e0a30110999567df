"""Localisation on the static map stays robust with people walking through the scan (#19)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import World
from robot.fixtures import Walkers
from robot.navigation import Localiser, static_map, transform_points
from robot.scenes import warehouse_with_walkers


@pytest.mark.parametrize("direction_deg", [30.0, 250.0])
def test_converges_from_half_a_metre_and_ten_degrees_with_people_walking(
    direction_deg: float,
) -> None:
    w = World(warehouse_with_walkers(6), seed=3, realism="realistic", use_gl=False)
    wk = w.fixtures["walkers"]
    assert isinstance(wk, Walkers)
    # Six people walking round the AGV 1.5-4 m away, across the scanner's beams.
    paths = [
        [(-2.5, -1.5), (2.5, -1.5)],
        [(2.8, 2.0), (-2.5, 2.0)],
        [(-1.9, -3.0), (-1.9, 3.0)],
        [(3.3, -2.5), (3.3, 2.5)],
        [(-3.0, 3.5), (1.0, 1.2)],
        [(1.5, -3.5), (-1.0, -1.0)],
    ]
    for name, path in zip(wk.names, paths, strict=True):
        wk.script(name, path, 1.3)
    w.run_for(1.0)
    grid = static_map(w)
    true = w.true_base_pose()
    scan = w.read_sensor("lidar")
    # Many returns are people: off the map.
    off_map = np.mean(grid.distance(transform_points(true, scan.points_base())) > 0.2)
    assert off_map > 0.05, off_map
    a = math.radians(direction_deg)
    guess = true + np.array([0.5 * math.cos(a), 0.5 * math.sin(a), math.radians(10.0)])
    loc = Localiser(grid, guess)
    for _ in range(5):
        w.run_for(0.1)  # the people walk on between scans
        loc.update(w.read_sensor("lidar"))
    pos = math.hypot(*(loc.pose[:2] - true[:2]))
    yaw = abs(math.degrees((loc.pose[2] - true[2] + math.pi) % (2 * math.pi) - math.pi))
    assert pos < 0.03 and yaw < 0.5, (pos, yaw)
