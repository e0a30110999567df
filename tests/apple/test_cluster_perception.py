"""Cluster-of-goods perception from the palm camera at the sensing pose: the right product,
the edge item nearest the robot, a footprint that covers the cluster."""

from __future__ import annotations

import numpy as np
import pytest

from robot import World
from robot.perception import Good, PerceptionError, detect_cluster
from robot.scenes import PRODUCTS, warehouse_scene

GOODS = {k: Good(k, v.diameter_m, v.height_m) for k, v in PRODUCTS.items()}
SHOULDER_XY = np.array([0.15, 0.0])  # the arm's base on the AGV at the loading zone


def _detect(w: World) -> object:
    return detect_cluster(
        w.point_cloud("palm_depth"),
        w.surface().top_z_m,
        GOODS,
        SHOULDER_XY,
        camera_xyz_m=w.T_world_camera("palm_depth")[:3, 3],
        sigma_m=w.realism.depth_noise_sigma_m,
        seed=w.seed,
    )


@pytest.mark.parametrize(
    ("product", "arrangement", "seed", "realism"),
    [
        ("beer", "rect", 0, "ideal"),
        ("coke", "random", 1, "realistic"),
        ("bull", "rect", 2, "realistic"),
    ],
)
def test_the_edge_item_is_found(product: str, arrangement: str, seed: int, realism: str) -> None:
    w = World(warehouse_scene(product, arrangement, seed), seed=seed, realism=realism, use_gl=False)
    det = _detect(w)
    assert det.product == product
    xy = np.array([w.object_pose(n)[0][:2] for n in w.objects])
    err = np.linalg.norm(xy - det.item_xy_m, axis=1)
    assert err.min() < 0.015, err.min()  # within 1.5 cm of a real item's centre
    k = int(np.argmin(err))
    # ... an item on the cluster's edge (no neighbour on its far side of the approach) ...
    ahead = (xy - xy[k]) @ -det.approach_dir[:2]
    assert np.all(ahead < PRODUCTS[product].radius_m), ahead
    # ... and the approach points into the cluster, from the robot's side.
    assert (xy.mean(0) - xy[k]) @ det.approach_dir[:2] > 0
    assert np.linalg.norm(xy[k] - SHOULDER_XY) < np.linalg.norm(xy.mean(0) - SHOULDER_XY)
    # The footprint hull (convex) holds every item centre, to within 1 cm.
    hull = np.asarray(det.footprint_xy_m)
    edges = np.roll(hull, -1, axis=0) - hull
    area2 = np.sum(hull[:, 0] * np.roll(hull[:, 1], -1) - np.roll(hull[:, 0], -1) * hull[:, 1])
    normals_in = np.sign(area2) * np.stack([-edges[:, 1], edges[:, 0]], axis=1)
    normals_in /= np.linalg.norm(normals_in, axis=1, keepdims=True)
    inside_m = np.einsum("ked,ed->ke", xy[:, None, :] - hull[None, :, :], normals_in)
    assert inside_m.min() > -0.01, inside_m.min()


def test_an_empty_platform_is_not_a_cluster() -> None:
    w = World(warehouse_scene("coke", "rect", 0), seed=0, realism="ideal", use_gl=False)
    pts = w.point_cloud("palm_depth")
    top = w.surface().top_z_m
    empty = pts[pts[:, 2] < top + 0.01]  # the view without the cans
    with pytest.raises(PerceptionError, match="no cluster"):
        detect_cluster(empty, top, GOODS, SHOULDER_XY, camera_xyz_m=np.array([0.7, 0, 1.1]))
    with pytest.raises(PerceptionError, match="N×3"):
        detect_cluster(np.zeros((5, 2)), top, GOODS, SHOULDER_XY, camera_xyz_m=np.zeros(3))


def test_the_platform_edges_take_out_a_sideways_calibration_error() -> None:
    w = World(warehouse_scene("coke", "rect", 4), seed=4, realism="ideal", use_gl=False)
    s = w.surface()
    shifted = w.point_cloud("palm_depth") + np.array([0.025, -0.012, 0.0])  # a bad extrinsic
    xy = np.array([w.object_pose(n)[0][:2] for n in w.objects])
    cam = w.T_world_camera("palm_depth")[:3, 3]

    def err(**kw: object) -> float:
        det = detect_cluster(shifted, s.top_z_m, GOODS, SHOULDER_XY, camera_xyz_m=cam, **kw)  # type: ignore[arg-type]
        return float(np.linalg.norm(xy - det.item_xy_m, axis=1).min())

    assert err() > 0.02  # the plane alone fixes tilt and height, not a sideways shift
    fixed = err(
        surface_center_xy_m=np.array(s.center_xy_m), surface_half_xy_m=np.array(s.half_xy_m)
    )
    assert fixed < 0.012, fixed
