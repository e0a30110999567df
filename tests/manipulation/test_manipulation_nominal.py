"""Strategies see nominal values only: the object mass they are told is the scene MJCF's, not
this episode's perturbed mass (realism's ±10 %)."""

from __future__ import annotations

from robot import World
from robot.manipulation import object_mass_kg


def _episode_mass_kg(world: World, body: str) -> float:
    return float(world.mj_model.body(body).mass[0])  # what the simulation uses this episode


def test_object_mass_is_the_nominal_one() -> None:
    ideal = World(seed=3, realism="ideal", objects=["hammer"], use_gl=False)
    nominal = _episode_mass_kg(ideal, "hammer")
    perturbed = [
        World(seed=s, realism="realistic", objects=["hammer"], use_gl=False) for s in (3, 4)
    ]
    assert all(abs(_episode_mass_kg(w, "hammer") - nominal) > 1e-6 for w in perturbed)
    for w in (ideal, *perturbed):
        assert object_mass_kg(w, "hammer") == nominal
    assert object_mass_kg(ideal, "no_such_body") == 0.5  # the documented default
