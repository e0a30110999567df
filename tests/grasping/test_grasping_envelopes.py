"""Envelope semantics (contains / violation), parameters from object sizes, and refusals of
degenerate envelopes with a clear reason."""

from __future__ import annotations

import numpy as np
import pytest

from robot import UnknownNameError, World, make_transform
from robot.grasping import (
    GraspingError,
    box_envelope,
    cluster_envelope,
    cylinder_side_envelope,
    object_box,
    object_envelope,
    top_envelope,
)


@pytest.fixture(scope="module")
def world() -> World:
    return World(use_gl=False)


def _palm(o: list[float], z: list[float], y: list[float]) -> np.ndarray:
    z_ = np.asarray(z, float) / np.linalg.norm(z)
    y_ = np.asarray(y, float)
    y_ = y_ - (y_ @ z_) * z_
    y_ /= np.linalg.norm(y_)
    return make_transform(np.column_stack([np.cross(y_, z_), y_, z_]), np.asarray(o, float))


def test_cylinder_side_envelope_contains_fig3a_poses() -> None:
    c = np.array([0.5, 0.0, 0.8])
    env = cylinder_side_envelope(c, [1, 0, 0], 0.03, 0.25, standoff_m=(0.02, 0.08))
    # Palm 7 cm above the axis, approach straight down, wrap axis along the cylinder.
    inside = _palm([0.5, 0.0, 0.87], [0, 0, -1], [1, 0, 0])
    assert env.contains(inside)
    assert env.contains(_palm([0.5, 0.0, 0.87], [0, 0, -1], [-1, 0, 0]))  # axis sign is free
    # Too far (outside r2), past an end plane, wrist twisted 90°, approach 60° off the normal.
    assert not env.contains(_palm([0.5, 0.0, 0.95], [0, 0, -1], [1, 0, 0]))
    assert not env.contains(_palm([0.65, 0.0, 0.87], [0, 0, -1], [1, 0, 0]))
    assert not env.contains(_palm([0.5, 0.0, 0.87], [0, 0, -1], [0, 1, 0]))
    assert not env.contains(_palm([0.5, 0.0, 0.87], [0, np.sin(1.05), -np.cos(1.05)], [1, 0, 0]))
    v = env.violation(_palm([0.5, 0.0, 0.95], [0, 0, -1], [1, 0, 0]))
    assert v[0] == pytest.approx(0.95 - 0.8 - 0.11)  # metres beyond r2
    assert np.all(v[1:] == 0)


def test_truncation_by_table_and_free_space() -> None:
    c = np.array([0.5, 0.0, 0.78])
    env = cylinder_side_envelope(
        c, [1, 0, 0], 0.03, 0.25, standoff_m=(0.02, 0.2), table_z_m=0.75, free_dir=[0, 0, 1]
    )
    assert [t.name for t in env.terms][-2:] == ["table", "free_side"]
    assert env.contains(_palm([0.5, 0.0, 0.90], [0, 0, -1], [1, 0, 0]))
    # From below the axis (inside the shell and cones) is cut away by the scene.
    below = _palm([0.5, 0.0, 0.68], [0, 0, 1], [1, 0, 0])
    assert not env.contains(below)
    assert env.violation(below)[-1] > 0 and env.violation(below)[-2] > 0


def test_top_box_and_cluster_envelopes() -> None:
    top = top_envelope([0.4, 0.1, 0.8], 0.02, height_m=(0.04, 0.1), closing_axis=[1, 0, 0])
    assert top.contains(_palm([0.41, 0.1, 0.86], [0, 0, -1], [0, 1, 0]))
    assert not top.contains(_palm([0.41, 0.1, 0.86], [0, 0, -1], [1, 1, 0]))  # closing off-axis
    T = make_transform(np.eye(3), np.array([0.4, 0.0, 0.8]))
    box = box_envelope(T, [0.2, 0.06, 0.04], "+z")
    assert box.contains(_palm([0.45, 0.0, 0.88], [0, 0, -1], [1, 0, 0]))  # fingers close across y
    assert not box.contains(_palm([0.45, 0.0, 0.88], [0, 0, -1], [0, 1, 0]))
    cl = cluster_envelope([0.6, 0.0, 0.8], [1, 0, 0])
    assert cl.pull_dir is not None and np.allclose(cl.pull_dir, [1, 0, 0])
    assert cl.contains(_palm([0.52, 0.0, 0.83], [1, 0, 0], [0, 0, 1]))
    assert not cl.contains(_palm([0.62, 0.0, 0.83], [1, 0, 0], [0, 0, 1]))  # past c


