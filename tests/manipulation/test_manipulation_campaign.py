"""The grasp campaign: a tiny 2 objects x 2 trials run, its outputs, resume after a kill, Ray."""

from __future__ import annotations

import csv
import importlib.util
import json
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from server.campaign import COLUMNS, run_campaign

OBJS = ["rock", "radio"]
FAST = {"realism": "ideal", "localize": "ground_truth"}
ROOT = Path(__file__).resolve().parents[2]


def _rows(out: Path) -> list[dict[str, str]]:
    with open(out / "results.csv") as f:
        return list(csv.DictReader(f))


def _check_outputs(out: Path, n_per_object: int) -> None:
    rows = _rows(out)
    assert list(rows[0]) == list(COLUMNS)
    assert len(rows) == len(OBJS) * n_per_object
    summary = json.loads((out / "summary.json").read_text())
    for o in OBJS:
        rs = [r for r in rows if r["object"] == o]
        s = summary["objects"][o]
        assert s["trials"] == len(rs) == n_per_object
        assert s["successes"] == sum(int(r["success"]) for r in rs)
        assert s["rate"] == pytest.approx(s["successes"] / s["trials"])
        mean_total = sum(float(r["t_total_s"]) for r in rs) / len(rs)
        assert s["mean_t_total_s"] == pytest.approx(mean_total)
        lifted = [float(r["t_lifted_s"]) for r in rs if r["t_lifted_s"]]
        assert all(
            0.0 < float(r["t_lifted_s"]) < float(r["t_total_s"]) for r in rs if r["t_lifted_s"]
        )
        if lifted:
            assert s["mean_t_lifted_s"] == pytest.approx(sum(lifted) / len(lifted))
        assert all(r["failure_detail"] for r in rs if r["success"] == "0")
    table = (out / "table.md").read_text()
    assert "Success Rate (paper)" in table and "100%" in table and "88%" in table  # rock, radio
    assert (out / "chart.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_tiny_campaign_writes_consistent_outputs(tmp_path: Path) -> None:
    summary = run_campaign(OBJS, 2, 0, 2, "planned", tmp_path, progress=lambda s: None, **FAST)
    _check_outputs(tmp_path, 2)
    assert summary["total"]["trials"] == 4
    assert summary["total"]["rate"] == 1.0


def test_killed_campaign_resumes_without_repeating(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "server.cli", "bench", "grasp", "--objects", ",".join(OBJS),
           "--trials", "2", "--workers", "1", "--realism", "ideal",
           "--localize", "ground_truth", "--out", str(tmp_path)]  # fmt: skip
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    db = tmp_path / "trials.db"
    deadline = time.monotonic() + 120
    n = 0
    while time.monotonic() < deadline and proc.poll() is None:
        if db.exists():
            try:
                n = (
                    sqlite3.connect(db)
                    .execute("SELECT COUNT(*) FROM campaign_trials")
                    .fetchone()[0]
                )
            except sqlite3.OperationalError:
                n = 0
            if n >= 1:
                break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    con = sqlite3.connect(db)
    before = dict(con.execute("SELECT object || trial, wall_s FROM campaign_trials").fetchall())
    con.close()
    assert 1 <= len(before) < 4, "the kill must land mid-campaign"
    lines: list[str] = []
    run_campaign(OBJS, 2, 0, 1, "planned", tmp_path, progress=lines.append, **FAST)
    assert lines[0].startswith(f"resuming: {len(before)}/4")
    assert len(lines) == 1 + 4 - len(before)  # only the missing trials ran
    con = sqlite3.connect(db)
    after = dict(con.execute("SELECT object || trial, wall_s FROM campaign_trials").fetchall())
    assert len(after) == 4 and all(after[k] == v for k, v in before.items())
    _check_outputs(tmp_path, 2)


@pytest.mark.skipif(
    importlib.util.find_spec("ray") is None, reason="the 'ray' package is not installed"
)
def test_ray_backend_local(tmp_path: Path) -> None:  # pragma: no cover - needs ray
    run_campaign(OBJS, 2, 0, 2, "planned", tmp_path, backend="ray", progress=lambda s: None, **FAST)
    _check_outputs(tmp_path, 2)


def test_ray_missing_is_a_clear_error(tmp_path: Path) -> None:
    if importlib.util.find_spec("ray") is not None:
        pytest.skip("ray is installed")
    from server.campaign import CampaignError

    with pytest.raises(CampaignError, match="pip install ray"):
        run_campaign(["rock"], 1, 0, 1, "planned", tmp_path, backend="ray", **FAST)


def test_store_from_before_the_lift_time_columns_resumes(tmp_path: Path) -> None:
    """A trials.db written before t_lifted_s / failure_detail existed gains the columns."""
    from server.campaign import TrialStore

    new = ("t_lifted_s", "failure_detail", "error_type", "error_message", "error_path")
    old = [c for c in COLUMNS if c not in new]
    con = sqlite3.connect(tmp_path / "trials.db")
    con.execute(
        f"CREATE TABLE campaign_trials ({', '.join(old)}, realism TEXT, "
        "PRIMARY KEY (object, trial, approach, realism))"
    )
    vals = ["rock", 0, 0, "planned", 1, "", 0.1, 0.1, 3.0, 4.0, 9.0, 1.0, "ideal"]
    con.execute(f"INSERT INTO campaign_trials VALUES ({', '.join('?' * len(vals))})", vals)
    con.commit()
    con.close()
    store = TrialStore(tmp_path / "trials.db")
    assert store.done_keys("planned", "ideal") == {("rock", 0, 0)}
    (row,) = store.rows(["rock"], 1, "planned", "ideal")
    assert row["t_lifted_s"] is None and row["failure_detail"] == "" and row["success"]
    assert row["error_type"] == row["error_message"] == row["error_path"] == ""
    store.close()
