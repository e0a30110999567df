"""The base's reference path in the 3-D view: a thin floor-level line on the trajectory layer
(toggled with it), from the navigator's published status."""

from __future__ import annotations

import socket
from types import SimpleNamespace

import numpy as np

from behaviors import Blackboard
from console import ConsoleScene
from robot import World
from robot.navigation import NavStatus
from server.console_feed import ConsoleFeeder


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_the_base_path_is_a_thin_line_on_the_floor() -> None:
    world = World("warehouse", seed=0, realism="ideal", use_gl=False)
    scene = ConsoleScene(world.geom_specs(), world.body_names(), port=_free_port())
    try:
        path = ((0.0, 0.0), (-1.0, -0.2), (-2.0, -0.8), (-4.0, -1.0))
        bb = Blackboard({"nav_status": NavStatus(mode="tracking", path_xy=path, path_rev=1)})
        job = SimpleNamespace(ctx=SimpleNamespace(blackboard=bb))
        ConsoleFeeder(scene, world, lambda: job)._overlays()
        line, points = scene.layers._handles["trajectory"]
        assert line.thickness_units == "screen" and line.thickness <= 5.0
        assert np.allclose(points.points[:, :2], path, atol=1e-3)
        assert np.allclose(points.points[:, 2], 0.02)
        assert scene.layers.visible("trajectory")  # the layer's toggle hides it with the rest
    finally:
        scene.close()
