"""Human detection: reflective vests seen, ranged, gated (1-20 m, 100 deg) and tracked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robot import World
from robot.fixtures import Walkers, WalkerTruth
from robot.perception.people import (
    DetectorConfig,
    PeopleDetector,
    PeopleObservation,
    PeopleTracker,
    PersonDetection,
    PinholeCamera,
    ReflectiveFrame,
    detect_people,
)
from robot.scenes import warehouse_with_walkers

# An open floor: the hall is 15 m long, too short for a 15 m line of sight past its racks.
OPEN_2 = warehouse_with_walkers(2, hall=False)
CAM_X_M = -0.1  # the safety camera over the AGV's mast, the AGV at the origin facing +x


def _walkers(w: World) -> Walkers:
    wk = w.fixtures["walkers"]
    assert isinstance(wk, Walkers)
    return wk


Run = tuple[World, list[PeopleObservation], dict[float, dict[str, WalkerTruth]]]


def _run(seed: int, frames: int = 35) -> Run:
    w = World(OPEN_2, seed=seed, realism="realistic", use_gl=False)
    wk = _walkers(w)
    # walker_0 crosses 15 m ahead; walker_1 walks 10 m away at 60-70 deg off the axis,
    # outside the 100 deg field.
    wk.script("walker_0", [(CAM_X_M + 15.0, -3.0), (CAM_X_M + 15.0, 3.0)], 1.2)
    a, b = math.radians(62.0), math.radians(75.0)
    wk.script(
        "walker_1",
        [
            (CAM_X_M + 10 * math.cos(a), 10 * math.sin(a)),
            (CAM_X_M + 10 * math.cos(b), 10 * math.sin(b)),
        ],
        1.0,
    )
    det = PeopleDetector(w)
    obs: list[PeopleObservation] = []
    truth: dict[float, dict[str, WalkerTruth]] = {}
    for _ in range(frames):  # 10 Hz
        w.run_for(0.1)
        obs.append(det.observe())
        truth[obs[-1].t_s] = {t.name: t for t in wk.truth()}
    return w, obs, truth


@pytest.fixture(scope="module")
def run_seed_4() -> Run:
    return _run(4)


def test_a_walker_at_15_m_is_tracked_with_its_velocity(run_seed_4: Run) -> None:
    _, obs, truth = run_seed_4
    checked = 0
    for o in obs[15:]:  # after 1.5 s: up to speed and the track settled
        t0 = truth[o.t_s]["walker_0"]
        assert math.hypot(t0.pos_xy_m[0] - CAM_X_M, t0.pos_xy_m[1]) == pytest.approx(15.0, abs=0.4)
        assert len(o.tracks) == 1, o.tracks
        tr = o.tracks[0]
        assert np.hypot(*(tr.pos_xy_m - t0.pos_xy_m)) < 0.3
        assert np.hypot(*(tr.vel_xy_m_s - t0.vel_xy_m_s)) <= 0.3, (tr.vel_xy_m_s, t0.vel_xy_m_s)
        assert tr.cov.shape == (4, 4) and np.all(np.linalg.eigvalsh(tr.cov) > 0)
        checked += 1
    assert checked == 20
    ids = {o.tracks[0].id for o in obs[15:]}
    assert len(ids) == 1  # one track throughout, no re-births


def test_a_walker_outside_the_100_deg_field_is_not_reported(run_seed_4: Run) -> None:
    _, obs, truth = run_seed_4
    for o in obs:
        t1 = truth[o.t_s]["walker_1"]
        for d in o.detections:
            assert abs(d.bearing_rad) <= math.radians(50.0)
            assert np.hypot(*(d.pos_xy_m - t1.pos_xy_m)) > 2.0
        for tr in o.tracks:
            assert np.hypot(*(tr.pos_xy_m - t1.pos_xy_m)) > 2.0


def test_the_same_seed_gives_the_same_tracks(run_seed_4: Run) -> None:
    _, a, _ = run_seed_4
    _, b, _ = _run(4, frames=12)
    for oa, ob in zip(a[:12], b, strict=True):
        assert [t.to_dict() for t in oa.tracks] == [t.to_dict() for t in ob.tracks]


def test_range_gate_drops_people_beyond_20_m() -> None:
    w = World(OPEN_2, seed=1, realism="ideal", use_gl=False)
    wk = _walkers(w)
    wk.place("walker_0", (CAM_X_M + 21.0, 0.5))  # bright enough to see, but out of range
    wk.place("walker_1", (CAM_X_M + 8.0, -1.0))
    w.run_for(0.1)
    det = PeopleDetector(w)
    dets = det.observe().detections
    assert len(dets) == 1 and dets[0].range_m == pytest.approx(8.0, abs=0.25)
    assert det.last_frame is not None  # both vests are bright: only the gate drops the far one
    ungated = detect_people(det.last_frame, DetectorConfig(max_range_m=30.0))
    assert sorted(round(d.range_m) for d in ungated) == [8, 21]
    wk.place("walker_0", (CAM_X_M + 19.5, 0.5))  # just inside the range
    w.run_for(0.1)
    ranges = sorted(d.range_m for d in det.observe().detections)
    assert ranges == [pytest.approx(8.0, abs=0.25), pytest.approx(19.5, abs=0.4)]


def test_tracker_births_and_deaths() -> None:
    trk = PeopleTracker()
    cov = np.eye(2) * 0.01
    for k in range(3):  # confirmed on the third hit
        tracks = trk.update(
            [PersonDetection(0.1 * k, np.array([1.0 * k * 0.1, 0.0]), cov, 5, 0, 9)], 0.1 * k
        )
    assert len(tracks) == 1 and tracks[0].vel_xy_m_s[0] == pytest.approx(1.0, abs=0.5)
    assert trk.update([], 0.6) and not trk.update([], 1.5)  # coasts 1 s, then dies
    with pytest.raises(ValueError, match="before"):
        trk.update([], 1.0)


def test_one_blob_over_two_ranges_is_two_people() -> None:
    """A person half hidden behind another touches them in the image: the range splits them."""
    K = PinholeCamera(100.0, 49.5, 24.5, 100, 50)
    # Looking along world +x from 2 m up: camera x = world -y, camera y = world z.
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    T[:3, 3] = (0.0, 0.0, 2.0)
    inten = np.zeros((50, 100), np.float32)
    depth = np.full((50, 100), 30.0, np.float32)
    inten[20:30, 40:60] = 1.0
    depth[20:30, 40:50] = 4.0  # the near person's vest, left in the image (+y in the world)
    depth[20:30, 50:60] = 7.0  # the far one's, touching it
    frame = ReflectiveFrame(0.0, inten, depth, T, K)
    dets = sorted(detect_people(frame), key=lambda d: d.range_m)
    assert [round(d.range_m, 1) for d in dets] == [pytest.approx(4.2), pytest.approx(7.2)]
    assert dets[0].pos_xy_m[1] > 0 > dets[1].pos_xy_m[1]
    whole = detect_people(frame, DetectorConfig(range_gap_m=10.0))
    assert len(whole) == 1  # without the split: one (wrong) person
