"""A cluster that is only part of an object already localised (the pelican case's handle bar,
which stands 30 mm off the shell on mounts the shell hides) is not reported as an object."""

from __future__ import annotations

import numpy as np
import pytest

from robot import World, make_transform, yaw_matrix
from robot.perception import Localization, explained_by, make_candidate, object_models
from tasks import execute_in_world


def _pelican_at(x_m: float, y_m: float, yaw_rad: float) -> Localization:
    model = object_models()["pelican_case"]
    T = model.pose(x_m, y_m, 0.75 + model.rest_height_m, yaw_rad)
    return Localization("pelican_case", T, score=0.9, fitness=0.9, rmse=0.001)


def _world_points(loc: Localization, p_obj: np.ndarray) -> np.ndarray:
    T = loc.T_world_object
    return p_obj @ T[:3, :3].T + T[:3, 3]


def test_the_handle_bar_is_explained_by_the_localised_case() -> None:
    model = object_models()["pelican_case"]
    loc = _pelican_at(0.5, -0.2, 0.7)
    # Points along the handle bar (body frame: y = -0.149 m, x in [-0.05, 0.05]), with noise.
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.05, 0.05, 60)
    bar = np.stack([x, np.full(60, -0.149), np.full(60, 0.015)], axis=1)
    bar += rng.normal(0.0, 0.003, bar.shape)
    handle = make_candidate(_world_points(loc, bar), False, 0.75)
    assert explained_by(handle, loc, model)


def test_a_neighbouring_object_is_not_explained_by_it() -> None:
    model = object_models()["pelican_case"]
    loc = _pelican_at(0.5, -0.2, 0.7)
    # A 6 cm ball 4 cm beyond the handle side: outside the case's box grown by 15 mm.
    rng = np.random.default_rng(1)
    ball = rng.normal(0.0, 0.02, (80, 3)) + np.array([0.0, -0.19 - 0.03, 0.0])
    near = make_candidate(_world_points(loc, ball), False, 0.75)
    assert not explained_by(near, loc, model)
    # ... and the same points around a case turned the other way are not inside it either.
    turned = Localization(
        "pelican_case",
        make_transform(yaw_matrix(np.pi) @ loc.T_world_object[:3, :3], loc.T_world_object[:3, 3]),
        0.9,
        0.9,
        0.001,
    )
    assert not explained_by(make_candidate(_world_points(loc, ball), False, 0.75), turned, model)


def test_a_model_of_another_object_is_refused() -> None:
    loc = _pelican_at(0.5, -0.2, 0.0)
    cand = make_candidate(_world_points(loc, np.zeros((20, 3))), False, 0.75)
    with pytest.raises(ValueError, match="pelican_case"):
        explained_by(cand, loc, object_models()["ball"])


def test_detect_objects_reports_the_split_case_once() -> None:
    """Seed 4, realistic: the survey sees the pelican case's bar as a cluster of its own (10
    clusters for 9 objects); the task reports nine objects, each once and within 20 mm."""
    w = World(scene="bench", seed=4, realism="realistic", use_gl=False)
    out = execute_in_world(w, "detect_objects", {}, max_sim_s=60)
    assert out.error is None, out.error
    assert out.success, (out.failure_reason, out.result.get("failure_detail"))
    assert out.result["n_candidates"] == 10 and out.result.get("n_parts") == 1
    names = [o["name"] for o in out.result["objects"]]
    assert sorted(names) == sorted(w.objects)