def test_object_envelopes_are_sized_from_the_objects(world: World) -> None:
    kinds = {o: object_envelope(world, o).kind for o in ("maglite", "ball", "radio", "hammer")}
    assert kinds == {"maglite": "cylinder_side", "ball": "top", "radio": "box", "hammer": "box"}
    _, size = object_box(world, "maglite")
    env = object_envelope(world, "maglite")
    shell = env.terms[0]
    r = 0.25 * (sorted(size)[0] + sorted(size)[1])
    assert shell.lo == pytest.approx(r + 0.03)
    assert env.meta["object"] == "maglite"
    table = next(t for t in env.terms if t.name == "table")
    assert table.lo > world.table_height_m() + 0.1  # open fingers' reach + gap


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: cylinder_side_envelope([0.5, 0, 0.8], [1, 0, 0], 0.0, 0.2), "radius must be > 0"),
        (
            lambda: cylinder_side_envelope(
                [0.5, 0, 0.8], [1, 0, 0], 0.03, 0.2, standoff_m=(0.08, 0.02)
            ),
            "inverted shell",
        ),
        (lambda: cylinder_side_envelope([0.5, 0, 0.8], [0, 0, 0], 0.03, 0.2), "non-zero 3-vector"),
        (lambda: cylinder_side_envelope([np.nan, 0, 0.8], [1, 0, 0], 0.03, 0.2), "finite"),
        (lambda: cylinder_side_envelope([0.5, 0, 0.8], [1, 0, 0], 0.15, 0.2), "hand span"),
        (lambda: top_envelope([0.5, 0, 0.8], 0.0), "zero or negative radius"),
        (lambda: top_envelope([0.5, 0, 0.8], 0.02, height_m=(0.1, 0.05)), "inverted or empty"),
        (lambda: top_envelope([0.5, 0, 0.8], 0.02, approach_cone_deg=0.0), r"\(0, 180\)"),
        (lambda: box_envelope(np.eye(4), [0.3, 0.3, 0.3], "+z"), "hand span"),
        (lambda: box_envelope(np.eye(4), [0.1, 0.1, 0.1], "up"), "known: \\+x, -x"),
        (lambda: cluster_envelope([0.5, 0, 0.8], [0, 0, 1]), "horizontal component"),
    ],
)
def test_degenerate_envelopes_are_refused(make: object, match: str) -> None:
    with pytest.raises(GraspingError, match=match):
        make()  # type: ignore[operator]


def test_unknown_object_and_kind(world: World) -> None:
    with pytest.raises(UnknownNameError, match=r"unknown object 'hamer'; known: .*hammer"):
        object_envelope(world, "hamer")
    with pytest.raises(GraspingError, match="unknown envelope kind 'side'; known: auto"):
        object_envelope(world, "maglite", "side")  # type: ignore[arg-type]


def test_wire_draws_the_shell_between_its_planes() -> None:
    """What the console draws: a top envelope's column at its radius between its heights, a
    box envelope's 12 edges; every point finite."""
    from robot import World
    from robot.grasping import object_envelope, top_envelope

    env = top_envelope([0.6, 0.1, 0.8], 0.03, height_m=(0.01, 0.08))
    w = env.wire()
    assert w.shape[1:] == (2, 3) and np.isfinite(w).all()
    r = np.linalg.norm(w[..., :2] - [0.6, 0.1], axis=-1)
    assert np.allclose(r, 0.03)
    assert w[..., 2].min() == pytest.approx(0.81) and w[..., 2].max() == pytest.approx(0.88)
    box = object_envelope(World(use_gl=False), "radio")
    assert box.kind == "box" and box.wire().shape == (12, 2, 3)
