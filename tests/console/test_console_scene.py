"""The viser scene built from the MJCF, its pinned port, and the overlay layers the feeder draws."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from types import SimpleNamespace

import numpy as np
import pytest

from behaviors import Blackboard
from console import LAYERS, ConsoleError, ConsoleScene
from robot import World
from robot.grasping import top_envelope
from server.console_feed import ConsoleFeeder


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def world() -> World:
    return World("bench", seed=0, realism="ideal", use_gl=False)


@pytest.fixture(scope="module")
def scene(world: World) -> Iterator[ConsoleScene]:
    s = ConsoleScene(world.geom_specs(), world.body_names(), port=_free_port())
    yield s
    s.close()


def test_every_visible_geom_kind_is_drawn(world: World, scene: ConsoleScene) -> None:
    kinds = {g.kind for g in world.geom_specs()}
    assert {"box", "capsule", "cylinder", "sphere", "ellipsoid", "plane"} <= kinds
    drawn = [h for h in scene._geoms if h is not None]
    assert len(drawn) == len(world.geom_specs())
    bodies = {b for _, b in scene._bodies}
    assert {"wam_link1", "hand_palm", "hammer", "table"} <= bodies


def test_pose_updates_send_only_moved_bodies(world: World, scene: ConsoleScene) -> None:
    pos, quat = world.body_poses()
    scene.update_poses(pos, quat)
    moved = pos.copy()
    moved[world.body_names().index("hammer")] += [0.0, 0.0, 0.1]
    frame = scene._frames[[b for _, b in scene._bodies].index("hammer")]
    scene.update_poses(moved, quat)
    assert np.allclose(frame.position, moved[world.body_names().index("hammer")])


def test_a_busy_port_is_an_error_not_a_silent_move(world: World, scene: ConsoleScene) -> None:
    with pytest.raises(ConsoleError, match=f"viser port {scene.port} is busy"):
        ConsoleScene(world.geom_specs(), world.body_names(), port=scene.port)


def test_feeder_draws_the_running_jobs_overlays(world: World, scene: ConsoleScene) -> None:
    p, q = world.object_pose("hammer")
    bb = Blackboard(
        {
            "candidates": [{"points": [[0.5, 0.0, 0.76], [0.51, 0.0, 0.76]], "verified": True}],
            "localized": {
                "hammer": {"pose": {"pos": p.tolist(), "quat_wxyz": q.tolist()}, "score": 0.93}
            },
            "planned_path_world": [[0.4, 0.0, 1.0], [0.5, 0.0, 0.9], [0.55, 0.05, 0.85]],
            "grasp_pose": np.eye(4).tolist(),
            "envelope_segments": top_envelope([0.5, 0.0, 0.8], 0.03).wire().tolist(),
        }
    )
    job = SimpleNamespace(ctx=SimpleNamespace(blackboard=bb))
    feeder = ConsoleFeeder(scene, world, lambda: job)
    feeder._overlays()
    handles = scene.layers._handles
    assert len(handles["clusters"]) == 1 and len(handles["objects"]) == 2  # box + label
    assert len(handles["trajectory"]) == 2 and len(handles["frames"]) == 2  # line + waypoints
    assert len(handles["envelopes"]) == 1
    assert set(LAYERS) == set(handles)


def test_paths_are_thin_screen_space_lines_with_waypoints(scene: ConsoleScene) -> None:
    """viser's line thickness defaults to world units: 3.0 there drew a 3 m pink ribbon over
    the whole view. Paths and wires are a few pixels wide, and the waypoints are drawn."""
    path = np.array([[0.4, 0.0, 1.0], [0.5, 0.0, 0.9], [0.55, 0.05, 0.85]])
    scene.layers.set_trajectory(path)
    line, points = scene.layers._handles["trajectory"]
    assert line.thickness_units == "screen" and 0.5 <= line.thickness <= 5.0
    assert np.allclose(points.points, path, atol=1e-3)
    assert points.point_size < 0.03  # metres: a dot, not a ball
    scene.layers.set_envelope(np.array([[[0, 0, 0], [0, 0, 0.1]]] * 2))
    (wire,) = scene.layers._handles["envelopes"]
    assert wire.thickness_units == "screen" and wire.thickness <= 5.0
    with pytest.raises(ValueError, match="expected N×3 points"):
        scene.layers.set_trajectory(np.zeros((4, 2)))


def test_unchanged_overlays_are_not_redrawn(world: World, scene: ConsoleScene) -> None:
    """The feeder re-sends overlays at 2 Hz: re-creating unchanged nodes made them flicker."""
    layers = scene.layers
    objs = [{"name": "hammer", "pose": {"pos": [0.5, 0, 0.8], "quat_wxyz": [1, 0, 0, 0]}}]
    layers.set_objects(objs)
    first = list(layers._handles["objects"])
    layers.set_objects([dict(o) for o in objs])
    assert layers._handles["objects"] == first
    layers.set_objects([{**objs[0], "score": 0.5}])
    assert layers._handles["objects"] != first
    T = world.T_world_camera("tof", believed=True)
    layers.set_camera("tof", T, 1.0, 1.2)
    (cam,) = layers._handles["cameras"]
    T2 = T.copy()
    T2[2, 3] += 0.1
    layers.set_camera("tof", T2, 1.0, 1.2)
    assert layers._handles["cameras"] == [cam]
    assert np.allclose(cam.position, T2[:3, 3])
