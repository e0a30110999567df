"""The Blackboard: named entries, str keys, helpful misses, a JSON-able snapshot."""

from __future__ import annotations

import json

import pytest

from behaviors import Behavior, Blackboard, Executor, Status


def test_set_get_contains_and_delete() -> None:
    bb = Blackboard({"target": "hammer"})
    bb["grasp_width_m"] = 0.04
    assert bb.get("target") == "hammer" and bb["grasp_width_m"] == 0.04
    assert "target" in bb and "pose" not in bb
    assert bb.get("pose", None) is None
    del bb["target"]
    assert bb.keys() == ["grasp_width_m"] and len(bb) == 1


def test_a_missing_key_names_the_known_keys() -> None:
    bb = Blackboard({"target": "hammer", "seed": 0})
    with pytest.raises(KeyError, match=r"no blackboard entry 'hamer'; known: seed, target"):
        bb["hamer"]


def test_keys_must_be_strings() -> None:
    bb = Blackboard()
    with pytest.raises(TypeError, match="str"):
        bb[3] = "x"  # type: ignore[index]
    with pytest.raises(TypeError, match="str"):
        _ = 3 in bb


def test_snapshot_is_json_able() -> None:
    bb = Blackboard({"pose": (0.1, 0.2, 0.3), "obj": object(), "nested": {"a": [1, 2]}})
    snap = bb.snapshot()
    assert json.loads(json.dumps(snap)) == snap
    assert snap["pose"] == [0.1, 0.2, 0.3] and snap["obj"].startswith("<object")


def test_leaves_share_the_executors_blackboard() -> None:
    bb = Blackboard()

    def find() -> bool:
        bb["target_xyz"] = (0.5, 0.0, 0.8)
        return True

    def plan() -> bool:
        return bb["target_xyz"][0] > 0

    with Executor(Behavior(find) & Behavior(plan), blackboard=bb) as ex:
        assert ex.blackboard is bb
        assert ex.run_until_done(max_ticks=5) is Status.SUCCESS
