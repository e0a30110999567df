"""Campaigns you can trust (issue 23): any seed, and errors kept apart from failures.

Perception trials in the realistic preset, one object, fast mode. Faults are injected by
monkeypatching a perception function in an in-process campaign (workers=1), so the product
has no test-only path.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import pytest

import server.campaign as campaign
from robot import SEED_LIMIT
from server.cli import main


def _rows(out: Path) -> list[dict[str, str]]:
    with open(out / "results.csv") as f:
        return list(csv.DictReader(f))


def _bench(out: Path, *extra: str) -> int:
    return main(["bench", "grasp", "--objects", "ball", "--workers", "1", "--out", str(out),
                 *extra])  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize("seed", [90210, 2**32 + 17, SEED_LIMIT - 1])
def test_large_seeds_run_perception_without_error(tmp_path: Path, seed: int, capsys) -> None:
    """Per-trial seeds used to go straight into open3d's 32-bit seed: every trial raised."""
    code = _bench(tmp_path, "--trials", "1", "--seed", str(seed))
    total = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    (row,) = _rows(tmp_path)
    assert code == 0 and total["errors"] == 0 and total["trials"] == 1
    assert row["failure_reason"] != "error" and row["error_type"] == ""
    assert 0 <= int(row["seed"]) < SEED_LIMIT  # the stored seed is exact (INTEGER column)
    assert int(row["seed"]) == campaign.trial_seed(seed, "ball", 0)


def test_seed_out_of_range_is_bad_input(tmp_path: Path, capsys) -> None:
    assert _bench(tmp_path, "--seed", str(SEED_LIMIT)) == 2
    assert "[0, 2**63)" in capsys.readouterr().err
    assert main(["run", "home", "--seed", "12x"]) == 2


def _inject_perception_fault(monkeypatch: pytest.MonkeyPatch) -> None:
    """The issue's fault, as open3d raised it: a message quoting each trial's own seed."""

    def broken(views: Any, table: Any, sigma_m: float = 0.0, seed: int = 0) -> None:
        raise TypeError(f"seed(): incompatible function arguments. Invoked with: {seed}")

    monkeypatch.setattr("robot.perception._pipeline.estimate_camera_correction", broken)


@pytest.mark.slow
def test_raising_perception_is_an_error_and_stops_the_campaign(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    _inject_perception_fault(monkeypatch)
    code = _bench(tmp_path, "--trials", "6", "--seed", "90210")
    err = capsys.readouterr().err
    assert code == 3
    assert err.count("ERROR TypeError: seed(): incompatible function arguments") == 3  # loud
    assert "stopped: the first 3 trials all raised the same error" in err
    rows = _rows(tmp_path)
    assert len(rows) == 3  # stopped early: 3 of 6 ran
    for r in rows:
        assert r["success"] == "0" and r["failure_reason"] == "error"
        assert r["error_type"] == "TypeError" and "detect_objects" in r["error_path"]
        assert r["error_message"].endswith(f"Invoked with: {r['seed']}")
    summary = json.loads((tmp_path / "summary.json").read_text())
    ball = summary["objects"]["ball"]
    assert ball["errors"] == 3 and ball["trials"] == 0 and ball["rate"] is None  # not 0 %
    assert [e["trial"] for e in summary["errors"]] == [0, 1, 2]
    assert "stopped" in summary["aborted"]
    table = (tmp_path / "table.md").read_text()
    assert "| Errors, not counted (bartop) | 3 |" in table
    assert "3 trial(s) raised an error" in table and "TypeError" in table


def test_a_task_failure_still_counts_as_a_failure(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys
) -> None:
    """A trial out of simulated time is the robot failing (timeout), not an error."""
    monkeypatch.setattr(campaign, "TRIAL_MAX_SIM_S", 1.0)
    code = _bench(tmp_path, "--trials", "2", "--seed", "3", "--realism", "ideal")
    assert code == 0 and "ERROR" not in capsys.readouterr().err
    rows = _rows(tmp_path)
    assert [r["failure_reason"] for r in rows] == ["timeout", "timeout"]
    assert all(r["error_type"] == "" for r in rows)
    ball = json.loads((tmp_path / "summary.json").read_text())["objects"]["ball"]
    assert ball["trials"] == 2 and ball["errors"] == 0 and ball["rate"] == 0.0
    assert ball["failures"] == {"timeout": 2}


def test_errors_are_left_out_of_the_rate(tmp_path: Path) -> None:
    base = {c: None for c in campaign.COLUMNS} | {"object": "rock", "approach": "planned"}
    ok = base | {"trial": 0, "seed": 1, "success": True, "failure_reason": ""}
    failed = base | {"trial": 1, "seed": 2, "success": False, "failure_reason": "dropped"}
    error = base | {"trial": 2, "seed": 3, "success": False, "failure_reason": "error"}
    error |= {"error_type": "ValueError", "error_message": "bug", "error_path": "a/b"}
    s = campaign.write_outputs([ok, failed, error], ["rock"], "planned", "ideal", tmp_path)
    assert (s["objects"]["rock"]["trials"], s["objects"]["rock"]["errors"]) == (2, 1)
    assert s["objects"]["rock"]["rate"] == 0.5 and s["total"]["rate"] == 0.5
    assert s["errors"] == [
        {
            "object": "rock",
            "trial": 2,
            "seed": 3,
            "error_type": "ValueError",
            "error_message": "bug",
            "error_path": "a/b",
        }
    ]


@pytest.mark.slow
def test_run_exits_3_on_error(monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    _inject_perception_fault(monkeypatch)
    code = main(["run", "detect_objects", "--seed", str(2**40), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 3
    assert out["success"] is False and out["failure_reason"] == "error"
    assert out["error"]["type"] == "TypeError" and "detect_objects" in out["error"]["path"]
    assert "TypeError" in out["result"]["failure_detail"]
