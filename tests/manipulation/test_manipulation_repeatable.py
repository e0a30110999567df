"""Same seed + fast mode ⇒ the same trial bit for bit, perception included (DESIGN.md).

Two fresh processes run the same perception `grasp_and_place` trial (one object, realistic
preset) three times in a row; their results.csv rows and tree transition logs must be equal.
Columns holding wall-clock compute time (t_perception_s, t_planning_s, t_total_s, wall_s,
t_lifted_s: DESIGN.md puts compute seconds into them) are left out of the comparison.
Base commit 46ea80d gave this trial (ball, world seed 2020) 0.9288, 0.9341 or 0.9342 mm of
localisation error, and success or failure, in no fixed order.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
WALL_CLOCK = {"t_perception_s", "t_planning_s", "t_total_s", "wall_s", "t_lifted_s"}
TRIAL = """
import json, sys
from pathlib import Path
from server.campaign import TrialSpec, run_trial_logged, write_outputs
out = Path(sys.argv[1])
spec = TrialSpec("ball", 0, 2020, "planned", "realistic", "perception")
row, transitions = run_trial_logged(spec)
write_outputs([row], ["ball"], "planned", "realistic", out)
(out / "transitions.json").write_text(json.dumps(transitions))
"""


def _start(out: Path) -> subprocess.Popen[str]:
    out.mkdir(parents=True)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-c", TRIAL, str(out)]
    pipe = {"stdout": subprocess.PIPE, "stderr": subprocess.STDOUT, "text": True}
    return subprocess.Popen(cmd, cwd=ROOT, env=env, **pipe)


def _read(out: Path) -> tuple[dict[str, str], list[dict[str, object]]]:
    with open(out / "results.csv") as f:
        (row,) = list(csv.DictReader(f))
    return row, json.loads((out / "transitions.json").read_text())


@pytest.mark.slow
def test_perception_trial_repeats_bit_for_bit_in_fresh_processes(tmp_path: Path) -> None:
    runs = []
    for i in range(3):  # the two processes of a round run side by side: thread timing differs
        started = [(tmp_path / f"r{i}{k}", _start(tmp_path / f"r{i}{k}")) for k in "ab"]
        for out, p in started:
            log, _ = p.communicate(timeout=600)
            assert p.returncode == 0, log
            runs.append(_read(out))
    row0, tr0 = runs[0]
    assert row0["error_type"] == "" and len(tr0) > 50  # perception ran; the log is not empty
    for row, tr in runs[1:]:
        assert {k: v for k, v in row.items() if k not in WALL_CLOCK} == {
            k: v for k, v in row0.items() if k not in WALL_CLOCK
        }
        assert tr == tr0
