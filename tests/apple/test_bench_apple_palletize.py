"""`bartop bench apple --flow palletize`: a one-trial campaign of the Fig. 7 run writes its
outputs with APPLE's run time beside ours; bad input exits 2 naming what was expected.

The trial is cut at TRIAL_SIM_S of simulated time, past the pallet's pick-up: it shows the
campaign's plumbing (a judged row, the phase times as they accrue, the summary, the table,
resuming) at a quarter of a whole run's cost; the whole ideal run, judged, is
tests/tasks/test_tasks_pick_and_palletize.py."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

import server.campaign_palletize as campaign_palletize
from server.cli import main

TRIAL_SIM_S = 60.0  # localise, the approach, the docking: the drive and dock phases close


def test_a_one_trial_palletize_campaign_writes_its_outputs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    # One worker runs the trial in this process, so the cut applies.
    monkeypatch.setattr(campaign_palletize, "TRIAL_MAX_SIM_S", TRIAL_SIM_S)
    out = tmp_path / "palletize"
    argv = ["bench", "apple", "--flow", "palletize", "--items", "1", "--trials", "1"]
    rc = main([*argv, "--seed", "0", "--workers", "1", "--realism", "ideal", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    for name in ("results.csv", "summary.json", "table.md"):
        assert (out / name).stat().st_size > 0, name
    with open(out / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 and rows[0]["flow"] == "palletize" and rows[0]["items"] == "1"
    assert rows[0]["failure_reason"] == "timeout", rows[0]  # judged: cut, not an error
    assert float(rows[0]["t_drive_s"]) > 0.0 and float(rows[0]["t_dock_s"]) > 0.0
    assert float(rows[0]["t_run_s"]) > 0.0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["total"]["trials"] == 1 and summary["total"]["errors"] == 0
    assert summary["apple_run_s"] == [120.0, 180.0]
    table = (out / "table.md").read_text()
    assert "| Pick & palletize | 120-180 | ~60 | 1 |" in table  # APPLE's run time beside ours
    # Resumable: a re-run finds the trial stored and runs nothing.
    assert (
        main([*argv, "--seed", "0", "--workers", "1", "--realism", "ideal", "--out", str(out)]) == 0
    )
    assert "resuming: 1/1" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("bad", "expected"),
    [
        (["--flow", "palletise"], "known: grasp, palletize"),
        (["--flow", "palletize", "--items", "0"], "--items must be 1..12"),
        (["--flow", "palletize", "--items", "13"], "--items must be 1..12"),
        (["--flow", "palletize", "--trials", "0"], ">= 1"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(
    tmp_path: Path, bad: list[str], expected: str, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "never"
    assert main(["bench", "apple", *bad, "--out", str(out)]) == 2
    assert not out.exists()
    assert expected in capsys.readouterr().err
